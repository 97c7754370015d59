// CPU reference edits against brute force over every voxel, with the exact coverage rules of
// DESIGN.md: half-open boxes, sphere coverage by voxel centre, clipping at the volume edge.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "grid/edit_command.h"

namespace voxel {
namespace {

// Independent restatement of the coverage rules (long double, written from DESIGN.md, not from
// edit_command.cpp) so a wrong formula there cannot agree with itself here.
bool bruteCovers(const EditCommand& e, glm::ivec3 p)
{
    using L = long double;
    const L cx = L(p.x) + 0.5L, cy = L(p.y) + 0.5L, cz = L(p.z) + 0.5L;
    const L r = L(e.radius);
    switch (e.op) {
    case EditOp::SetVoxel: return p.x == e.at.x && p.y == e.at.y && p.z == e.at.z;
    case EditOp::FillBox:
    case EditOp::CarveBox:
        return e.min.x <= p.x && p.x < e.max.x && e.min.y <= p.y && p.y < e.max.y && e.min.z <= p.z && p.z < e.max.z;
    case EditOp::FillSphere:
    case EditOp::CarveSphere:
    case EditOp::Paint: {
        const L dx = cx - e.center.x, dy = cy - e.center.y, dz = cz - e.center.z;
        return r >= 0 && dx * dx + dy * dy + dz * dz <= r * r;
    }
    case EditOp::FillCapsule:
    case EditOp::CarveCapsule: {
        const L ax = e.from.x, ay = e.from.y, az = e.from.z;
        const L bx = L(e.to.x) - ax, by = L(e.to.y) - ay, bz = L(e.to.z) - az;
        const L len2 = bx * bx + by * by + bz * bz;
        L t = len2 > 0 ? ((cx - ax) * bx + (cy - ay) * by + (cz - az) * bz) / len2 : 0;
        t = std::min<L>(1, std::max<L>(0, t));
        const L dx = cx - (ax + t * bx), dy = cy - (ay + t * by), dz = cz - (az + t * bz);
        return r >= 0 && dx * dx + dy * dy + dz * dz <= r * r;
    }
    }
    return false;
}

MaterialId bruteResult(const EditCommand& e, MaterialId before, glm::ivec3 p)
{
    if (!bruteCovers(e, p)) return before;
    switch (e.op) {
    case EditOp::CarveBox:
    case EditOp::CarveSphere:
    case EditOp::CarveCapsule: return 0;
    case EditOp::Paint: return before ? e.material : 0;
    default: return e.material;
    }
}

VoxelVolume randomVolume(glm::ivec3 size, uint32_t seed)
{
    VoxelVolume volume(size);
    std::mt19937 rng(seed);
    for (MaterialId& v : volume.data()) v = (rng() % 3 == 0) ? MaterialId(1 + rng() % 5) : 0;
    return volume;
}

// Applies the edit and checks every voxel and the returned delta against brute force.
void checkAgainstBruteForce(const EditCommand& edit, glm::ivec3 size = {19, 23, 17}, uint32_t seed = 7)
{
    VoxelVolume volume = randomVolume(size, seed);
    const VoxelVolume before = volume;
    const int64_t delta = applyEdit(volume, edit);
    int64_t covered = 0, mismatches = 0;
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x) {
                const glm::ivec3 p{x, y, z};
                covered += bruteCovers(edit, p);
                mismatches += volume.at(p) != bruteResult(edit, before.at(p), p);
                EXPECT_EQ(editCovers(edit, p), bruteCovers(edit, p)) << editOpName(edit.op) << " at " << x << "," << y << "," << z;
            }
    EXPECT_EQ(mismatches, 0) << editOpName(edit.op);
    EXPECT_EQ(delta, int64_t(volume.solidCount()) - int64_t(before.solidCount())) << editOpName(edit.op);
    // Bounds contain every covered voxel of the volume.
    const VoxelBox box = editBounds(edit, size);
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x)
                if (bruteCovers(edit, {x, y, z})) {
                    EXPECT_TRUE(x >= box.min.x && x < box.max.x && y >= box.min.y && y < box.max.y && z >= box.min.z &&
                                z < box.max.z);
                }
    EXPECT_GE(covered, 0);
}

