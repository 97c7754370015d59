// voxel::Engine, the public API, used as a game would (through voxel::testing, as a game's own suite
// would): a world built in code and one loaded from a scene file, entities spawned, moved and
// destroyed, edits queued with their events, picks, frames rendered and read back, the invariants
// after edits, bad input refused without harm. Validation on throughout.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "core/error.h"
#include "voxel/engine.h"
#include "voxel/testing.h"

namespace voxel {
namespace {

namespace fs = std::filesystem;

using EngineTest = voxel::testing::EngineTest;

TEST_F(EngineTest, WorldBuiltInCodeTakesEditsEntitiesAndPicks)
{
    Engine& e = engine();
    e.createWorld({64, 32, 64});
    EXPECT_EQ(e.worldSize(), glm::ivec3(64, 32, 64));
    EXPECT_EQ(e.worldSolidCount(), 0u);

    std::vector<EditAppliedEvent> events;
    int token = e.onEditApplied([&](const EditAppliedEvent& event) { events.push_back(event); });
    e.queueEdit({fillBox({0, 0, 0}, {64, 8, 64}, 1)});
    e.step();
    EXPECT_TRUE(voxel::testing::voxelInvariantsHold(e));
    EXPECT_EQ(e.frame(), 1);
    EXPECT_EQ(e.worldSolidCount(), 64u * 8u * 64u);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].frame, 0);
    EXPECT_TRUE(events[0].target.empty());
    EXPECT_EQ(events[0].command.op, EditOp::FillBox);

    EntitySpec crate;
    crate.name = "crate";
    crate.size = {6, 6, 6};
    crate.material = 2;
    crate.position = {32.0f, 20.0f, 32.0f};
    EntityId id = e.spawn(crate);
    EXPECT_EQ(e.findEntity("crate"), id);
    EXPECT_EQ(e.entity(id).solidVoxels, 216u);
    EXPECT_THROW(e.spawn(crate), Error); // names are unique

    // From above, the crate (its top face at y = 23) comes before the ground (y = 8).
    PickHit hit = e.pick({33.5f, 30.0f, 32.5f}, {0.0f, -1.0f, 0.0f});
    ASSERT_TRUE(hit.hit);
    EXPECT_EQ(hit.entity, id);
    EXPECT_EQ(hit.voxel, glm::ivec3(4, 5, 3));
    EXPECT_EQ(hit.normal, glm::ivec3(0, 1, 0));
    EXPECT_NEAR(hit.distance, 7.0, 1e-4);
    PickHit reference = e.pickReference({33.5, 30.0, 32.5}, {0.0, -1.0, 0.0});
    EXPECT_EQ(reference.entity, id);
    EXPECT_EQ(reference.voxel, hit.voxel);

    // An edit of the entity by name, then a move: the pick follows both.
    e.queueEdit({carveBox({0, 0, 0}, {6, 6, 6}), "crate"});
    e.step();
    ASSERT_EQ(events.size(), 2u);
    EXPECT_EQ(events[1].target, "crate");
    EXPECT_EQ(e.entity(id).solidVoxels, 0u);
    hit = e.pick({33.5f, 30.0f, 32.5f}, {0.0f, -1.0f, 0.0f});
    ASSERT_TRUE(hit.hit);
    EXPECT_FALSE(hit.entity.has_value());
    EXPECT_EQ(hit.voxel, glm::ivec3(33, 7, 32));
    e.unsubscribe(token);

    e.destroy(id);
    EXPECT_FALSE(e.findEntity("crate").has_value());
    EXPECT_THROW(e.entity(id), Error);
    EXPECT_TRUE(e.entities().empty());
}

