// The output files of a `voxel` command: every path is checked before any work starts, and the
// files are written all or none (each to a temporary file beside it, all renamed at the end).
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace voxel::tools {

class OutputFiles {
public:
    OutputFiles() = default;
    OutputFiles(const OutputFiles&) = delete;
    OutputFiles& operator=(const OutputFiles&) = delete;
    // Removes the temporary files of a set that was not committed (an error on the way).
    ~OutputFiles();

    // A file the outputs must not replace (the command's input).
    void addInput(const std::filesystem::path& path);
    // Checks an output that `flag` names: its name ends in `extension` (any letter case), it is not
    // a folder, its folder exists and is writable, and it differs from every input and every output
    // added before (after making both absolute, resolving links and "..").
    void add(const std::string& flag, const std::filesystem::path& path, const std::string& extension);
    // Writes an added output's bytes to its temporary file.
    void stage(const std::filesystem::path& path, const std::string& bytes);
    // Renames every temporary file to its output's name; each added output must have been staged.
    void commit();

private:
    struct Output {
        std::string flag;
        std::filesystem::path path, resolved, temporary;
    };
    Output& find(const std::filesystem::path& path);

    std::vector<Output> outputs_;
    std::map<std::filesystem::path, size_t> byResolved_, byPath_; // indices into outputs_
    std::vector<std::filesystem::path> inputs_; // resolved
};

// An output name for an image sequence: one printf-style frame number ("%d", "%4d" or "%04d") in
// it, "%%" for a literal percent sign. frameNumbered says whether `pattern` has the number (an Error
// names `flag` for any other use of '%'); formatFrame puts `frame` in its place.
bool frameNumbered(const std::string& flag, const std::string& pattern);
std::string formatFrame(const std::string& pattern, int frame);

} // namespace voxel::tools