TEST(EditCommand, EveryOpMatchesBruteForce)
{
    checkAgainstBruteForce(sphereEdit(EditOp::FillSphere, {9.3f, 11.7f, 8.1f}, 6.2f, 7));
    checkAgainstBruteForce(sphereEdit(EditOp::CarveSphere, {9.5f, 11.5f, 8.5f}, 5.0f));
    checkAgainstBruteForce(sphereEdit(EditOp::Paint, {4.0f, 4.0f, 4.0f}, 7.5f, 9));
    checkAgainstBruteForce(boxEdit(EditOp::FillBox, {2, 3, 4}, {11, 9, 13}, 3));
    checkAgainstBruteForce(boxEdit(EditOp::CarveBox, {0, 0, 0}, {19, 5, 17}));
    checkAgainstBruteForce(capsuleEdit(EditOp::FillCapsule, {1.2f, 2.0f, 3.3f}, {17.0f, 20.5f, 12.0f}, 2.5f, 4));
    checkAgainstBruteForce(capsuleEdit(EditOp::CarveCapsule, {15.0f, 3.0f, 2.0f}, {2.0f, 19.0f, 14.0f}, 3.0f));
    EditCommand set;
    set.op = EditOp::SetVoxel;
    set.at = {5, 6, 7};
    set.material = 2;
    checkAgainstBruteForce(set);
    set.material = 0;
    checkAgainstBruteForce(set);
}

TEST(EditCommand, RandomEditsMatchBruteForce)
{
    std::mt19937 rng(1234);
    std::uniform_real_distribution<float> coord(-6.0f, 26.0f), radius(0.0f, 9.0f);
    std::uniform_int_distribution<int> icoord(-6, 26);
    for (int i = 0; i < 40; ++i) {
        const EditOp op = EditOp(i % 8);
        EditCommand e;
        e.op = op;
        e.center = {coord(rng), coord(rng), coord(rng)};
        e.from = {coord(rng), coord(rng), coord(rng)};
        e.to = {coord(rng), coord(rng), coord(rng)};
        e.radius = radius(rng);
        e.min = {icoord(rng), icoord(rng), icoord(rng)};
        e.max = e.min + glm::ivec3(icoord(rng) + 6, icoord(rng) + 6, icoord(rng) + 6);
        e.at = {icoord(rng), icoord(rng), icoord(rng)};
        e.material = MaterialId(1 + i % 200);
        checkAgainstBruteForce(e, {19, 23, 17}, uint32_t(i));
    }
}

TEST(EditCommand, SphereCoversByVoxelCentreDistance)
{
    VoxelVolume volume({16, 16, 16});
    // Centred on a voxel corner, the 8 surrounding voxel centres are sqrt(0.75) away.
    EXPECT_EQ(applyEdit(volume, sphereEdit(EditOp::FillSphere, {8, 8, 8}, 0.86f, 1)), 0);
    EXPECT_EQ(applyEdit(volume, sphereEdit(EditOp::FillSphere, {8, 8, 8}, 0.87f, 1)), 8);
    volume = VoxelVolume({16, 16, 16});
    // Centred on a voxel centre: radius 0 covers that voxel; radius 1 adds its 6 face neighbours
    // (distance exactly 1 counts, <= radius).
    EXPECT_EQ(applyEdit(volume, sphereEdit(EditOp::FillSphere, {8.5f, 8.5f, 8.5f}, 0.0f, 1)), 1);
    EXPECT_EQ(volume.at({8, 8, 8}), 1);
    EXPECT_EQ(applyEdit(volume, sphereEdit(EditOp::FillSphere, {8.5f, 8.5f, 8.5f}, 1.0f, 1)), 6);
    EXPECT_EQ(applyEdit(volume, sphereEdit(EditOp::FillSphere, {8.5f, 8.5f, 8.5f}, std::sqrt(2.0f) + 1e-5f, 1)), 12);
    EXPECT_EQ(volume.solidCount(), 19u);
    EXPECT_EQ(applyEdit(volume, sphereEdit(EditOp::CarveSphere, {8.5f, 8.5f, 8.5f}, 1.0f)), -7);
}

