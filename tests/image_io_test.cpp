// Image files and atomic writes: PFM round trip (row order, +inf, header bytes), PNG round trip,
// bad input as Error, and no temporary file left behind on success or failure.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include <unistd.h>

#include "core/error.h"
#include "io/image_io.h"

namespace voxel {
namespace {
namespace fs = std::filesystem;

class ImageIo : public testing::Test {
protected:
    void SetUp() override
    {
        folder_ = fs::temp_directory_path() / ("voxel_image_io_test_" + std::to_string(::getpid()));
        fs::remove_all(folder_);
        fs::create_directories(folder_);
    }
    void TearDown() override { fs::remove_all(folder_); }

    std::string readBytes(const fs::path& path) const
    {
        std::ifstream in(path, std::ios::binary);
        return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    }
    void writeBytes(const fs::path& path, const std::string& bytes) const
    {
        std::ofstream(path, std::ios::binary) << bytes;
    }
    size_t entriesInFolder() const { return size_t(std::distance(fs::directory_iterator(folder_), fs::directory_iterator())); }

    fs::path folder_;
};

TEST_F(ImageIo, PfmRoundTripKeepsValuesInfinityAndRowOrder)
{
    const float inf = std::numeric_limits<float>::infinity();
    // 3 x 2, top row first: the top row holds 1 2 3, the bottom row 4 +inf 6.5.
    const std::vector<float> values = {1.0f, 2.0f, 3.0f, 4.0f, inf, 6.5f};
    const fs::path path = folder_ / "depth.pfm";
    writePfm(path, 3, 2, values);

    const std::string bytes = readBytes(path);
    const std::string header = "Pf\n3 2\n-1.0\n";
    ASSERT_EQ(bytes.size(), header.size() + 6 * 4);
    EXPECT_EQ(bytes.substr(0, header.size()), header);
    // The file stores the bottom row first, little endian.
    float first;
    std::memcpy(&first, bytes.data() + header.size(), 4);
    EXPECT_EQ(first, 4.0f);
    const unsigned char* infBytes = reinterpret_cast<const unsigned char*>(bytes.data() + header.size() + 4);
    EXPECT_EQ(infBytes[0], 0x00);
    EXPECT_EQ(infBytes[3], 0x7F); // 0x7F800000 little endian
    EXPECT_EQ(infBytes[2], 0x80);

    const FloatImage image = readPfm(path);
    EXPECT_EQ(image.width, 3);
    EXPECT_EQ(image.height, 2);
    ASSERT_EQ(image.values.size(), values.size());
    for (size_t i = 0; i < values.size(); ++i) EXPECT_EQ(image.values[i], values[i]) << i;
    EXPECT_TRUE(std::isinf(image.values[4]) && image.values[4] > 0);
    EXPECT_EQ(entriesInFolder(), 1u); // no temporary file left
}

TEST_F(ImageIo, ReadPfmHandlesBigEndianAndRejectsBadFiles)
{
    // Big-endian grey PFM written by hand: 2 x 1, values 1.0 and -2.0.
    const fs::path big = folder_ / "big.pfm";
    writeBytes(big, std::string("Pf\n2 1\n1.0\n") + std::string("\x3F\x80\x00\x00\xC0\x00\x00\x00", 8));
    const FloatImage image = readPfm(big);
    ASSERT_EQ(image.values.size(), 2u);
    EXPECT_EQ(image.values[0], 1.0f);
    EXPECT_EQ(image.values[1], -2.0f);

    const std::pair<const char*, std::string> bad[] = {
        {"colour.pfm", std::string("PF\n1 1\n-1.0\n") + std::string(12, '\0')},
        {"truncated.pfm", std::string("Pf\n4 4\n-1.0\n") + std::string(12, '\0')},
        {"header.pfm", "Pf\n4"},
        {"size.pfm", "Pf\n0 4\n-1.0\n"},
        {"huge.pfm", "Pf\n99999999 99999999\n-1.0\n"},
        {"letters.pfm", "Pf\n4x 4\n-1.0\n"},
        {"scale.pfm", std::string("Pf\n1 1\n0\n") + std::string(4, '\0')},
        {"empty.pfm", ""},
    };
    for (const auto& [name, bytes] : bad) {
        writeBytes(folder_ / name, bytes);
        try {
            readPfm(folder_ / name);
            ADD_FAILURE() << name << " was accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(readPfm(folder_ / "missing.pfm"), Error);
}

TEST_F(ImageIo, PngRoundTrip)
{
    const int width = 7, height = 5;
    std::vector<uint8_t> rgba(size_t(width) * height * 4);
    std::mt19937 rng(99);
    for (uint8_t& byte : rgba) byte = uint8_t(rng());
    const fs::path path = folder_ / "image.png";
    writePng(path, width, height, rgba);
    const std::string bytes = readBytes(path);
    ASSERT_GE(bytes.size(), 8u);
    EXPECT_EQ(bytes.substr(1, 3), "PNG");
    const RgbaImage image = readPng(path);
    EXPECT_EQ(image.width, width);
    EXPECT_EQ(image.height, height);
    EXPECT_EQ(image.rgba, rgba);
    EXPECT_EQ(entriesInFolder(), 1u);
}

TEST_F(ImageIo, WritersRejectMismatchedSizes)
{
    EXPECT_THROW(writePng(folder_ / "a.png", 2, 2, std::vector<uint8_t>(15)), Error);
    EXPECT_THROW(writePng(folder_ / "a.png", 0, 2, {}), Error);
    EXPECT_THROW(writePfm(folder_ / "a.pfm", 2, 3, std::vector<float>(5)), Error);
    EXPECT_THROW(writePfm(folder_ / "a.pfm", -1, 1, std::vector<float>(1)), Error);
    writeBytes(folder_ / "garbage.png", "not a png");
    EXPECT_THROW(readPng(folder_ / "garbage.png"), Error);
    EXPECT_EQ(entriesInFolder(), 1u);
}

TEST_F(ImageIo, WriteFileAtomicReplacesAndCleansUp)
{
    const fs::path path = folder_ / "state.json";
    writeFileAtomic(path, "first");
    EXPECT_EQ(readBytes(path), "first");
    writeFileAtomic(path, std::string("second\0with nul", 15));
    EXPECT_EQ(readBytes(path), std::string("second\0with nul", 15));
    writeFileAtomic(path, "");
    EXPECT_EQ(readBytes(path), "");
    EXPECT_EQ(entriesInFolder(), 1u);

    // Missing folder: an Error naming the path.
    try {
        writeFileAtomic(folder_ / "no" / "such" / "file.txt", "x");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("file.txt"), std::string::npos) << e.what();
    }
    // The target is a folder: the rename fails and the temporary file is removed again.
    fs::create_directories(folder_ / "taken");
    fs::path taken = folder_ / "taken";
    writeBytes(folder_ / "taken" / "inside", "keep");
    EXPECT_THROW(writeFileAtomic(taken, "x"), Error);
    EXPECT_EQ(entriesInFolder(), 2u);
    EXPECT_EQ(readBytes(folder_ / "taken" / "inside"), "keep");
    // Relative paths land in the current folder.
    struct RestoreCurrentPath {
        fs::path previous = fs::current_path();
        ~RestoreCurrentPath() { fs::current_path(previous); }
    };
    {
        RestoreCurrentPath restore;
        fs::current_path(folder_);
        writeFileAtomic("relative.txt", "here");
    }
    EXPECT_EQ(readBytes(folder_ / "relative.txt"), "here");
}

} // namespace
} // namespace voxel
