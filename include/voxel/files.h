// Files written so that a crash or an error never leaves one half-written: each goes to a
// temporary file in its own folder (flushed to disk), then is renamed over the target.
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace voxel {

void writeFileAtomic(const std::filesystem::path& path, const std::string& bytes);
// The two halves of writeFileAtomic, for programs that write several files all or none: the first
// writes and flushes a hidden temporary file in path's folder and returns its name (nothing is left
// behind when it throws); the second renames it over path.
std::filesystem::path writeTemporaryFile(const std::filesystem::path& path, const std::string& bytes);
void renameTemporaryFile(const std::filesystem::path& temporary, const std::filesystem::path& path);
// The file's bytes (at most maxBytes of them); one Error naming the file if it cannot be read.
std::string readFileBytes(const std::filesystem::path& path, size_t maxBytes = SIZE_MAX);

} // namespace voxel
