// Moving voxels through old/new: the GPU pass against the CPU reference rule, tick by tick; the
// solid count (octree root) and the material histogram conserved exactly; many voxels aiming at
// one cell; edits waking settled piles; piles coming to rest with no brick scheduled afterwards.
#include <array>
#include <random>

#include <gtest/gtest.h>

#include "core/log.h"
#include "edit/falling_voxels.h"
#include "edit/gpu_editor.h"
#include "gpu_test_support.h"
#include "world/gpu_world.h"
#include "grid/count_octree.h"
#include "grid/edit_command.h"

namespace voxel {
namespace {

using test::GpuTest;

constexpr MaterialId kStone = 1, kSand = 5, kRubble = 7;

Palette fallingPalette()
{
    Palette palette;
    palette.materials[kSand].falling = true;
    palette.materials[kRubble].falling = true;
    return palette;
}

std::array<uint64_t, 256> histogram(const VoxelVolume& v)
{
    std::array<uint64_t, 256> h{};
    for (MaterialId m : v.data()) ++h[m];
    return h;
}

VoxelVolume downloadNext(GpuWorld& world)
{
    VoxelVolume v(world.size());
    world.next().download(v.data().data(), v.data().size());
    return v;
}

void fillBox(VoxelVolume& v, glm::ivec3 lo, glm::ivec3 hi, MaterialId m)
{
    EditCommand e;
    e.op = EditOp::FillBox;
    e.min = lo;
    e.max = hi;
    e.material = m;
    applyEdit(v, e);
}

// A floor, floating stone shelves, and random loose material in the air and on the shelves.
VoxelVolume sandScene(std::mt19937& rng, glm::ivec3 size)
{
    VoxelVolume v(size);
    fillBox(v, {0, 0, 0}, {size.x, 2, size.z}, kStone);
    fillBox(v, {5, 14, 6}, {size.x - 12, 15, size.z / 2}, kStone);
    fillBox(v, {size.x / 2, 22, size.z / 2}, {size.x - 3, 23, size.z - 4}, kStone);
    std::uniform_int_distribution<int> x(0, size.x - 1), y(3, size.y - 1), z(0, size.z - 1), r(1, 4);
    for (int blob = 0; blob < 14; ++blob) {
        EditCommand e;
        e.op = EditOp::FillSphere;
        e.center = glm::vec3(x(rng), y(rng), z(rng));
        e.radius = float(r(rng));
        e.material = blob % 3 == 0 ? kRubble : kSand;
        applyEdit(v, e);
    }
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 600; ++i) { // scattered single grains, and a few floating stones that must stay
        glm::ivec3 p(x(rng), y(rng), z(rng));
        if (v.at(p) == kEmpty) v.set(p, i % 50 == 0 ? kStone : kSand);
    }
    return v;
}

struct FallingWorld {
    GpuWorld world;
    FallingVoxels falling;
    GpuEditor editor;
    FallingWorld(gpu::Context& context, const VoxelVolume& volume, const Palette& palette, int leaf = 8)
        : world(context, {volume.size(), leaf, true}), falling(context, world), editor(context, world, &falling.pendingMask())
    {
        world.upload(volume);
        world.uploadPalette(palette);
        falling.setFallingMaterials(palette);
    }
};

void expectCountsExact(GpuWorld& world, const VoxelVolume& volume, const std::string& where)
{
    CountOctree recount(world.size(), world.layout().leafSize());
    recount.build(volume);
    EXPECT_EQ(firstCountMismatch(world.downloadCounts(), recount.counts()), -1) << where;
}

size_t firstMismatch(const VoxelVolume& a, const VoxelVolume& b)
{
    for (size_t i = 0; i < a.data().size(); ++i)
        if (a.data()[i] != b.data()[i]) return i;
    return size_t(-1);
}

void runAgainstReference(gpu::Context& context, glm::ivec3 size, int leaf, int ticks, uint32_t seed)
{
    std::mt19937 rng(seed);
    const Palette palette = fallingPalette();
    VoxelVolume reference = sandScene(rng, size);
    auto materials = histogram(reference);
    FallingWorld gpu(context, reference, palette, leaf);
    uint64_t movedTotal = 0;
    for (int t = 0; t < ticks; ++t) {
        if (t == ticks / 2) {
            // Knock holes into the shelves and the floor under settled material: it must wake up.
            std::vector<EditCommand> edits(3);
            edits[0].op = EditOp::CarveBox;
            edits[0].min = {8, 13, 8};
            edits[0].max = {16, 16, 14};
            edits[1].op = EditOp::CarveSphere;
            edits[1].center = glm::vec3(size.x * 0.6f, 22.5f, size.z * 0.7f);
            edits[1].radius = 3.0f;
            edits[2].op = EditOp::CarveBox;
            edits[2].min = {0, 0, 0};
            edits[2].max = {size.x / 3, 2, size.z / 3};
            for (const EditCommand& e : edits) applyEdit(reference, e);
            gpu.editor.apply(edits);
            materials = histogram(reference); // the carves took some loose material too
        }
        const uint64_t movedCpu = fallingTickCpu(reference, palette, gpu.falling.tickCount());
        const FallingStats stats = gpu.falling.tick();
        movedTotal += stats.movedVoxels;
        EXPECT_EQ(stats.movedVoxels, movedCpu) << "tick " << t;
        EXPECT_EQ(stats.deferredMoves, 0u) << "tick " << t;
        EXPECT_EQ(uint64_t(gpu.world.downloadCounts().back()), reference.solidCount()) << "tick " << t;
        if (t % 10 == 9 || t == ticks - 1) {
            VoxelVolume now = gpu.world.downloadVolume();
            size_t bad = firstMismatch(now, reference);
            ASSERT_EQ(bad, size_t(-1)) << "tick " << t << ": voxel " << bad << " gpu " << int(now.data()[bad]) << " cpu " << int(reference.data()[bad]);
            expectCountsExact(gpu.world, now, concat("tick ", t));
        }
    }
    EXPECT_GT(movedTotal, 1000u); // the scene really moved
    // Conservation: every material's voxel count is what the start and the edits left.
    EXPECT_EQ(histogram(gpu.world.downloadVolume()), materials);
}

TEST_F(GpuTest, FallingMatchesCpuReferenceAndConservesVoxels)
{
    runAgainstReference(context(), {45, 40, 51}, 8, 90, 3);
}

TEST_F(GpuTest, FallingKeepsFineOctreeLevelsExact)
{
    runAgainstReference(context(), {33, 36, 30}, 2, 40, 4);
}

TEST_F(GpuTest, SparseGrainsFallThroughQuietBricksLikeTheReference)
{
    // Few grains high above the floor: they cross bricks that held nothing loose, so the schedule
    // must reach into the bricks below them or they would stall there.
    std::mt19937 rng(17);
    glm::ivec3 size(40, 64, 36);
    const Palette palette = fallingPalette();
    VoxelVolume reference(size);
    fillBox(reference, {0, 0, 0}, {size.x, 1, size.z}, kStone);
    fillBox(reference, {20, 30, 10}, {28, 31, 20}, kStone);
    std::uniform_int_distribution<int> x(0, size.x - 1), y(20, size.y - 1), z(0, size.z - 1);
    for (int i = 0; i < 25; ++i) reference.set({x(rng), y(rng), z(rng)}, i % 4 == 0 ? kRubble : kSand);
    fillBox(reference, {22, 40, 12}, {26, 44, 16}, kSand);
    FallingWorld gpu(context(), reference, palette);
    for (int t = 0; t < 80; ++t) {
        fallingTickCpu(reference, palette, gpu.falling.tickCount());
        FallingStats stats = gpu.falling.tick();
        EXPECT_EQ(stats.deferredMoves, 0u) << "tick " << t;
        VoxelVolume now = gpu.world.downloadVolume();
        size_t bad = firstMismatch(now, reference);
        ASSERT_EQ(bad, size_t(-1)) << "tick " << t << ": voxel " << bad;
    }
    expectCountsExact(gpu.world, reference, "sparse");
}

TEST_F(GpuTest, ConservationOverManyTicks)
{
    std::mt19937 rng(9);
    glm::ivec3 size(40, 48, 40);
    const Palette palette = fallingPalette();
    VoxelVolume start(size);
    fillBox(start, {0, 0, 0}, {40, 1, 40}, kStone);
    // A dense block of sand and rubble falling as one, plus rain: many voxels reach the same cells
    // in the same tick.
    std::uniform_int_distribution<int> m(0, 3);
    for (int z = 10; z < 30; ++z)
        for (int y = 20; y < 40; ++y)
            for (int x = 10; x < 30; ++x) start.set({x, y, z}, m(rng) == 0 ? kRubble : kSand);
    std::uniform_int_distribution<int> c(0, 39), h(41, 47);
    for (int i = 0; i < 500; ++i) start.set({c(rng), h(rng), c(rng)}, kSand);
    const uint64_t solid = start.solidCount();
    const auto materials = histogram(start);
    FallingWorld gpu(context(), start, palette);
    for (int t = 0; t < 200; ++t) {
        gpu.falling.tick();
        ASSERT_EQ(uint64_t(gpu.world.downloadCounts().back()), solid) << "tick " << t;
    }
    VoxelVolume end = gpu.world.downloadVolume();
    EXPECT_EQ(end.solidCount(), solid); // one material per cell: a count equal to the start means nothing merged or vanished
    EXPECT_EQ(histogram(end), materials);
    expectCountsExact(gpu.world, end, "after 200 ticks");
}

TEST_F(GpuTest, ManyVoxelsAimingAtOneCellMoveOneAtATime)
{
    glm::ivec3 size(16, 8, 16);
    VoxelVolume start(size);
    fillBox(start, {0, 0, 0}, {16, 1, 16}, kStone);
    const glm::ivec3 hole(8, 0, 8);
    start.set(hole, kEmpty);
    // Five grains want the hole: the one above it straight down, four beside it diagonally.
    for (glm::ivec3 p : {glm::ivec3(8, 1, 8), glm::ivec3(9, 1, 8), glm::ivec3(7, 1, 8), glm::ivec3(8, 1, 9), glm::ivec3(8, 1, 7)}) start.set(p, kSand);
    start.set({9, 1, 8}, kRubble);
    const Palette palette = fallingPalette();
    FallingWorld gpu(context(), start, palette);
    FallingStats stats = gpu.falling.tick();
    EXPECT_EQ(stats.movedVoxels, 1u);
    VoxelVolume after = gpu.world.downloadVolume();
    EXPECT_EQ(after.at(hole), kSand);            // the straight-down grain has priority
    EXPECT_EQ(after.at({8, 1, 8}), kEmpty);
    EXPECT_EQ(after.at({9, 1, 8}), kRubble);     // the others wait
    EXPECT_EQ(after.solidCount(), start.solidCount());
    VoxelVolume reference = start;
    fallingTickCpu(reference, palette, 0);
    EXPECT_EQ(firstMismatch(after, reference), size_t(-1));
}

TEST_F(GpuTest, PilesComeToRestAndGoQuiet)
{
    glm::ivec3 size(32, 40, 32);
    VoxelVolume start(size);
    fillBox(start, {0, 0, 0}, {32, 1, 32}, kStone);
    fillBox(start, {13, 10, 13}, {19, 38, 19}, kSand); // a tall column poured onto the floor
    start.set({3, 30, 3}, kStone);                     // floating stone: not loose, never moves
    const Palette palette = fallingPalette();
    FallingWorld gpu(context(), start, palette);
    int quietTick = -1;
    for (int t = 0; t < 400 && quietTick < 0; ++t)
        if (gpu.falling.tick().movedVoxels == 0) quietTick = t;
    ASSERT_GE(quietTick, 0) << "the pile never came to rest";
    // The tick that saw no move still had bricks scheduled (those that changed the tick before);
    // after it nothing is pending, and the next tick processes no brick at all.
    EXPECT_EQ(gpu.falling.pendingBrickCount(), 0u);
    FallingStats idle = gpu.falling.tick();
    EXPECT_EQ(idle.scheduledBricks, 0u);
    EXPECT_EQ(idle.movedVoxels, 0u);
    VoxelVolume current = gpu.world.downloadVolume();
    EXPECT_EQ(firstMismatch(current, downloadNext(gpu.world)), size_t(-1)) << "old and new volumes differ at rest";
    EXPECT_EQ(current.solidCount(), start.solidCount());
    EXPECT_EQ(current.at({3, 30, 3}), kStone);
    // A pile, not a column: every grain rests on something, and the top came down.
    for (int z = 0; z < size.z; ++z)
        for (int y = 1; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x)
                if (current.at({x, y, z}) == kSand) {
                    ASSERT_NE(current.at({x, y - 1, z}), kEmpty) << x << "," << y << "," << z;
                }
    int top = 0;
    for (int y = 0; y < size.y; ++y)
        if (current.at({16, y, 16}) == kSand) top = y;
    EXPECT_LT(top, 30);
    expectCountsExact(gpu.world, current, "at rest");

    // Carving under the pile wakes it; it settles again.
    EditCommand carve;
    carve.op = EditOp::CarveBox;
    carve.min = {10, 0, 10};
    carve.max = {16, 1, 16};
    gpu.editor.apply(std::span<const EditCommand>(&carve, 1));
    EXPECT_GT(gpu.falling.tick().movedVoxels, 0u);
    for (int t = 0; t < 400; ++t)
        if (gpu.falling.tick().movedVoxels == 0) break;
    EXPECT_EQ(gpu.falling.tick().scheduledBricks, 0u);
    EXPECT_EQ(gpu.world.downloadVolume().solidCount(), start.solidCount() - 36u); // the carved floor; every grain is still there
}

TEST_F(GpuTest, NothingFallsWithoutFallingMaterials)
{
    glm::ivec3 size(24, 24, 24);
    VoxelVolume start(size);
    fillBox(start, {4, 10, 4}, {12, 14, 12}, kSand);
    Palette palette; // sand not flagged
    FallingWorld gpu(context(), start, palette);
    FallingStats stats = gpu.falling.tick();
    EXPECT_EQ(stats.movedVoxels, 0u);
    EXPECT_EQ(firstMismatch(gpu.world.downloadVolume(), start), size_t(-1));
}

} // namespace
} // namespace voxel
