// The occupancy pyramid's layout and CPU build (the reference for the GPU rebuild, which
// edit_gpu_test compares after every edit batch): every bit against a brute-force scan of its cell.
#include <random>

#include <gtest/gtest.h>

#include "grid/generators.h"
#include "grid/occupancy_pyramid.h"

namespace voxel {
namespace {

TEST(OccupancyPyramid, LayoutEndsInOneWord)
{
    OccupancyLayout thesis({512, 512, 512});
    ASSERT_EQ(thesis.levelCount(), 4);
    EXPECT_EQ(thesis.wordDims(0), glm::ivec3(32));
    EXPECT_EQ(thesis.wordDims(1), glm::ivec3(8));
    EXPECT_EQ(thesis.wordDims(2), glm::ivec3(2));
    EXPECT_EQ(thesis.wordDims(3), glm::ivec3(1));
    EXPECT_EQ(thesis.totalWords(), size_t(32 * 32 * 32 + 8 * 8 * 8 + 8 + 1));
    // 64-bit words: 0.2% of the volume's byte per voxel.
    EXPECT_LT(double(thesis.totalWords() * 8) / (512.0 * 512.0 * 512.0), 0.0021);

    OccupancyLayout tiny({1, 1, 1});
    EXPECT_EQ(tiny.levelCount(), 1);
    OccupancyLayout odd({300, 5, 37});
    for (int k = 1; k < odd.levelCount(); ++k) EXPECT_EQ(odd.cellDims(k), odd.wordDims(k - 1));
    EXPECT_EQ(odd.wordDims(odd.levelCount() - 1), glm::ivec3(1));
}

TEST(OccupancyPyramid, EveryBitSaysWhetherItsCellHoldsAVoxel)
{
    std::mt19937 rng(7);
    for (glm::ivec3 size : {glm::ivec3(70, 33, 19), glm::ivec3(64), glm::ivec3(5, 130, 9)}) {
        VoxelVolume volume(size);
        std::uniform_int_distribution<int> x(0, size.x - 1), y(0, size.y - 1), z(0, size.z - 1);
        for (int i = 0; i < 40; ++i) volume.set({x(rng), y(rng), z(rng)}, MaterialId(1 + i % 7));
        std::vector<uint64_t> words = buildOccupancyPyramid(volume);
        OccupancyLayout layout(size);
        ASSERT_EQ(words.size(), layout.totalWords());
        for (int k = 0; k < layout.levelCount(); ++k) {
            int edge = 1 << OccupancyLayout::cellShift(k);
            glm::ivec3 groups = layout.wordDims(k) * 4;
            for (int cz = 0; cz < groups.z; ++cz)
                for (int cy = 0; cy < groups.y; ++cy)
                    for (int cx = 0; cx < groups.x; ++cx) {
                        glm::ivec3 cell(cx, cy, cz);
                        bool solid = false;
                        glm::ivec3 lo = cell * edge, hi = glm::min(lo + edge, size);
                        for (int vz = lo.z; vz < hi.z && !solid; ++vz)
                            for (int vy = lo.y; vy < hi.y && !solid; ++vy)
                                for (int vx = lo.x; vx < hi.x && !solid; ++vx) solid = volume.at({vx, vy, vz}) != kEmpty;
                        bool bit = (words[layout.wordIndex(k, cell)] >> OccupancyLayout::bitIndex(cell)) & 1u;
                        ASSERT_EQ(bit, solid) << "size " << size.x << "x" << size.y << "x" << size.z << " level " << k << " cell "
                                              << cx << "," << cy << "," << cz;
                    }
        }
    }
}

} // namespace
} // namespace voxel
