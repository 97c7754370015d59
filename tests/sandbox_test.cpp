// voxel-sandbox end to end, headless (no display needed): a recorded script flies the camera and
// carves, places and paints; the screenshots show it and the world's voxel count follows; bad
// scripts are refused with the key at fault.
#include <filesystem>
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "cli_test_support.h"
#include "io/image_io.h"

namespace voxel {
namespace {

namespace fs = std::filesystem;

#ifdef VOXEL_SANDBOX_PATH

test::ToolRun runSandbox(const std::string& args, const fs::path& dir) { return test::runProgram(VOXEL_SANDBOX_PATH, args, dir); }

class Sandbox : public ::testing::Test {
protected:
    void SetUp() override
    {
        dir = fs::temp_directory_path() / ("voxel-sandbox-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::remove_all(dir);
        fs::create_directories(dir);
        std::ofstream(dir / "scene.json") << R"({"world": {"size": [64, 48, 64], "generator": "terrain", "seed": 2},
            "camera": {"position": [32, 60, -20], "look_at": [32, 15, 32], "fov_deg": 60},
            "sun": {"direction": [0.3, 1.0, 0.2], "shadows": true}, "render": {"width": 64, "height": 48}})";
    }
    void TearDown() override { fs::remove_all(dir); }
    fs::path dir;
};

uint64_t solidAfter(const std::string& out)
{
    std::smatch m;
    if (!std::regex_search(out, m, std::regex("world (\\d+) -> (\\d+) solid voxels"))) return 0;
    return std::stoull(m[2]);
}

TEST_F(Sandbox, AScriptCarvesPlacesAndPaintsHeadless)
{
    std::ofstream(dir / "play.json") << R"({"events": [
        {"frame": 0, "camera": {"position": [32, 60, -20], "look_at": [32, 15, 32]}},
        {"frame": 1, "tool": "carve", "use": [0.5, 0.6]},
        {"frame": 3, "tool": "place", "material": 3, "use": [0.3, 0.7]},
        {"frame": 4, "tool": "paint", "material": 4, "use": [0.7, 0.7]},
        {"frame": 5, "frames": 5, "move": [0, 0, 1], "look": [0.01, 0]}]})";
    test::ToolRun baseline = runSandbox("--headless --scene scene.json --frames 1 --width 96 --height 64 --screenshot still.png", dir);
    ASSERT_EQ(baseline.status, 0) << baseline.err;
    test::ToolRun run = runSandbox("--headless --scene scene.json --script play.json --width 96 --height 64 --before before.png --screenshot after.png", dir);
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_NE(run.out.find("10 frames headless"), std::string::npos) << run.out;
    EXPECT_NE(run.out.find("3 tool uses"), std::string::npos) << run.out;
    // The carve takes more voxels than the one placed adds.
    EXPECT_LT(solidAfter(run.out), solidAfter(baseline.out)) << run.out << baseline.out;
    RgbaImage before = readPng(dir / "before.png"), after = readPng(dir / "after.png"), still = readPng(dir / "still.png");
    ASSERT_EQ(before.width, 96);
    EXPECT_EQ(before.rgba, still.rgba); // the first frame is the scene as it loads
    EXPECT_NE(after.rgba, before.rgba);
}

TEST_F(Sandbox, BadScriptsAndArgumentsAreRefused)
{
    std::ofstream(dir / "bad.json") << R"({"events": [{"frame": 0, "tool": "hammer"}]})";
    test::ToolRun run = runSandbox("--headless --scene scene.json --script bad.json", dir);
    EXPECT_NE(run.status, 0);
    EXPECT_NE(run.err.find("bad.json: events[0].tool"), std::string::npos) << run.err;
    run = runSandbox("--headless --scene scene.json", dir);
    EXPECT_NE(run.status, 0);
    EXPECT_NE(run.err.find("--headless needs --frames or --script"), std::string::npos) << run.err;
    run = runSandbox("--headless --frames 1 --scene missing.json", dir);
    EXPECT_NE(run.status, 0);
    EXPECT_NE(run.err.find("missing.json"), std::string::npos) << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
}

#endif

} // namespace
} // namespace voxel

namespace voxel {
namespace {

#ifdef VOXEL_SANDBOX_PATH

// In a window (lavapipe presents to Xvfb; scripts/test.sh runs this under xvfb-run): a resize in
// the middle of the run, the last screenshot of the new size at the render scale.
TEST(SandboxWindow, FollowsAResizeMidRun)
{
    if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no display: scripts/test.sh runs this test under xvfb-run";
    fs::path dir = fs::temp_directory_path() / "voxel-sandbox-window";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "scene.json") << R"({"world": {"size": [48, 32, 48], "generator": "terrain"},
        "camera": {"position": [24, 40, -20], "look_at": [24, 10, 24]}})";
    std::ofstream(dir / "resize.json") << R"({"events": [{"frame": 3, "tool": "carve", "use": [0.5, 0.6]}, {"frame": 6, "window_size": [200, 100]}]})";
    test::ToolRun run = runSandbox("--scene scene.json --script resize.json --frames 20 --width 160 --height 120 --render-scale 0.5 "
                                   "--before first.png --screenshot last.png --record recorded.json",
                                   dir);
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_NE(run.out.find("20 frames in a window"), std::string::npos) << run.out;
    RgbaImage first = readPng(dir / "first.png"), last = readPng(dir / "last.png");
    EXPECT_EQ(first.width, 80);
    EXPECT_EQ(first.height, 60);
    EXPECT_EQ(last.width, 100);
    EXPECT_EQ(last.height, 50);
    // The live session's input saved as a script holds the carve and the resize.
    const std::string recorded = test::readText(dir / "recorded.json");
    EXPECT_NE(recorded.find("\"carve\""), std::string::npos) << recorded;
    EXPECT_NE(recorded.find("window_size"), std::string::npos) << recorded;
    fs::remove_all(dir);
}

#endif

} // namespace
} // namespace voxel
