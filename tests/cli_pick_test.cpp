// `voxel pick` end to end: entities are picked as well as the world, named in the output with the
// voxel in their own local coordinates, and the GPU and --cpu picks agree.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_support.h"

namespace voxel {
namespace {

namespace fs = std::filesystem;

// Runs `voxel pick` on the scene with validation on and returns its parsed JSON line.
nlohmann::json pickJson(const fs::path& scene, const std::string& args)
{
    test::ToolRun run = test::runTool("pick " + scene.string() + " " + args + " --json", scene.parent_path());
    EXPECT_EQ(run.status, 0) << args << ": " << run.err;
    return nlohmann::json::parse(run.out);
}

TEST(CliPick, FindsEntitiesAndTheWorldBehindThem)
{
    fs::path dir = fs::temp_directory_path() / ("voxel-cli-pick-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
    fs::create_directories(dir);
    // A crate centred on (40, 20, 80), turned 30 degrees about y, in front of a wall of the world.
    std::ofstream(dir / "scene.json") << R"({
      "world": {"size": [80, 40, 160], "generator": "empty"},
      "entities": [{"name": "crate", "shape": {"box": {"size": [8, 8, 8]}}, "material": 2,
                    "position": [40, 20, 80], "rotation": [0.9659258, 0, 0.258819, 0]}],
      "edits": [{"frame": 0, "op": "fill_box", "min": [0, 0, 150], "max": [80, 40, 160], "material": 1}]})";
    for (const char* how : {"", "--cpu"}) {
        nlohmann::json crate = pickJson(dir / "scene.json", std::string("--origin 40,20,0 --dir 0.01,0,1 ") + how);
        EXPECT_EQ(crate["hit"], true) << how;
        EXPECT_EQ(crate["volume"], "crate") << how;
        EXPECT_EQ(crate["voxel"], nlohmann::json::array({7, 4, 0})) << how;
        EXPECT_EQ(crate["normal"], nlohmann::json::array({0, 0, -1})) << how;
        EXPECT_NEAR(crate["distance"].get<double>(), 74.95223, 1e-4) << how;
        EXPECT_EQ(crate["material"], 2) << how;
        // Beside the crate the ray goes on to the world's wall.
        nlohmann::json wall = pickJson(dir / "scene.json", std::string("--origin 10,20,0 --dir 0,0,1 ") + how);
        EXPECT_EQ(wall["volume"], "world") << how;
        EXPECT_EQ(wall["voxel"], nlohmann::json::array({10, 20, 150})) << how;
        EXPECT_EQ(wall["distance"], 150.0) << how;
        // Before frame 0's edit there is no wall: a miss.
        EXPECT_EQ(pickJson(dir / "scene.json", std::string("--origin 10,20,0 --dir 0,0,1 --frames 0 ") + how)["hit"], false) << how;
    }
    fs::remove_all(dir);
}

} // namespace
} // namespace voxel