TEST(EditCommand, BoxesAreHalfOpen)
{
    VoxelVolume volume({16, 16, 16});
    EXPECT_EQ(applyEdit(volume, boxEdit(EditOp::FillBox, {2, 3, 4}, {5, 6, 7}, 2)), 27);
    EXPECT_EQ(volume.at({2, 3, 4}), 2);
    EXPECT_EQ(volume.at({4, 5, 6}), 2);
    EXPECT_EQ(volume.at({5, 5, 6}), 0);
    EXPECT_EQ(volume.at({4, 6, 6}), 0);
    EXPECT_EQ(volume.at({4, 5, 7}), 0);
    EXPECT_EQ(applyEdit(volume, boxEdit(EditOp::FillBox, {3, 3, 3}, {3, 9, 9}, 2)), 0); // empty box
    // Refilling with another material changes voxels but not the count.
    EXPECT_EQ(applyEdit(volume, boxEdit(EditOp::FillBox, {2, 3, 4}, {5, 6, 7}, 9)), 0);
    EXPECT_EQ(volume.at({3, 4, 5}), 9);
    EXPECT_EQ(applyEdit(volume, boxEdit(EditOp::CarveBox, {0, 0, 0}, {3, 16, 16})), -9);
}

TEST(EditCommand, EditsClipAtTheVolumeEdge)
{
    VoxelVolume volume({8, 8, 8});
    EXPECT_EQ(applyEdit(volume, boxEdit(EditOp::FillBox, {-5, -5, -5}, {2, 3, 4}, 1)), 2 * 3 * 4);
    EXPECT_EQ(applyEdit(volume, boxEdit(EditOp::FillBox, {6, 6, 6}, {100, 100, 100}, 1)), 8);
    EXPECT_EQ(applyEdit(volume, boxEdit(EditOp::FillBox, {-100, 0, 0}, {-1, 8, 8}, 1)), 0);
    EXPECT_EQ(applyEdit(volume, boxEdit(EditOp::FillBox, {std::numeric_limits<int>::min(), 0, 0},
                                    {std::numeric_limits<int>::max(), 1, 1}, 1)), 8 - 2);
    EXPECT_TRUE(editBounds(boxEdit(EditOp::FillBox, {9, 0, 0}, {12, 8, 8}), volume.size()).empty());

    VoxelVolume full({8, 8, 8}, 1);
    // Centred on the volume corner: voxel (0,0,0) and its three face neighbours inside the volume.
    EXPECT_EQ(applyEdit(full, sphereEdit(EditOp::CarveSphere, {0, 0, 0}, 2.0f)), -4);
    // Spheres far outside or huge do not misbehave.
    EXPECT_EQ(applyEdit(full, sphereEdit(EditOp::CarveSphere, {-1e30f, 0, 0}, 5.0f)), 0);
    EXPECT_EQ(applyEdit(full, sphereEdit(EditOp::FillSphere, {4, 4, 4}, 1e30f, 1)), 4);
    EXPECT_EQ(full.solidCount(), 512u);
    EXPECT_EQ(applyEdit(full, sphereEdit(EditOp::CarveSphere, {4, 4, 4}, std::numeric_limits<float>::infinity())), 0);
    EXPECT_EQ(applyEdit(full, sphereEdit(EditOp::CarveSphere, {4, 4, 4}, std::nanf(""))), 0);
    EXPECT_EQ(applyEdit(full, sphereEdit(EditOp::CarveSphere, {4, 4, 4}, -3.0f)), 0);

    EditCommand set;
    set.op = EditOp::SetVoxel;
    set.material = 0;
    for (glm::ivec3 at : {glm::ivec3(-1, 0, 0), glm::ivec3(0, 8, 0), glm::ivec3(0, 0, std::numeric_limits<int>::max())}) {
        set.at = at;
        EXPECT_EQ(applyEdit(full, set), 0);
        EXPECT_TRUE(editBounds(set, full.size()).empty());
    }
    set.at = {7, 7, 7};
    EXPECT_EQ(applyEdit(full, set), -1);
    EXPECT_EQ(applyEdit(full, set), 0);
    checkAgainstBruteForce(capsuleEdit(EditOp::CarveCapsule, {-10, 4, 4}, {30, 4, 4}, 2.0f), {8, 8, 8});
}

