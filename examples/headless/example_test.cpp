// A game's own GoogleTest suite on the engine's test support (VoxelEngine::testing): the validated
// engine, frames, the voxel invariants and an image check.
#include <voxel/testing.h>

namespace {

using ExampleTest = voxel::testing::EngineTest;

TEST_F(ExampleTest, ACraterLeavesTheWorldExact)
{
    voxel::Engine& engine = this->engine();
    engine.createWorld({48, 24, 48});
    engine.queueEdit({voxel::fillBox({0, 0, 0}, {48, 8, 48}, 1)});
    voxel::testing::runFrames(engine, 1);
    engine.render();
    const std::vector<uint8_t> before = engine.readColor();
    engine.queueEdit({voxel::carveSphere({24, 8, 24}, 6)});
    voxel::testing::runFrames(engine, 1);
    EXPECT_TRUE(voxel::testing::voxelInvariantsHold(engine));
    EXPECT_LT(engine.worldSolidCount(), 48u * 8u * 48u);
    engine.render();
    const voxel::RenderSettings& settings = engine.renderSettings();
    EXPECT_FALSE(voxel::testing::imagesMatch(engine.readColor(), before, settings.width, settings.height)); // the crater shows
}

} // namespace
