// End-to-end `voxel render` through the real binary: outputs, depth against the CPU reference, and
// bad input (one line on stderr, non-zero exit, nothing written); `voxel bench`'s mode and size picks
// and its render suite on a scene file.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_support.h"
#include "depth_compare.h"
#include "io/image_io.h"
#include "io/scene.h"
#include "io/scene_world.h"
#include "grid/cpu_raycaster.h"
#include "grid/edit_command.h"
#include "grid/shapes.h"

#include <glm/gtc/quaternion.hpp>

namespace voxel {
namespace {

namespace fs = std::filesystem;

using test::readText;
using test::ToolRun;

// Runs the voxel binary with validation on; stdout goes to `out` when given.
ToolRun runTool(const std::string& args, const fs::path& dir, std::string* out = nullptr)
{
    ToolRun run = test::runTool(args, dir);
    if (out) *out = run.out;
    return run;
}

class CliRender : public ::testing::Test {
protected:
    void SetUp() override
    {
        dir = fs::temp_directory_path() / ("voxel-cli-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "-" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    void write(const std::string& name, const std::string& text) { std::ofstream(dir / name) << text; }
    fs::path dir;
};

const char* kScene = R"({
  "world": {"size": [64, 48, 64], "generator": "terrain", "seed": 3},
  "camera": {"position": [70.5, 60, -20], "look_at": [32, 10, 32], "fov_deg": 55},
  "sun": {"direction": [0.3, 1.0, 0.2], "shadows": true},
  "render": {"width": 96, "height": 64, "reflections": 1},
  "edits": [{"frame": 0, "op": "carve_sphere", "center": [32, 20, 32], "radius": 9},
            {"frame": 0, "op": "fill_box", "min": [5, 30, 5], "max": [15, 40, 15], "material": 3}]
})";

TEST_F(CliRender, WritesImageDepthAndHeatmapMatchingTheCpuReference)
{
    write("scene.json", kScene);
    ToolRun run = runTool("render " + (dir / "scene.json").string() + " --out " + (dir / "out.png").string() + " --depth " +
                          (dir / "depth.pfm").string() + " --heatmap " + (dir / "heat.png").string(),
                      dir);
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_EQ(run.err.find("validation"), std::string::npos) << run.err;
    RgbaImage image = readPng(dir / "out.png");
    EXPECT_EQ(image.width, 96);
    EXPECT_EQ(image.height, 64);
    EXPECT_TRUE(fs::exists(dir / "heat.png"));

    Scene scene = loadScene(dir / "scene.json");
    VoxelVolume world = buildWorldVolume(scene);
    for (const auto& e : scene.edits) applyEdit(world, e.command);
    std::vector<double> reference = referenceDepth(world, sceneCamera(scene), 96, 64);
    FloatImage depth = readPfm(dir / "depth.pfm");
    ASSERT_EQ(depth.values.size(), reference.size());
    size_t hits = 0;
    for (double t : reference) hits += std::isinf(t) ? 0 : 1;
    EXPECT_LE(test::depthMismatches(depth.values, reference), 3u);
    EXPECT_GT(hits, reference.size() / 4);
}

TEST_F(CliRender, EntitiesAndEntityEditsMatchTheCpuReference)
{
    write("scene.json", R"({
      "world": {"size": [64, 40, 64], "generator": "terrain", "seed": 9},
      "entities": [
        {"name": "crate", "shape": {"box": {"size": [12, 8, 10]}}, "material": 6, "position": [30, 30, 30], "rotation": [0.9, 0.2, 0.35, 0.1]},
        {"name": "ball", "shape": {"sphere": {"radius": 6}}, "material": 4, "position": [40, 28, 36], "rotation": [1, 0, 0, 0]}
      ],
      "camera": {"position": [32, 45, -15], "look_at": [34, 25, 33], "fov_deg": 50},
      "render": {"width": 80, "height": 60, "reflections": 0},
      "edits": [{"frame": 0, "op": "carve_sphere", "target": "crate", "center": [6, 8, 5], "radius": 4.5},
                {"frame": 2, "op": "carve_sphere", "target": "ball", "center": [6, 6, 6], "radius": 10}]
    })");
    // Two frames: the crate's edit (frame 0) applies, the ball's (frame 2) does not.
    ToolRun run = runTool("render " + (dir / "scene.json").string() + " --frames 2 --out " + (dir / "out.png").string() + " --depth " +
                              (dir / "depth.pfm").string(),
                          dir);
    ASSERT_EQ(run.status, 0) << run.err;
    Scene scene = loadScene(dir / "scene.json");
    VoxelVolume world = buildWorldVolume(scene);
    VoxelVolume crate = makeBoxVolume({12, 8, 10}, 6);
    applyEdit(crate, scene.edits[0].command);
    VoxelVolume ball = makeSphereVolume(6.0f, 4);
    std::vector<CpuEntity> entities = {{&crate, glm::dvec3(30, 30, 30), glm::normalize(glm::dquat(0.9, 0.2, 0.35, 0.1))},
                                       {&ball, glm::dvec3(40, 28, 36), glm::dquat(1, 0, 0, 0)}};
    std::vector<double> reference = referenceDepth(world, entities, sceneCamera(scene), 80, 60);
    FloatImage depth = readPfm(dir / "depth.pfm");
    size_t bad = test::depthMismatches(depth.values, reference, 2e-3, 2e-4), onEntity = 0;
    CameraBasis basis = cameraBasis(sceneCamera(scene));
    for (size_t i = 0; i < reference.size(); ++i) {
        int hit = -1;
        traceSceneCpu(world, entities, glm::dvec3(scene.camera.position), pixelRay(basis, int(i % 80), int(i / 80), 80, 60), &hit);
        onEntity += hit >= 0;
    }
    EXPECT_LE(bad, 3u);
    EXPECT_GT(onEntity, 100u);
}

TEST_F(CliRender, BadInputGivesOneLineAndWritesNothing)
{
    write("broken.json", "{\"world\": {\"size\": [64, 64,]}}");
    write("unknown.json", "{\"world\": {\"size\": [64, 64, 64], \"colour\": 1}}");
    write("absurd.json", "{\"world\": {\"size\": [100000, 100000, 100000]}}");
    for (const char* scene : {"broken.json", "unknown.json", "absurd.json", "missing.json"}) {
        ToolRun run = runTool("render " + (dir / scene).string() + " --out " + (dir / "out.png").string(), dir);
        EXPECT_NE(run.status, 0) << scene;
        EXPECT_FALSE(run.err.empty()) << scene;
        EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << scene << ": " << run.err;
        EXPECT_FALSE(fs::exists(dir / "out.png")) << scene;
    }
    write("scene.json", kScene);
    ToolRun noOut = runTool("render " + (dir / "scene.json").string(), dir);
    EXPECT_NE(noOut.status, 0);
    ToolRun badFlag = runTool("render " + (dir / "scene.json").string() + " --out x.png --widht 3", dir);
    EXPECT_NE(badFlag.status, 0);
    EXPECT_NE(badFlag.err.find("--widht"), std::string::npos);
    EXPECT_EQ(runTool("render --help", dir).status, 0);
}

// --modes and --sizes narrow the render suite to the rows asked for, in the suite's order of modes;
// an unknown mode or a malformed size is one line on stderr and a non-zero exit.
TEST_F(CliRender, BenchRunsTheModesAndSizesAskedFor)
{
    std::string table;
    ToolRun run = runTool("bench --quick --only render --frames 1 --modes octree+shadows,plain --sizes 64x48,40x24", dir, &table);
    ASSERT_EQ(run.status, 0) << run.err;
    std::vector<std::string> rendered;
    std::istringstream lines(table);
    for (std::string line; std::getline(lines, line);) {
        std::istringstream words(line);
        std::string suite, mode, size;
        words >> suite >> mode >> size;
        if (suite == "render" && size.find('x') != std::string::npos) rendered.push_back(mode + " " + size);
    }
    EXPECT_EQ(rendered, (std::vector<std::string>{"plain 64x48", "octree+shadows 64x48", "plain 40x24", "octree+shadows 40x24"})) << table;
    // The start bound by flag: either reports its start pass's time.
    for (const char* start : {"splat", "beam"}) {
        std::string out;
        ToolRun started = runTool(std::string("bench --quick --only render --frames 1 --modes octree --sizes 64x48 --start ") + start, dir, &out);
        ASSERT_EQ(started.status, 0) << started.err;
        EXPECT_NE(out.find("start passes"), std::string::npos) << start << ": " << out;
    }
    // The ground camera by flag: its rows say so (the thesis camera's do not).
    std::string ground;
    ToolRun grounded = runTool("bench --quick --only render --frames 1 --modes octree --sizes 64x48 --camera ground", dir, &ground);
    ASSERT_EQ(grounded.status, 0) << grounded.err;
    EXPECT_NE(ground.find("ground camera"), std::string::npos) << ground;
    EXPECT_EQ(table.find("ground camera"), std::string::npos) << table;
    for (const char* bad : {"--modes octree,shiny", "--modes octree --sizes 64", "--sizes 64x48x2", "--sizes 4x48", "--start both", "--camera sky", "--camera ground:0", "--camera ground:x"}) {
        ToolRun rejected = runTool(std::string("bench --quick --only render --frames 1 ") + bad, dir);
        EXPECT_NE(rejected.status, 0) << bad;
        EXPECT_EQ(std::count(rejected.err.begin(), rejected.err.end(), '\n'), 1) << bad << ": " << rejected.err;
    }
}

// --scene runs the render suite on a scene file: its world, camera, entities and render size, the
// same rows as the thesis scene's, named by the file; a scene that cannot be read is one line on
// stderr and a non-zero exit, before any work.
TEST_F(CliRender, BenchRunsTheRenderSuiteOnAScene)
{
    write("terrain.json", R"({
      "world": {"size": [48, 32, 40], "generator": "terrain", "seed": 4},
      "entities": [{"name": "ball", "shape": {"sphere": {"radius": 4}}, "material": 4, "position": [24, 26, 20]}],
      "camera": {"position": [60, 40, -10], "look_at": [24, 12, 20], "fov_deg": 55},
      "render": {"width": 40, "height": 24}
    })");
    std::string json;
    ToolRun run = runTool("bench --quick --frames 1 --json --scene " + (dir / "terrain.json").string(), dir, &json);
    ASSERT_EQ(run.status, 0) << run.err;
    std::vector<std::string> rendered;
    const nlohmann::json results = nlohmann::json::parse(json)["results"];
    for (const nlohmann::json& row : results) {
        const std::string suite = row["suite"], name = row["name"], detail = row["detail"];
        EXPECT_TRUE(suite == "render" || suite == "memory") << suite; // no other suite
        if (suite != "render") continue;
        rendered.push_back(name);
        EXPECT_NE(detail.find("scene terrain.json 48x32x40, 1 entities"), std::string::npos) << detail;
    }
    // Every mode at the scene's render size, then the rebuild after an edit.
    EXPECT_EQ(rendered, (std::vector<std::string>{"plain 40x24", "octree without beam 40x24", "octree 40x24", "octree+shadows 40x24",
                                                  "octree+shadows+reflections 40x24", "rebuild after an edit"}))
        << json;
    // --sizes replaces the scene's size; the table names the scene in its detail column.
    std::string table;
    ToolRun sized = runTool("bench --quick --frames 1 --modes octree --sizes 32x16 --scene " + (dir / "terrain.json").string(), dir, &table);
    ASSERT_EQ(sized.status, 0) << sized.err;
    EXPECT_NE(table.find("octree 32x16"), std::string::npos) << table;
    EXPECT_NE(table.find("scene terrain.json 48x32x40"), std::string::npos) << table;
    EXPECT_EQ(table.find("40x24"), std::string::npos) << table;

    write("broken.json", "{\"world\": {\"size\": [64, 64,]}}");
    for (const std::string& bad : {(dir / "missing.json").string(), (dir / "broken.json").string(), dir.string()}) {
        ToolRun rejected = runTool("bench --quick --frames 1 --scene " + bad, dir);
        EXPECT_NE(rejected.status, 0) << bad;
        EXPECT_EQ(std::count(rejected.err.begin(), rejected.err.end(), '\n'), 1) << bad << ": " << rejected.err;
        EXPECT_NE(rejected.err.find("voxel bench: --scene: "), std::string::npos) << rejected.err;
        EXPECT_EQ(rejected.out, "") << bad;
    }
    // The scene brings its own camera and world.
    for (const char* flag : {" --camera ground", " --world 64"}) {
        ToolRun rejected = runTool("bench --quick --frames 1 --scene " + (dir / "terrain.json").string() + flag, dir);
        EXPECT_NE(rejected.status, 0) << flag;
        EXPECT_EQ(std::count(rejected.err.begin(), rejected.err.end(), '\n'), 1) << flag << ": " << rejected.err;
    }
}

} // namespace
} // namespace voxel
