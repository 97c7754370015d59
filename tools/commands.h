// The `voxel` command line: each subcommand is a function taking its own arguments (argv[0] is the
// subcommand name). They throw voxel::Error for bad input; main() prints it and exits 1.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace voxel {
class Engine;
}

namespace voxel::tools {

using Args = std::vector<std::string>;

int runRender(const Args& args);
int runSimulate(const Args& args);
int runPick(const Args& args);
int runImport(const Args& args);
int runInfo(const Args& args);
int runBench(const Args& args);

// Throws an Error when the engine's validation layer said anything (the messages are in the log).
void requireNoValidationMessages(const Engine& engine);

// Whole-string numbers (std::stol / std::stod that must consume every character); nullopt otherwise.
std::optional<long> parseInteger(const std::string& text);
std::optional<double> parseNumber(const std::string& text);

// Small shared argument helpers: "--flag value" parsing with errors that name the flag.
bool hasFlag(const Args& args, const std::string& flag);
std::string flagValue(const Args& args, const std::string& flag, const std::string& fallback = "");
int flagInt(const Args& args, const std::string& flag, int fallback);
double flagDouble(const Args& args, const std::string& flag, double fallback);
// Rejects any "--x" not in `known` (known flags taking a value list them in `withValue`).
// Returns the positional arguments.
std::vector<std::string> checkArgs(const Args& args, const std::vector<std::string>& known,
                                   const std::vector<std::string>& withValue);

} // namespace voxel::tools
