// Native volume files: round trips, the checksum against zstd's own XXH64, atomic writes, and every kind
// of damaged file giving one Error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <random>

#include <unistd.h>
#include <zstd.h>

#include "core/error.h"
#include "io/native_volume.h"

namespace voxel {
namespace {

std::filesystem::path makeTempDir(const std::string& name)
{
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("voxel-native-test-" + std::to_string(::getpid()) + "-" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

VoxelVolume randomVolume(glm::ivec3 size, uint32_t seed)
{
    VoxelVolume volume(size);
    std::mt19937 rng(seed);
    for (MaterialId& m : volume.data()) m = (rng() % 3 == 0) ? MaterialId(1 + rng() % 255) : kEmpty;
    return volume;
}

Palette randomPalette(uint32_t seed)
{
    Palette palette;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (Material& m : palette.materials) {
        m.color = glm::vec3(unit(rng), unit(rng), unit(rng));
        m.reflect = unit(rng);
        m.falling = rng() % 2 == 0;
    }
    return palette;
}

// Rewrites a header field and fixes the checksum, so that the field check itself is what must fail.
template <typename T>
std::string patched(std::string file, size_t offset, T value)
{
    std::memcpy(file.data() + offset, &value, sizeof(T));
    const uint64_t headerHash = checksum64(file.data(), 56, 0);
    const uint64_t sum = checksum64(file.data() + kNativeVolumeHeaderBytes, file.size() - kNativeVolumeHeaderBytes, headerHash);
    std::memcpy(file.data() + 56, &sum, 8);
    return file;
}

void expectError(const std::string& bytes, const std::string& fragment)
{
    try {
        decodeNativeVolume(bytes, "bad.vvol");
        ADD_FAILURE() << "no error, expected one containing '" << fragment << "'";
    } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("bad.vvol"), std::string::npos) << message;
        EXPECT_NE(message.find(fragment), std::string::npos) << message;
    }
}

TEST(NativeVolume, RoundTripKeepsVoxelsAndPalette)
{
    const VoxelVolume volume = randomVolume({7, 13, 5}, 1);
    const Palette palette = randomPalette(2);
    const std::string file = encodeNativeVolume(volume, &palette);
    Palette read;
    NativeVolumeHeader header;
    const VoxelVolume back = decodeNativeVolume(file, "mem", &read, &header);
    EXPECT_EQ(back.size(), volume.size());
    EXPECT_EQ(back.data(), volume.data());
    EXPECT_EQ(header.solidVoxels, volume.solidCount());
    EXPECT_TRUE(header.hasPalette);
    for (size_t i = 0; i < 256; ++i) {
        EXPECT_EQ(read.materials[i].color, palette.materials[i].color);
        EXPECT_EQ(read.materials[i].reflect, palette.materials[i].reflect);
        EXPECT_EQ(read.materials[i].falling, palette.materials[i].falling);
    }
}

TEST(NativeVolume, WithoutPaletteLeavesCallersPaletteAlone)
{
    const VoxelVolume volume = randomVolume({16, 1, 3}, 3);
    Palette palette;
    palette.materials[5].reflect = 0.25f;
    NativeVolumeHeader header;
    const VoxelVolume back = decodeNativeVolume(encodeNativeVolume(volume), "mem", &palette, &header);
    EXPECT_EQ(back.data(), volume.data());
    EXPECT_FALSE(header.hasPalette);
    EXPECT_EQ(palette.materials[5].reflect, 0.25f);
}

TEST(NativeVolume, ChecksumIsXxh64)
{
    // Published XXH64 value of the empty input.
    EXPECT_EQ(checksum64("", 0, 0), 0xEF46DB3751D8E999ULL);
    // zstd ends a frame with the low 32 bits of XXH64(content, seed 0): an independent implementation.
    std::mt19937 rng(4);
    for (size_t size : {1, 3, 4, 7, 8, 31, 32, 33, 63, 64, 100, 1000, 4097}) {
        std::string data(size, '\0');
        for (char& c : data) c = char(rng());
        ZSTD_CCtx* cctx = ZSTD_createCCtx();
        ZSTD_CCtx_setParameter(cctx, ZSTD_c_checksumFlag, 1);
        std::string frame(ZSTD_compressBound(size), '\0');
        const size_t n = ZSTD_compress2(cctx, frame.data(), frame.size(), data.data(), data.size());
        ZSTD_freeCCtx(cctx);
        ASSERT_FALSE(ZSTD_isError(n));
        uint32_t zstdSum;
        std::memcpy(&zstdSum, frame.data() + n - 4, 4);
        EXPECT_EQ(uint32_t(checksum64(data.data(), size, 0)), zstdSum) << "size " << size;
    }
}

TEST(NativeVolume, WritesAtomicallyAndReadsBack)
{
    const std::filesystem::path dir = makeTempDir("atomic");
    const std::filesystem::path file = dir / "world.vvol";
    const VoxelVolume first = randomVolume({9, 9, 9}, 5);
    const VoxelVolume second = randomVolume({4, 5, 6}, 6);
    writeNativeVolume(file, first);
    writeNativeVolume(file, second); // replaces the first
    EXPECT_TRUE(isNativeVolumeFile(file));
    const NativeVolumeHeader header = readNativeVolumeHeader(file);
    EXPECT_EQ(header.size, glm::ivec3(4, 5, 6));
    EXPECT_EQ(header.solidVoxels, second.solidCount());
    EXPECT_EQ(readNativeVolume(file).data(), second.data());
    // Nothing but the target is left in the folder.
    int entries = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        ++entries;
        EXPECT_EQ(entry.path().filename(), "world.vvol");
    }
    EXPECT_EQ(entries, 1);
    EXPECT_THROW(writeNativeVolume(dir / "missing" / "x.vvol", first), Error);
    EXPECT_FALSE(std::filesystem::exists(dir / "missing"));
    EXPECT_THROW(writeNativeVolume(dir, first), Error); // a folder is not replaced
    EXPECT_THROW(readNativeVolume(dir / "absent.vvol"), Error);
    EXPECT_THROW(readNativeVolume(dir), Error);
    std::filesystem::remove_all(dir);
}

TEST(NativeVolume, DamagedFilesGiveOneError)
{
    const std::string good = encodeNativeVolume(randomVolume({20, 10, 7}, 7), nullptr);
    expectError("", "empty");
    expectError("not a volume at all", "not a native volume");
    expectError(good.substr(0, 40), "truncated");
    for (size_t cut : {size_t(8), size_t(63), size_t(64), good.size() / 2, good.size() - 1})
        expectError(good.substr(0, cut), "truncated");
    expectError(good + "x", "unexpected bytes");

    std::string flipped = good;
    flipped[good.size() / 2] ^= 0x10;
    expectError(flipped, "checksum");
    std::string headerFlip = good;
    headerFlip[20] ^= 0x01;
    expectError(headerFlip, "bad.vvol");

    expectError(patched<uint32_t>(good, 8, 2), "newer");
    expectError(patched<uint32_t>(good, 12, 0x80), "flags");
    expectError(patched<uint32_t>(good, 28, 9), "codec");
    expectError(patched<int32_t>(good, 16, 100000), "volume");
    expectError(patched<int32_t>(good, 16, -3), "volume");
    expectError(patched<int32_t>(good, 16, 21), "payload");
    expectError(patched<uint64_t>(good, 32, 1), "solid");
    expectError(patched<uint64_t>(good, 32, 100000), "solid");
    expectError(patched<uint64_t>(good, 48, 5), "unexpected bytes");

    // Random damage anywhere never gets through.
    std::mt19937 rng(8);
    for (int i = 0; i < 200; ++i) {
        std::string bad = good;
        bad[rng() % bad.size()] ^= char(1 + rng() % 255);
        EXPECT_THROW(decodeNativeVolume(bad, "bad.vvol"), Error);
    }
}

TEST(NativeVolume, CompressesLargeUniformVolumes)
{
    VoxelVolume volume({128, 128, 128});
    for (int z = 0; z < 64; ++z)
        for (int y = 0; y < 128; ++y)
            for (int x = 0; x < 128; ++x) volume.set({x, y, z}, 3);
    const std::string file = encodeNativeVolume(volume, nullptr);
    EXPECT_LT(file.size(), size_t(64) << 10);
    EXPECT_EQ(decodeNativeVolume(file, "mem").data(), volume.data());
}

} // namespace
} // namespace voxel
