// Image files: reading PNG and PFM back (for tests and tools); the writers and the atomic file write
// every output goes through are public (include/voxel/image.h, files.h).
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "voxel/files.h"
#include "voxel/image.h"

namespace voxel {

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
