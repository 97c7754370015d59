// `voxel`: the engine's command line. Dispatches to one function per subcommand; every voxel::Error
// becomes one line on stderr and exit status 1.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "core/error.h"
#include "core/log.h"
#include "tools/commands.h"
#include "voxel/engine.h"

namespace voxel::tools {

bool hasFlag(const Args& args, const std::string& flag)
{
    for (const auto& a : args)
        if (a == flag) return true;
    return false;
}

std::string flagValue(const Args& args, const std::string& flag, const std::string& fallback)
{
    for (size_t i = 0; i < args.size(); ++i)
        if (args[i] == flag) {
            require(i + 1 < args.size(), concat(flag, ": missing value"));
            return args[i + 1];
        }
    return fallback;
}

void requireNoValidationMessages(const Engine& engine)
{
    const size_t messages = engine.validationMessageCount();
    require(messages == 0, concat(messages, " Vulkan validation message(s); see the log above"));
}

std::optional<long> parseInteger(const std::string& text)
{
    try {
        size_t used = 0;
        long value = std::stol(text, &used);
        if (used == text.size()) return value;
    } catch (const std::exception&) {
    }
    return std::nullopt;
}

std::optional<double> parseNumber(const std::string& text)
{
    try {
        size_t used = 0;
        double value = std::stod(text, &used);
        if (used == text.size()) return value;
    } catch (const std::exception&) {
    }
    return std::nullopt;
}

int flagInt(const Args& args, const std::string& flag, int fallback)
{
    std::string v = flagValue(args, flag);
    if (v.empty()) return fallback;
    std::optional<long> value = parseInteger(v);
    require(value && *value >= -2147483647L && *value <= 2147483647L, concat(flag, ": expected an integer, got '", v, "'"));
    return int(*value);
}

double flagDouble(const Args& args, const std::string& flag, double fallback)
{
    std::string v = flagValue(args, flag);
    if (v.empty()) return fallback;
    std::optional<double> value = parseNumber(v);
    require(value.has_value(), concat(flag, ": expected a number, got '", v, "'"));
    return *value;
}

std::vector<std::string> checkArgs(const Args& args, const std::vector<std::string>& known, const std::vector<std::string>& withValue)
{
    std::vector<std::string> positional;
    std::vector<std::string> seen;
    // flagValue and hasFlag take the first occurrence: a second one would be silently ignored.
    auto once = [&](const std::string& flag) {
        require(std::find(seen.begin(), seen.end(), flag) == seen.end(), concat(flag, ": given more than once"));
        seen.push_back(flag);
    };
    for (size_t i = 1; i < args.size(); ++i) {
        const std::string& a = args[i];
        bool takesValue = std::find(withValue.begin(), withValue.end(), a) != withValue.end();
        if (takesValue) {
            require(i + 1 < args.size() && !args[i + 1].empty(), concat(a, ": missing value"));
            once(a);
            ++i;
            continue;
        }
        if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
            require(std::find(known.begin(), known.end(), a) != known.end(), concat("unknown option ", a, " (see ", args[0], " --help)"));
            once(a);
            continue;
        }
        positional.push_back(a);
    }
    return positional;
}

} // namespace voxel::tools

namespace {

const char* kUsage =
    "usage: voxel <command> [options]\n"
    "\n"
    "commands:\n"
    "  render SCENE.json --out image.png [--depth depth.pfm] [--heatmap heat.png] [--width W --height H]\n"
    "                    [--frames N [--every K]]\n"
    "  simulate SCENE.json --steps N --out state.json\n"
    "  pick SCENE.json --origin X,Y,Z --dir X,Y,Z [--json] [--frames N]\n"
    "  import FILE.vdb [--grid NAME] [--voxel-size S] --out FILE.vvol\n"
    "  info FILE\n"
    "  bench [--json] [--quick] [--only SUITE,...]\n"
    "\n"
    "Each command takes --help. render --frames, pick --frames and simulate --steps take N >= 0: the\n"
    "world after N frames (0: before any timed edit).\n"
    "Environment:\n"
    "  VOXEL_DEVICE       Vulkan device: a name substring or an index\n"
    "  VOXEL_VALIDATION   1: the Khronos validation layer\n"
    "  VOXEL_GPU_POLICY   1: a CPU driver (lavapipe) takes the GPUs' rendering choices\n"
    "  VOXEL_LOG          debug or info: more log lines on stderr\n";

} // namespace

int main(int argc, char** argv)
{
    using namespace voxel;
    using namespace voxel::tools;
    if (const char* level = std::getenv("VOXEL_LOG")) {
        if (std::strcmp(level, "debug") == 0) setLogLevel(LogLevel::Debug);
        else if (std::strcmp(level, "info") == 0) setLogLevel(LogLevel::Info);
    }
    if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 || std::strcmp(argv[1], "help") == 0) {
        std::fputs(kUsage, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    Args args(argv + 1, argv + argc);
    const std::string command = args[0];
    try {
        if (command == "render") return runRender(args);
        if (command == "simulate") return runSimulate(args);
        if (command == "pick") return runPick(args);
        if (command == "import") return runImport(args);
        if (command == "info") return runInfo(args);
        if (command == "bench") return runBench(args);
        std::fprintf(stderr, "voxel: unknown command '%s' (see voxel --help)\n", command.c_str());
        return 2;
    } catch (const Error& e) {
        std::fprintf(stderr, "voxel %s: %s\n", command.c_str(), e.what());
        return 1;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "voxel %s: out of memory\n", command.c_str());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "voxel %s: %s\n", command.c_str(), e.what());
        return 1;
    }
}
