// World generators: deterministic, heights in their documented ranges, and the thesis scene holds
// its hills, floating sphere, wall and mirrors at every size.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include "core/error.h"
#include "io/scene.h"
#include "grid/generators.h"

namespace voxel {
namespace {

// Height of the topmost solid voxel + 1 in column (x,z), 0 for an empty column.
int columnTop(const VoxelVolume& volume, int x, int z)
{
    for (int y = volume.size().y - 1; y >= 0; --y)
        if (volume.at({x, y, z}) != kEmpty) return y + 1;
    return 0;
}

std::array<uint64_t, 256> histogram(const VoxelVolume& volume)
{
    std::array<uint64_t, 256> counts{};
    for (MaterialId m : volume.data()) ++counts[m];
    return counts;
}

TEST(Generators, TerrainIsDeterministicPerSeed)
{
    VoxelVolume a({48, 40, 56}), b({48, 40, 56}), c({48, 40, 56});
    generateTerrain(a, 42, 1);
    generateTerrain(b, 42, 1);
    generateTerrain(c, 43, 1);
    EXPECT_EQ(a.data(), b.data());
    EXPECT_NE(a.data(), c.data());
    // Generating over an existing volume replaces it completely.
    VoxelVolume d({48, 40, 56}, 9);
    generateTerrain(d, 42, 1);
    EXPECT_EQ(a.data(), d.data());
}

TEST(Generators, TerrainColumnsAreSolidUpToAHeightInRange)
{
    for (glm::ivec3 size : {glm::ivec3(32, 32, 32), glm::ivec3(96, 64, 80), glm::ivec3(200, 50, 20)}) {
        VoxelVolume volume(size);
        generateTerrain(volume, 7, 6);
        const auto counts = histogram(volume);
        EXPECT_EQ(counts[0] + counts[6], volume.voxelCount());
        int lowest = size.y, highest = 0;
        for (int z = 0; z < size.z; ++z)
            for (int x = 0; x < size.x; ++x) {
                const int top = columnTop(volume, x, z);
                for (int y = 0; y < top; ++y) ASSERT_EQ(volume.at({x, y, z}), 6) << "hole in column";
                lowest = std::min(lowest, top);
                highest = std::max(highest, top);
            }
        EXPECT_GE(lowest, int(0.10 * size.y) - 1);
        EXPECT_LE(lowest, int(0.10 * size.y) + 1);
        EXPECT_GE(highest, int(0.60 * size.y) - 1);
        EXPECT_LE(highest, int(0.60 * size.y) + 1);
    }
}

TEST(Generators, TerrainIsSmooth)
{
    VoxelVolume volume({128, 128, 128});
    generateTerrain(volume, 3, 1);
    int maxStep = 0;
    for (int z = 0; z < 128; ++z)
        for (int x = 1; x < 128; ++x) maxStep = std::max(maxStep, std::abs(columnTop(volume, x, z) - columnTop(volume, x - 1, z)));
    EXPECT_LE(maxStep, 6); // hills, not spikes
}

void checkThesisScene(glm::ivec3 size)
{
    SCOPED_TRACE(testing::Message() << size.x << "x" << size.y << "x" << size.z);
    VoxelVolume volume(size);
    generateThesisScene(volume);
    const auto counts = histogram(volume);
    for (int m = 1; m <= 4; ++m) EXPECT_GT(counts[size_t(m)], 0u) << "material " << m;
    EXPECT_EQ(counts[0] + counts[1] + counts[2] + counts[3] + counts[4], volume.voxelCount());

    // Hills top out near 321/512 of the height.
    int hillTop = 0;
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x)
                if (volume.at({x, y, z}) == 1) hillTop = std::max(hillTop, y + 1);
    EXPECT_NEAR(double(hillTop) / size.y, 321.0 / 512.0, 0.03);

    // The sphere floats: under each of its voxels, empty space separates it from the ground.
    int sphereLowest = size.y;
    glm::ivec3 lowestAt{0};
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x)
                if (volume.at({x, y, z}) == 4 && y < sphereLowest) {
                    sphereLowest = y;
                    lowestAt = {x, y, z};
                }
    ASSERT_LT(sphereLowest, size.y);
    ASSERT_GT(sphereLowest, 0);
    EXPECT_EQ(volume.at(lowestAt - glm::ivec3(0, 1, 0)), kEmpty);
    int gapTop = sphereLowest - 1;
    while (gapTop > 0 && volume.at({lowestAt.x, gapTop, lowestAt.z}) == kEmpty) --gapTop;
    EXPECT_GE(sphereLowest - gapTop - 1, 1) << "sphere rests on the ground";
    // ...and sits in the middle of the world.
    EXPECT_NEAR(lowestAt.x, size.x / 2.0, 2.0);
    EXPECT_NEAR(lowestAt.z, size.z / 2.0, 2.0);
}

TEST(Generators, ThesisSceneHasHillsSphereWallAndMirrors)
{
    checkThesisScene({32, 32, 32});
    checkThesisScene({128, 128, 128});
    checkThesisScene({96, 64, 80});
    checkThesisScene({64, 128, 48});
}

TEST(Generators, TinyAndFlatVolumesDoNotBreak)
{
    for (glm::ivec3 size : {glm::ivec3(1, 1, 1), glm::ivec3(2, 3, 4), glm::ivec3(5, 40, 3), glm::ivec3(64, 2, 64)}) {
        VoxelVolume volume(size);
        generateThesisScene(volume);
        generateTerrain(volume, 1, 1);
        EXPECT_LE(volume.solidCount(), volume.voxelCount());
    }
}

TEST(Generators, ThesisSceneIsDeterministic)
{
    VoxelVolume a({64, 64, 64}), b({64, 64, 64}, 3);
    generateThesisScene(a);
    generateThesisScene(b);
    EXPECT_EQ(a.data(), b.data());
}

TEST(Generators, MakeWorld)
{
    WorldDesc world;
    world.size = {40, 30, 20};
    world.generator = "empty";
    VoxelVolume empty = makeWorld(world);
    EXPECT_EQ(empty.size(), world.size);
    EXPECT_EQ(empty.solidCount(), 0u);

    world.generator = "terrain";
    world.seed = 5;
    world.material = 2;
    VoxelVolume terrain = makeWorld(world);
    VoxelVolume expected(world.size);
    generateTerrain(expected, 5, 2);
    EXPECT_EQ(terrain.data(), expected.data());

    world.generator = "thesis";
    VoxelVolume thesis = makeWorld(world);
    EXPECT_GT(histogram(thesis)[4], 0u);

    world.generator = "file";
    world.source = "/some/world.vdb";
    EXPECT_THROW(makeWorld(world), Error);
    world.generator = "mountains";
    EXPECT_THROW(makeWorld(world), Error);
    world.generator = "empty";
    world.size = {0, 10, 10};
    EXPECT_THROW(makeWorld(world), Error);
}

} // namespace
} // namespace voxel
