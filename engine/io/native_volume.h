// The engine's own volume file (".vvol"): one dense material grid and optionally its palette,
// zstd-compressed, checksummed, versioned, written atomically. Byte layout: docs/native-format.md.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "grid/volume.h"

namespace voxel {

constexpr uint32_t kNativeVolumeVersion = 1;
constexpr size_t kNativeVolumeHeaderBytes = 64;

struct NativeVolumeHeader {
    uint32_t version = kNativeVolumeVersion;
    glm::ivec3 size{0};
    uint64_t solidVoxels = 0;
    bool hasPalette = false;
    uint64_t compressedBytes = 0;
};

// True when the file starts with the native volume magic bytes.
bool isNativeVolumeFile(const std::filesystem::path& file);

// Reads and checks the header only (magic, version, sizes, file length; not the checksum).
NativeVolumeHeader readNativeVolumeHeader(const std::filesystem::path& file);

// Reads a whole file. Every inconsistency (truncation, bad checksum, absurd size, wrong counts) throws
// one Error naming the file. *paletteOut is filled when the file has a palette and left alone otherwise.
VoxelVolume readNativeVolume(const std::filesystem::path& file, Palette* paletteOut = nullptr,
                             NativeVolumeHeader* headerOut = nullptr);

// Writes to a temporary file beside `file`, then renames it over `file`: readers never see half a file.
void writeNativeVolume(const std::filesystem::path& file, const VoxelVolume& volume, const Palette* palette = nullptr);

// The same on bytes in memory (tests, fuzzing); `name` is what errors call the data.
std::string encodeNativeVolume(const VoxelVolume& volume, const Palette* palette = nullptr);
VoxelVolume decodeNativeVolume(std::string_view bytes, const std::string& name, Palette* paletteOut = nullptr,
                               NativeVolumeHeader* headerOut = nullptr);

// The 64-bit checksum the format uses (the XXH64 algorithm).
uint64_t checksum64(const void* data, size_t size, uint64_t seed = 0);

} // namespace voxel
