// CPU count octree: layout, build against brute force, incremental updates stay exact.
#include <random>

#include <gtest/gtest.h>

#include "core/error.h"
#include "grid/count_octree.h"

namespace voxel {
namespace {

uint64_t bruteCount(const VoxelVolume& v, glm::ivec3 lo, glm::ivec3 hi)
{
    uint64_t n = 0;
    hi = glm::min(hi, v.size());
    for (int z = lo.z; z < hi.z; ++z)
        for (int y = lo.y; y < hi.y; ++y)
            for (int x = lo.x; x < hi.x; ++x) n += v.at({x, y, z}) != kEmpty;
    return n;
}

TEST(CountOctree, LayoutOfThesisSizes)
{
    CountOctreeLayout layout({512, 512, 512}, 32);
    EXPECT_EQ(layout.levelCount(), 5); // 16^3, 8^3, 4^3, 2^3, 1
    EXPECT_EQ(layout.totalCells(), size_t(4096 + 512 + 64 + 8 + 1));
    CountOctreeLayout fine({512, 512, 512}, 8);
    EXPECT_EQ(fine.levelDims(0), glm::ivec3(64));
    EXPECT_LT(double(fine.totalCells() * 4) / double(512 * 512 * 512), 0.01); // under 1% of the volume's bytes
    CountOctreeLayout odd({100, 7, 33}, 8);
    EXPECT_EQ(odd.levelDims(0), glm::ivec3(13, 1, 5));
    EXPECT_EQ(odd.levelDims(odd.levelCount() - 1), glm::ivec3(1));
    EXPECT_THROW(CountOctreeLayout({8, 8, 8}, 6), Error);
}

TEST(CountOctree, BuildMatchesBruteForceAndUpdatesStayExact)
{
    std::mt19937 rng(3);
    VoxelVolume v({45, 33, 70});
    std::bernoulli_distribution solid(0.1);
    for (auto& m : v.data()) m = solid(rng) ? 1 : 0;
    CountOctree tree(v.size(), 4);
    tree.build(v);
    const auto& layout = tree.layout();
    for (int level = 0; level < layout.levelCount(); ++level) {
        int edge = layout.leafSize() << level;
        glm::ivec3 d = layout.levelDims(level);
        for (int z = 0; z < d.z; ++z)
            for (int y = 0; y < d.y; ++y)
                for (int x = 0; x < d.x; ++x) {
                    glm::ivec3 lo = glm::ivec3(x, y, z) * edge;
                    ASSERT_EQ(tree.count(level, lo), bruteCount(v, lo, lo + edge)) << level;
                }
    }
    std::uniform_int_distribution<int> px(0, 44), py(0, 32), pz(0, 69);
    for (int i = 0; i < 5000; ++i) {
        glm::ivec3 p(px(rng), py(rng), pz(rng));
        bool was = v.at(p) != kEmpty;
        v.set(p, was ? 0 : 2);
        tree.addVoxel(p, was ? -1 : 1);
    }
    CountOctree rebuilt(v.size(), 4);
    rebuilt.build(v);
    EXPECT_EQ(firstCountMismatch(tree.counts(), rebuilt.counts()), -1);
    EXPECT_EQ(tree.rootCount(), v.solidCount());
}

} // namespace
} // namespace voxel
