// Image files for programs using the engine: PNG colour and PFM depth, written atomically (a
// temporary file in the same folder, then a rename), with an Error naming the file on failure.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace voxel {

// rgba: width * height * 4 bytes, top row first.
void writePng(const std::filesystem::path& path, int width, int height, const std::vector<uint8_t>& rgba);
// values: width * height floats, top row first (stored bottom row first, as PFM wants).
void writePfm(const std::filesystem::path& path, int width, int height, const std::vector<float>& values);

// The bytes writePng and writePfm write; `name` is what error messages call the image.
std::string encodePng(int width, int height, const std::vector<uint8_t>& rgba, const std::string& name = "PNG image");
std::string encodePfm(int width, int height, const std::vector<float>& values, const std::string& name = "PFM image");

} // namespace voxel