TEST(EditCommand, PaintChangesOnlySolidVoxels)
{
    VoxelVolume volume({16, 16, 16});
    applyEdit(volume, boxEdit(EditOp::FillBox, {0, 0, 0}, {16, 8, 16}, 1));
    const uint64_t solid = volume.solidCount();
    EXPECT_EQ(applyEdit(volume, sphereEdit(EditOp::Paint, {8, 8, 8}, 4.0f, 5)), 0);
    EXPECT_EQ(volume.solidCount(), solid);
    EXPECT_EQ(volume.at({8, 7, 8}), 5);
    EXPECT_EQ(volume.at({8, 8, 8}), 0);
    EXPECT_EQ(volume.at({8, 3, 8}), 1); // centre distance sqrt(20.75) > 4
}

TEST(EditCommand, CapsuleIsSphereSweptAlongSegment)
{
    // A degenerate capsule is a sphere.
    for (float r : {0.0f, 1.0f, 2.3f, 4.0f}) {
        VoxelVolume a({12, 12, 12}), b({12, 12, 12});
        applyEdit(a, capsuleEdit(EditOp::FillCapsule, {6.5f, 6.5f, 6.5f}, {6.5f, 6.5f, 6.5f}, r, 1));
        applyEdit(b, sphereEdit(EditOp::FillSphere, {6.5f, 6.5f, 6.5f}, r, 1));
        EXPECT_EQ(a.data(), b.data()) << r;
    }
    // An axis-aligned capsule through voxel centres: a thin one is a line of voxels, end caps exact.
    VoxelVolume line({12, 12, 12});
    EXPECT_EQ(applyEdit(line, capsuleEdit(EditOp::FillCapsule, {2.5f, 5.5f, 5.5f}, {9.5f, 5.5f, 5.5f}, 0.01f, 1)), 8);
    VoxelVolume rod({12, 12, 12});
    // Radius 1: a cross-section of 5 voxels for x in 2..9, plus the 2 cap tips.
    EXPECT_EQ(applyEdit(rod, capsuleEdit(EditOp::FillCapsule, {2.5f, 5.5f, 5.5f}, {9.5f, 5.5f, 5.5f}, 1.0f, 1)), 8 * 5 + 2);
}

TEST(EditCommand, OpNames)
{
    EXPECT_STREQ(editOpName(EditOp::SetVoxel), "set");
    EXPECT_STREQ(editOpName(EditOp::FillSphere), "fill_sphere");
    EXPECT_STREQ(editOpName(EditOp::CarveSphere), "carve_sphere");
    EXPECT_STREQ(editOpName(EditOp::FillBox), "fill_box");
    EXPECT_STREQ(editOpName(EditOp::CarveBox), "carve_box");
    EXPECT_STREQ(editOpName(EditOp::FillCapsule), "fill_capsule");
    EXPECT_STREQ(editOpName(EditOp::CarveCapsule), "carve_capsule");
    EXPECT_STREQ(editOpName(EditOp::Paint), "paint");
}

} // namespace
} // namespace voxel