TEST_F(EngineTest, SceneFileRendersAndReadsBack)
{
    fs::path dir = fs::temp_directory_path() / ("voxel-engine-test-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
    fs::create_directories(dir);
    std::ofstream(dir / "scene.json") << R"({
      "world": {"size": [48, 32, 48], "generator": "terrain", "seed": 5},
      "entities": [{"name": "ball", "shape": {"sphere": {"radius": 5}}, "material": 2, "position": [24, 26, 24]}],
      "camera": {"position": [24, 40, -30], "look_at": [24, 10, 24], "fov_deg": 60},
      "render": {"width": 64, "height": 48},
      "edits": [{"frame": 1, "op": "carve_sphere", "center": [24, 8, 24], "radius": 6}]})";
    Engine& e = engine();
    e.loadScene(dir / "scene.json");
    EXPECT_EQ(e.renderSettings().width, 64);
    ASSERT_TRUE(e.findEntity("ball").has_value());
    uint64_t before = e.worldSolidCount();
    e.step();
    EXPECT_EQ(e.worldSolidCount(), before); // frame 0 has no timed edit
    e.step();
    EXPECT_LT(e.worldSolidCount(), before);
    FrameTimings timings = e.render();
    EXPECT_GT(timings.totalMs, 0.0);
    std::vector<uint8_t> colour = e.readColor();
    std::vector<float> depth = e.readDepth();
    ASSERT_EQ(colour.size(), size_t(64 * 48 * 4));
    ASSERT_EQ(depth.size(), size_t(64 * 48));
    size_t hits = 0;
    for (float d : depth) hits += std::isfinite(d);
    EXPECT_GT(hits, depth.size() / 4);
    EXPECT_EQ(e.heatImage().size(), colour.size());
    // The same state renders the same frame; an edit in view changes it.
    e.render();
    EXPECT_TRUE(voxel::testing::imagesMatch(e.readColor(), colour, 64, 48));
    e.queueEdit({fillSphere({24, 20, 24}, 6, 3)});
    e.step();
    EXPECT_TRUE(voxel::testing::voxelInvariantsHold(e));
    e.render();
    fs::path diff = dir / "diff.png";
    ::testing::AssertionResult changed = voxel::testing::imagesMatch(e.readColor(), colour, 64, 48, 0, 0, diff);
    EXPECT_FALSE(changed);
    EXPECT_NE(std::string(changed.message()).find("pixels differ"), std::string::npos) << changed.message();
    EXPECT_TRUE(fs::exists(diff));

    // A broken scene is refused and leaves the loaded one as it was.
    std::ofstream(dir / "broken.json") << R"({"world": {"size": [0, 8, 8]}})";
    EXPECT_THROW(e.loadScene(dir / "broken.json"), Error);
    EXPECT_EQ(e.frame(), 3);
    EXPECT_TRUE(e.findEntity("ball").has_value());
    fs::remove_all(dir);
}

} // namespace
} // namespace voxel

namespace voxel {
namespace {

TEST(EngineTesting, DepthChecksCountEdgesAndWriteADiff)
{
    const std::vector<double> expected{1.0, 2.0, std::numeric_limits<double>::infinity(), 4.0};
    EXPECT_TRUE(testing::depthsMatch({1.0f, 2.0f, std::numeric_limits<float>::infinity(), 4.0f}, expected, 2, 2));
    const std::vector<float> off{1.0f, 2.5f, 3.0f, 4.0f}; // one distance off, one hit where the other misses
    EXPECT_FALSE(testing::depthsMatch(off, expected, 2, 2, 1e-3, 1e-4, 1));
    EXPECT_TRUE(testing::depthsMatch(off, expected, 2, 2, 1e-3, 1e-4, 2));
    fs::path diff = fs::temp_directory_path() / "voxel-depth-diff.png";
    ::testing::AssertionResult failed = testing::depthsMatch(off, expected, 2, 2, 1e-3, 1e-4, 0, diff);
    EXPECT_NE(std::string(failed.message()).find("1 pixels hit on one side only and 1 differ"), std::string::npos) << failed.message();
    EXPECT_TRUE(fs::exists(diff));
    fs::remove(diff);
}

} // namespace
} // namespace voxel
