// Image files (PNG colour, PFM depth) and the atomic file write every output of the tools goes
// through: a crash or a full disk never leaves a half-written file under the final name.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace voxel {

// Writes `bytes` to a temporary file in the same folder, fsyncs it and renames it over `path`.
// On any failure the temporary file is removed and Error names the path and the reason.
void writeFileAtomic(const std::filesystem::path& path, const std::string& bytes);

// The two halves of writeFileAtomic, for commands that write several files all or none: the first
// writes and fsyncs a hidden temporary file in path's folder and returns its name (nothing is left
// behind on failure); the second renames it over `path` (removing it on failure). Errors name `path`.
std::filesystem::path writeTemporaryFile(const std::filesystem::path& path, const std::string& bytes);
void renameTemporaryFile(const std::filesystem::path& temporary, const std::filesystem::path& path);

// The file's bytes (at most maxBytes of them); one Error naming the file if it cannot be read.
std::string readFileBytes(const std::filesystem::path& path, size_t maxBytes = SIZE_MAX);

// 8-bit RGBA PNG; rgba holds width * height * 4 bytes, top row first.
void writePng(const std::filesystem::path& path, int width, int height, const std::vector<uint8_t>& rgba);

// Standard greyscale PFM ("Pf", W H, -1.0 = little endian, rows stored bottom first); values hold
// width * height floats, top row first (the image's own order). +inf and NaN are kept as they are.
void writePfm(const std::filesystem::path& path, int width, int height, const std::vector<float>& values);

// The bytes writePng and writePfm write; `name` is what error messages call the image.
std::string encodePng(int width, int height, const std::vector<uint8_t>& rgba, const std::string& name = "PNG image");
std::string encodePfm(int width, int height, const std::vector<float>& values, const std::string& name = "PFM image");

struct FloatImage {
    int width = 0, height = 0;
    std::vector<float> values; // top row first
};

struct RgbaImage {
    int width = 0, height = 0;
    std::vector<uint8_t> rgba; // top row first, 4 bytes per pixel
};

// Reads a greyscale PFM file ("Pf"), either endianness; anything else is an Error naming the file.
FloatImage readPfm(const std::filesystem::path& path);

// Reads a PNG (any channel count, converted to RGBA8).
RgbaImage readPng(const std::filesystem::path& path);

} // namespace voxel
