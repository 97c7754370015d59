// Tests of the atlas range allocator: edge cases, coalescing, a long random run checked unit by unit
// against a bitmap, and the fragmentation it settles at under an entity-like churn at half load.
#include "core/range_allocator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace voxel {
namespace {

TEST(RangeAllocator, AllocatesReleasesAndRejectsMisuse)
{
    RangeAllocator pool(100);
    EXPECT_EQ(pool.capacity(), 100u);
    EXPECT_THROW(pool.allocate(0), std::invalid_argument);
    EXPECT_THROW(pool.allocate(1, 0), std::invalid_argument);
    EXPECT_FALSE(pool.allocate(101));

    const auto a = pool.allocate(30);
    ASSERT_TRUE(a);
    EXPECT_EQ(*a, (Allocation{0, 30}));
    const auto b = pool.allocate(5, 8); // next multiple of 8 after 30
    ASSERT_TRUE(b);
    EXPECT_EQ(*b, (Allocation{32, 5}));
    EXPECT_EQ(pool.usedUnits(), 35u);
    EXPECT_EQ(pool.freeUnits(), 65u);
    EXPECT_EQ(pool.freeBlockCount(), 2u); // the 2-unit alignment gap and the tail
    EXPECT_EQ(pool.largestFreeBlock(), 63u);
    EXPECT_NO_THROW(pool.validate());

    const auto gap = pool.allocate(2); // best fit: exactly the gap
    ASSERT_TRUE(gap);
    EXPECT_EQ(gap->offset, 30u);
    const auto c = pool.allocate(7, 7); // 37 -> 42, not a power of two
    ASSERT_TRUE(c);
    EXPECT_EQ(c->offset, 42u);

    EXPECT_THROW(pool.release({1, 30}), std::logic_error);  // not an allocation's offset
    EXPECT_THROW(pool.release({0, 29}), std::logic_error);  // wrong size
    pool.release(*a);
    EXPECT_THROW(pool.release(*a), std::logic_error);       // double release
    EXPECT_NO_THROW(pool.validate());
    EXPECT_EQ(pool.usedUnits(), 14u);

    EXPECT_FALSE(pool.allocate(60));
    const auto rest = pool.allocate(51); // the tail 49..99
    ASSERT_TRUE(rest);
    EXPECT_EQ(rest->offset, 49u);
    pool.reset();
    EXPECT_EQ(pool.freeBlockCount(), 1u);
    EXPECT_EQ(pool.largestFreeBlock(), 100u);
    EXPECT_NO_THROW(pool.validate());

    RangeAllocator none(0);
    EXPECT_FALSE(none.allocate(1));
    EXPECT_EQ(none.freeBlockCount(), 0u);
    EXPECT_NO_THROW(none.validate());
}

TEST(RangeAllocator, ReleaseMergesWithBothNeighbours)
{
    RangeAllocator pool(40);
    std::vector<Allocation> blocks;
    for (int i = 0; i < 4; ++i) blocks.push_back(*pool.allocate(10));
    EXPECT_EQ(pool.freeBlockCount(), 0u);
    EXPECT_FALSE(pool.allocate(1));
    pool.release(blocks[0]);
    pool.release(blocks[2]);
    EXPECT_EQ(pool.freeBlockCount(), 2u);
    EXPECT_EQ(pool.largestFreeBlock(), 10u);
    pool.release(blocks[1]); // joins the free blocks on both sides
    EXPECT_EQ(pool.freeBlockCount(), 1u);
    EXPECT_EQ(pool.largestFreeBlock(), 30u);
    pool.release(blocks[3]);
    EXPECT_EQ(pool.freeBlockCount(), 1u);
    EXPECT_EQ(pool.largestFreeBlock(), 40u);
    EXPECT_NO_THROW(pool.validate());
}

// Free runs of a bitmap, the model's view of the free list.
struct Runs {
    std::uint32_t count = 0, largest = 0, total = 0;
};
Runs freeRuns(const std::vector<bool>& used)
{
    Runs runs;
    std::uint32_t length = 0;
    for (std::size_t i = 0; i <= used.size(); ++i) {
        if (i < used.size() && !used[i]) {
            ++length;
            continue;
        }
        if (length) {
            ++runs.count;
            runs.largest = std::max(runs.largest, length);
            runs.total += length;
        }
        length = 0;
    }
    return runs;
}

bool modelFits(const std::vector<bool>& used, std::uint32_t size, std::uint32_t alignment)
{
    for (std::size_t start = 0; start + size <= used.size(); start += alignment)
        if (std::none_of(used.begin() + start, used.begin() + start + size, [](bool u) { return u; })) return true;
    return false;
}

TEST(RangeAllocator, RandomRunMatchesABitmapModel)
{
    constexpr std::uint32_t capacity = 3000; // not a power of two, so the tail is unaligned
    RangeAllocator pool(capacity);
    std::vector<bool> used(capacity, false);
    std::vector<Allocation> live;
    std::mt19937 rng(99);
    const std::uint32_t alignments[] = {1, 1, 1, 2, 3, 4, 8, 16, 64};
    int failures = 0;

    for (int step = 0; step < 6000; ++step) {
        // Drift between nearly empty and nearly full, so both ends get exercised.
        const bool grow = (step / 1500) % 2 == 0;
        if (live.empty() || rng() % 100 < (grow ? 65u : 35u)) {
            const std::uint32_t size = rng() % 4 == 0 ? 1 + rng() % 200 : 1 + rng() % 24;
            const std::uint32_t alignment = alignments[rng() % std::size(alignments)];
            const auto got = pool.allocate(size, alignment);
            ASSERT_EQ(got.has_value(), modelFits(used, size, alignment)) << "step " << step;
            if (got) {
                ASSERT_EQ(got->size, size);
                ASSERT_EQ(got->offset % alignment, 0u);
                ASSERT_LE(got->offset + size, capacity);
                for (std::uint32_t u = got->offset; u < got->offset + size; ++u) {
                    ASSERT_FALSE(used[u]) << "unit " << u << " handed out twice at step " << step;
                    used[u] = true;
                }
                live.push_back(*got);
            } else {
                ++failures;
            }
        } else {
            const std::size_t victim = rng() % live.size();
            pool.release(live[victim]);
            for (std::uint32_t u = live[victim].offset; u < live[victim].offset + live[victim].size; ++u) used[u] = false;
            live[victim] = live.back();
            live.pop_back();
        }
        ASSERT_NO_THROW(pool.validate()) << "step " << step;
        const Runs runs = freeRuns(used);
        ASSERT_EQ(pool.freeUnits(), runs.total);
        ASSERT_EQ(pool.usedUnits(), capacity - runs.total);
        ASSERT_EQ(pool.freeBlockCount(), runs.count); // coalescing: free blocks are maximal runs
        ASSERT_EQ(pool.largestFreeBlock(), runs.largest);
        ASSERT_EQ(pool.allocationCount(), live.size());
    }
    EXPECT_GT(failures, 0); // the full phases really filled the pool

    std::shuffle(live.begin(), live.end(), rng);
    for (const Allocation& a : live) pool.release(a);
    EXPECT_NO_THROW(pool.validate());
    EXPECT_EQ(pool.freeBlockCount(), 1u);
    EXPECT_EQ(pool.largestFreeBlock(), capacity);
    EXPECT_EQ(pool.usedUnits(), 0u);
}

// Entity-like churn: volumes of 16^3..64^3 voxels in 8^3 bricks (8..512 units), held at half the
// pool. With best fit the free space stays in few, large blocks: no request may fail, the largest
// free block stays a sizeable share of all free space, and the block count does not creep upwards.
TEST(RangeAllocator, FragmentationStaysBoundedAtHalfLoad)
{
    constexpr std::uint32_t capacity = 1u << 17;
    RangeAllocator pool(capacity);
    std::vector<Allocation> live;
    std::mt19937 rng(7);
    auto entityBricks = [&]() {
        const std::uint32_t edge = 2 + rng() % 7; // bricks per edge: 16..64 voxels
        return edge * edge * edge;
    };
    while (pool.usedUnits() < capacity / 2) live.push_back(*pool.allocate(entityBricks()));

    double worstShare = 1.0;
    std::size_t mostBlocksEarly = 0, mostBlocksLate = 0;
    constexpr int steps = 40000;
    for (int step = 0; step < steps; ++step) {
        if (pool.usedUnits() >= capacity / 2) {
            const std::size_t victim = rng() % live.size();
            pool.release(live[victim]);
            live[victim] = live.back();
            live.pop_back();
        } else {
            const auto got = pool.allocate(entityBricks());
            ASSERT_TRUE(got) << "allocation failed at " << pool.usedUnits() << " of " << capacity << " units used";
            live.push_back(*got);
        }
        worstShare = std::min(worstShare, double(pool.largestFreeBlock()) / pool.freeUnits());
        (step < steps / 2 ? mostBlocksEarly : mostBlocksLate) =
            std::max(step < steps / 2 ? mostBlocksEarly : mostBlocksLate, pool.freeBlockCount());
    }
    pool.validate();
    RecordProperty("worst_largest_free_share", std::to_string(worstShare));
    RecordProperty("free_blocks_early", std::to_string(mostBlocksEarly));
    RecordProperty("free_blocks_late", std::to_string(mostBlocksLate));
    EXPECT_GT(worstShare, 0.3); // measured 0.82
    EXPECT_GT(pool.largestFreeBlock(), 512u * 8);
    EXPECT_LT(mostBlocksLate, mostBlocksEarly * 3 / 2 + 16);
    EXPECT_LT(mostBlocksLate, live.size()); // far fewer holes than allocations
}

} // namespace
} // namespace voxel
