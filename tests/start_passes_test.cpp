// Which start passes a frame runs (chooseStartPasses): the GPUs' choices by image size and entities,
// lavapipe's, and the forced ones the tests and `voxel bench --start` use. No device needed.
#include <gtest/gtest.h>

#include "render/renderer.h"

namespace voxel {
namespace {

constexpr size_t k720x416 = 720 * 416, k1088x720 = 1088 * 720, k1920x1088 = 1920 * 1088, k4K = 3840 * 2160;

bool same(StartPasses a, StartPasses b) { return a.splat == b.splat && a.beam == b.beam; }

TEST(StartPasses, GpusSplatLargeFramesAndWalkSmallOnesFromTheCamera)
{
    const StartPasses none{false, false}, splat{true, false}, beam{false, true}, both{true, true};
    // Without entities: nothing below 1.5 M pixels, the splat alone from there.
    EXPECT_TRUE(same(chooseStartPasses(false, k720x416, false, -1, false), none));
    EXPECT_TRUE(same(chooseStartPasses(false, k1088x720, false, -1, false), none));
    EXPECT_TRUE(same(chooseStartPasses(false, k1920x1088, false, -1, false), splat));
    EXPECT_TRUE(same(chooseStartPasses(false, k4K, false, -1, false), splat));
    // With entities the beam pass collects their tile lists from 500 K pixels, beside the splat.
    EXPECT_TRUE(same(chooseStartPasses(false, k720x416, true, -1, false), none));
    EXPECT_TRUE(same(chooseStartPasses(false, k1088x720, true, -1, false), beam));
    EXPECT_TRUE(same(chooseStartPasses(false, k4K, true, -1, false), both));
}

TEST(StartPasses, LavapipeRunsTheBeamPassAtEverySize)
{
    for (size_t pixels : {size_t(64 * 48), k720x416, k4K}) {
        EXPECT_TRUE(same(chooseStartPasses(true, pixels, false, -1, true), StartPasses{false, true})) << pixels;
        EXPECT_TRUE(same(chooseStartPasses(true, pixels, true, -1, true), StartPasses{false, true})) << pixels;
        // Forced on, the splat runs beside the beam pass, which fills lavapipe's tile queue.
        EXPECT_TRUE(same(chooseStartPasses(true, pixels, false, 1, true), StartPasses{true, true})) << pixels;
        EXPECT_TRUE(same(chooseStartPasses(true, pixels, false, 1, false), StartPasses{true, false})) << pixels;
    }
}

TEST(StartPasses, ForcedChoicesHoldOnGpusAtAnySize)
{
    // The splat forced on runs at any size; forced off, the beam pass takes its place from 500 K pixels.
    EXPECT_TRUE(same(chooseStartPasses(false, k720x416, false, 1, false), StartPasses{true, false}));
    EXPECT_TRUE(same(chooseStartPasses(false, k1088x720, false, 0, false), StartPasses{false, true}));
    EXPECT_TRUE(same(chooseStartPasses(false, k4K, false, 0, false), StartPasses{false, true}));
    EXPECT_TRUE(same(chooseStartPasses(false, k720x416, false, 0, false), StartPasses{false, false}));
}

} // namespace
} // namespace voxel
