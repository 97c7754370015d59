// Running the `voxel` binary from tests: one command line with the validation layer on, in a
// folder of the test's own, its exit status and what it printed.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace voxel::test {

struct ToolRun {
    int status;
    std::string out, err;
};

inline std::string readText(const std::filesystem::path& path)
{
    std::ifstream in(path);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Runs `PROGRAM ARGS` in `dir` (relative paths in args are relative to it) with the validation layer
// on; stdout and stderr are kept in files there while it runs.
inline ToolRun runProgram(const std::string& program, const std::string& args, const std::filesystem::path& dir)
{
    const std::filesystem::path outFile = dir / "stdout.txt", errFile = dir / "stderr.txt";
    const std::string command =
        "cd '" + dir.string() + "' && VOXEL_VALIDATION=1 " + program + " " + args + " >'" + outFile.string() + "' 2>'" + errFile.string() + "'";
    const int status = std::system(command.c_str());
    return {status, readText(outFile), readText(errFile)};
}

// Runs `voxel ARGS` in `dir`, as runProgram.
inline ToolRun runTool(const std::string& args, const std::filesystem::path& dir) { return runProgram(VOXEL_TOOL_PATH, args, dir); }

} // namespace voxel::test
