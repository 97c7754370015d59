// The measured render policy (defaultRenderPolicy) pinned for the GPUs and lavapipe at the bench's
// image sizes, and what a frame runs from a policy (startPasses, defersMirrors), forced choices
// included. No device needed.
#include <gtest/gtest.h>

#include "render/renderer.h"

namespace voxel {
namespace {

struct Size {
    int width, height;
};
const Size k720x416{720, 416}, k1088x720{1088, 720}, k1920x1088{1920, 1088}, k4K{3840, 2160};

RenderPolicy gpu(Size size) { return defaultRenderPolicy(false, size.width, size.height); }
RenderPolicy lavapipe(Size size) { return defaultRenderPolicy(true, size.width, size.height); }

TEST(RenderPolicy, GpusAtTheBenchSizes)
{
    for (Size size : {k720x416, k1088x720, k1920x1088, k4K}) {
        SCOPED_TRACE(testing::Message() << size.width << "x" << size.height);
        const RenderPolicy p = gpu(size);
        const bool large = size.width * size.height >= 1'500'000;
        EXPECT_EQ(p.surfaceSplat, large);
        EXPECT_FALSE(p.beamPass);
        EXPECT_EQ(p.entityBeamPass, size.width * size.height >= 500'000);
        EXPECT_FALSE(p.tileQueue);
        EXPECT_EQ(p.beamTileScale, size.height >= 1620 ? 2 : 1);
        EXPECT_EQ(p.beamProof, (BeamProof{0, size.height >= 1620 ? 1 : 0, 8}));
        EXPECT_TRUE(p.sharedLevelTable);
        EXPECT_FALSE(p.storageVoxelReads);
        EXPECT_TRUE(p.predicatedWorldWalk);
        EXPECT_EQ(p.lazyClimbs, large);
        EXPECT_FALSE(p.laneBlocks);
        EXPECT_TRUE(p.singleTraceSite);
        EXPECT_TRUE(p.entitiesFirst);
        EXPECT_FALSE(p.entitiesFirstAtSingleTraceSite);
        EXPECT_EQ(p.deferMirrorsMinEntities, 1);
        EXPECT_EQ(p.deferMirrorsMaxEntities, 4096);
        EXPECT_EQ(p.sunMapTexel, 2.0f);
        EXPECT_EQ(p.splatBoxWords, 0u);
    }
    // Beam tiles of about the angle of eight pixels at 1080 rows.
    EXPECT_EQ(defaultRenderPolicy(false, 7680, 4320).beamTileScale, 4);
}

TEST(RenderPolicy, LavapipeAtTheBenchSizes)
{
    for (Size size : {k720x416, k1088x720, k1920x1088, k4K}) {
        SCOPED_TRACE(testing::Message() << size.width << "x" << size.height);
        const RenderPolicy p = lavapipe(size);
        EXPECT_FALSE(p.surfaceSplat);
        EXPECT_TRUE(p.beamPass);
        EXPECT_TRUE(p.entityBeamPass);
        EXPECT_TRUE(p.tileQueue);
        EXPECT_EQ(p.beamTileScale, 1);
        EXPECT_EQ(p.beamProof, (BeamProof{16, 0, 1}));
        EXPECT_FALSE(p.sharedLevelTable);
        EXPECT_TRUE(p.storageVoxelReads);
        EXPECT_FALSE(p.predicatedWorldWalk);
        EXPECT_FALSE(p.lazyClimbs);
        EXPECT_TRUE(p.laneBlocks);
        EXPECT_TRUE(p.singleTraceSite);
        EXPECT_TRUE(p.entitiesFirst);
        EXPECT_FALSE(p.entitiesFirstAtSingleTraceSite);
        EXPECT_LT(p.deferMirrorsMaxEntities, p.deferMirrorsMinEntities); // no frame defers
        EXPECT_EQ(p.sunMapTexel, 2.0f);
        EXPECT_EQ(p.splatBoxWords, 0u);
    }
    // A policy made as RenderPolicy{} is lavapipe's.
    const RenderPolicy made{}, chosen = lavapipe(k4K);
    EXPECT_EQ(made.beamProof, chosen.beamProof);
    EXPECT_EQ(made.tileQueue, chosen.tileQueue);
    EXPECT_EQ(made.deferMirrorsMaxEntities, chosen.deferMirrorsMaxEntities);
}

TEST(RenderPolicy, GpusSplatLargeFramesAndWalkSmallOnesFromTheCamera)
{
    const StartPasses none{false, false}, splat{true, false}, beam{false, true}, both{true, true};
    // Without entities: nothing below 1.5 M pixels, the splat alone from there.
    EXPECT_EQ(startPasses(gpu(k720x416), false), none);
    EXPECT_EQ(startPasses(gpu(k1088x720), false), none);
    EXPECT_EQ(startPasses(gpu(k1920x1088), false), splat);
    EXPECT_EQ(startPasses(gpu(k4K), false), splat);
    // With entities the beam pass collects their tile lists from 500 K pixels, beside the splat.
    EXPECT_EQ(startPasses(gpu(k720x416), true), none);
    EXPECT_EQ(startPasses(gpu(k1088x720), true), beam);
    EXPECT_EQ(startPasses(gpu(k1920x1088), true), both);
    EXPECT_EQ(startPasses(gpu(k4K), true), both);
}

TEST(RenderPolicy, LavapipeRunsTheBeamPassAtEverySize)
{
    for (Size size : {Size{64, 48}, k720x416, k4K}) {
        SCOPED_TRACE(testing::Message() << size.width << "x" << size.height);
        RenderPolicy p = lavapipe(size);
        EXPECT_EQ(startPasses(p, false), (StartPasses{false, true}));
        EXPECT_EQ(startPasses(p, true), (StartPasses{false, true}));
        // With the splat on, the beam pass runs beside it to fill the tile queue, and not without one.
        p.surfaceSplat = true;
        EXPECT_EQ(startPasses(p, false), (StartPasses{true, true}));
        p.tileQueue = false;
        EXPECT_EQ(startPasses(p, false), (StartPasses{true, false}));
        EXPECT_EQ(startPasses(p, true), (StartPasses{true, true}));
    }
}

TEST(RenderPolicy, ForcedStartPassesHoldOnGpusAtAnySize)
{
    for (Size size : {k720x416, k1088x720, k4K}) {
        SCOPED_TRACE(testing::Message() << size.width << "x" << size.height);
        RenderPolicy splat = gpu(size), beam = gpu(size);
        splat.surfaceSplat = true;
        EXPECT_EQ(startPasses(splat, false), (StartPasses{true, false}));
        beam.surfaceSplat = false;
        beam.beamPass = true;
        EXPECT_EQ(startPasses(beam, false), (StartPasses{false, true}));
    }
}

TEST(RenderPolicy, GpusDeferMirrorRaysOfFramesWithUpTo4096Entities)
{
    const RenderPolicy p = gpu(k4K);
    EXPECT_FALSE(defersMirrors(p, 1, 0)); // the world alone
    EXPECT_TRUE(defersMirrors(p, 1, 1));
    EXPECT_TRUE(defersMirrors(p, 2, 4096));
    EXPECT_FALSE(defersMirrors(p, 1, 4097));
    EXPECT_FALSE(defersMirrors(p, 0, 100)); // no mirror rays
    for (uint32_t entities : {0u, 1u, 100u, 10000u}) EXPECT_FALSE(defersMirrors(lavapipe(k4K), 1, entities)) << entities;
}

} // namespace
} // namespace voxel
