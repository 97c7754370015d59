// The `voxel` commands as a new user meets them, through the real binary: every output path checked
// before any work and all outputs written or none, repeated flags, list flags with unknown items,
// one rule for frame counts, image sequences, the summary line, file shapes' materials, errors that
// name the scene key, and `voxel info` agreeing with `voxel import`.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/log.h"
#include "cli_test_support.h"
#include "depth_compare.h"
#include "io/image_io.h"
#include "io/native_volume.h"
#include "io/scene.h"
#include "io/scene_world.h"
#include "grid/cpu_raycaster.h"
#include "grid/edit_command.h"
#include "grid/shapes.h"

namespace voxel {
namespace {

namespace fs = std::filesystem;

using test::readText;
using test::runTool;
using test::ToolRun;

size_t lines(const std::string& text) { return size_t(std::count(text.begin(), text.end(), '\n')); }

class CliOutputs : public ::testing::Test {
protected:
    void SetUp() override
    {
        dir = fs::temp_directory_path() / concat("voxel-cli-outputs-", ::getpid(), "-", ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir / "o");
    }
    void TearDown() override { fs::remove_all(dir); }
    fs::path write(const std::string& name, const std::string& text)
    {
        std::ofstream(dir / name) << text;
        return dir / name;
    }
    // The files in `folder`, temporaries included.
    std::set<std::string> filesIn(const fs::path& folder) const
    {
        std::set<std::string> names;
        for (const auto& entry : fs::directory_iterator(folder)) names.insert(entry.path().filename().string());
        return names;
    }
    fs::path dir;
};

// 64^3 terrain, a frame-0 block in the sky the camera sees, and a second block at frame 2.
const char* kScene = R"({
  "world": {"size": [64, 64, 64], "generator": "terrain", "seed": 3},
  "camera": {"position": [32, 60, -40], "look_at": [32, 30, 32], "fov_deg": 50},
  "sun": {"direction": [0.3, 1.0, 0.2], "shadows": false},
  "render": {"width": 64, "height": 48, "reflections": 0},
  "edits": [{"frame": 0, "op": "fill_box", "min": [20, 44, 20], "max": [30, 54, 30], "material": 4},
            {"frame": 2, "op": "fill_box", "min": [36, 44, 20], "max": [46, 54, 30], "material": 2}]
})";

TEST_F(CliOutputs, RenderChecksEveryOutputBeforeAnyWorkAndWritesNone)
{
    write("scene.json", kScene);
    const std::set<std::string> before = filesIn(dir);
    // Each: the arguments after "render scene.json", and what the one line of error must name.
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--out o/x.png --depth o/x.png", "--depth o/x.png: the file name must end in .pfm"},
        {"--out o/x.png --heatmap ./o/../o/x.png", "the same file as --out o/x.png"},
        {"--out o/x.png --depth /nonexistent/d.pfm", "--depth /nonexistent/d.pfm: no such folder"},
        {"--out o/x.jpg", "--out o/x.jpg: the file name must end in .png"},
        {"--out o/x.png --out o/y.png", "--out: given more than once"},
        {"--out o/x.png --frames 2 --frames 3", "--frames: given more than once"},
        {"--out o/x.png --no-octree --no-octree", "--no-octree: given more than once"},
        {"--out o", "--out o: the file name must end in .png"},
        {"--out o/x.png --heatmap o/h.png --heatmap o/i.png", "--heatmap: given more than once"},
        {"--out o/x.png --depth scene.pfm --heatmap o", "--heatmap o: the file name must end in .png"},
        {"--out o/frame_%d.png --frames 2 --every 1 --depth o/d.pfm", "--depth o/d.pfm: --every writes one file per image"},
        {"--out o/frame.png --frames 2 --every 1", "--out o/frame.png: --every writes one file per image"},
        {"--out o/frame_%d.png --frames 3 --every 2", "--frames 3 is not a multiple of --every 2"},
        {"--out o/frame_%d.png --frames 0 --every 1", "--every 1: more than --frames 0"},
        {"--out o/f%s.png", "'%' must begin a frame number"},
        {"--out o/f%d_%d.png", "more than one frame number"},
        {"--out o/x.png --frames -1", "--frames: must be in 0..1000000"},
    };
    for (const auto& [args, message] : cases) {
        SCOPED_TRACE(args);
        const ToolRun run = runTool("render scene.json " + args, dir);
        EXPECT_NE(run.status, 0);
        EXPECT_EQ(lines(run.err), 1u) << run.err;
        EXPECT_NE(run.err.find(message), std::string::npos) << run.err;
        EXPECT_TRUE(filesIn(dir / "o").empty());
        std::set<std::string> after = filesIn(dir);
        after.erase("stdout.txt");
        after.erase("stderr.txt");
        EXPECT_EQ(after, before);
    }
}

TEST_F(CliOutputs, SimulateAndImportCheckTheirOutputsToo)
{
    write("scene.json", kScene);
    write("model.vdb", "not read: the output is checked first");
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"simulate scene.json --steps 1 --out o/state.png", "--out o/state.png: the file name must end in .json"},
        {"simulate scene.json --steps 1 --out /nonexistent/state.json", "no such folder"},
        {"simulate scene.json --steps 1 --steps 2 --out o/state.json", "--steps: given more than once"},
        {"simulate scene.json --steps 1 --out scene.json", "--out scene.json: is an input of the command"},
        {"import model.vdb --out o/model.vdb", "--out o/model.vdb: the file name must end in .vvol"},
        {"import model.vdb --out /nonexistent/model.vvol", "no such folder"},
        {"import model.vdb --out o/a.vvol --out o/b.vvol", "--out: given more than once"},
        {"import model.vdb --out o/a.vvol --grid a --grid b", "--grid: given more than once"},
        {"pick scene.json --origin 1,2,3 --dir 0,1,0 --json --json", "--json: given more than once"},
        {"bench --quick --quick", "--quick: given more than once"},
    };
    for (const auto& [args, message] : cases) {
        SCOPED_TRACE(args);
        const ToolRun run = runTool(args, dir);
        EXPECT_NE(run.status, 0);
        EXPECT_EQ(lines(run.err), 1u) << run.err;
        EXPECT_NE(run.err.find(message), std::string::npos) << run.err;
        EXPECT_TRUE(filesIn(dir / "o").empty());
    }
    EXPECT_EQ(readText(dir / "scene.json"), kScene);
}

TEST_F(CliOutputs, RenderSaysWhatItWroteInOneLine)
{
    write("scene.json", kScene);
    const ToolRun run = runTool("render scene.json --out o/x.png --depth o/x.pfm --heatmap o/heat.png", dir);
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_EQ(lines(run.out), 1u) << run.out;
    EXPECT_TRUE(std::regex_search(run.out, std::regex("^rendered 64x48 after 1 frame in [0-9.]+ ms GPU: o/x.png, o/x.pfm, o/heat.png\n$"))) << run.out;
    EXPECT_EQ(filesIn(dir / "o"), (std::set<std::string>{"x.png", "x.pfm", "heat.png"})); // no temporaries left
}

// One rule for every command: N >= 0 frames, the world after them; 0 is the world before any timed edit.
TEST_F(CliOutputs, FrameCountZeroIsTheWorldBeforeAnyTimedEdit)
{
    const fs::path scenePath = write("scene.json", kScene);
    const Scene scene = loadScene(scenePath);
    const VoxelVolume initial = buildWorldVolume(scene);
    VoxelVolume edited = initial;
    applyEdit(edited, scene.edits[0].command);
    for (int frames : {0, 1}) {
        SCOPED_TRACE(frames);
        const ToolRun run = runTool(concat("render scene.json --frames ", frames, " --out o/f.png --depth o/f", frames, ".pfm"), dir);
        ASSERT_EQ(run.status, 0) << run.err;
        EXPECT_NE(run.out.find(concat("after ", frames, frames == 1 ? " frame " : " frames ")), std::string::npos) << run.out;
        const std::vector<double> reference = referenceDepth(frames == 0 ? initial : edited, sceneCamera(scene), 64, 48);
        EXPECT_LE(test::depthMismatches(readPfm(dir / "o" / concat("f", frames, ".pfm")).values, reference), 3u);
    }
    const FloatImage before = readPfm(dir / "o/f0.pfm"), after = readPfm(dir / "o/f1.pfm");
    size_t changed = 0;
    for (size_t i = 0; i < before.values.size(); ++i) changed += before.values[i] != after.values[i];
    EXPECT_GT(changed, 50u);

    // pick: straight down through the frame-0 block.
    const ToolRun pick0 = runTool("pick scene.json --origin 25.5,63,25.5 --dir 0,-1,0 --frames 0 --json", dir);
    const ToolRun pick1 = runTool("pick scene.json --origin 25.5,63,25.5 --dir 0,-1,0 --frames 1 --json", dir);
    ASSERT_EQ(pick0.status, 0) << pick0.err;
    ASSERT_EQ(pick1.status, 0) << pick1.err;
    EXPECT_NE(nlohmann::json::parse(pick0.out)["material"], 4) << pick0.out;
    EXPECT_EQ(nlohmann::json::parse(pick1.out)["voxel"], nlohmann::json::array({25, 53, 25})) << pick1.out;

    const ToolRun simulate = runTool("simulate scene.json --steps 0 --out o/state.json", dir);
    ASSERT_EQ(simulate.status, 0) << simulate.err;
    std::ifstream in(dir / "o/state.json");
    EXPECT_EQ(nlohmann::json::parse(in)["world"]["solid_voxels"].get<uint64_t>(), initial.solidCount());
}

TEST_F(CliOutputs, EveryKWritesAnImageSequenceOfOneRun)
{
    write("scene.json", kScene);
    const ToolRun run = runTool("render scene.json --frames 6 --every 2 --out o/frame_%04d.png --depth o/depth_%d.pfm", dir);
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_EQ(filesIn(dir / "o"),
              (std::set<std::string>{"frame_0002.png", "frame_0004.png", "frame_0006.png", "depth_2.pfm", "depth_4.pfm", "depth_6.pfm"}));
    EXPECT_EQ(lines(run.out), 1u) << run.out;
    EXPECT_NE(run.out.find("3 images of 64x48 after frames 2 to 6 every 2"), std::string::npos) << run.out;
    EXPECT_NE(run.out.find("o/frame_0002.png ... o/frame_0006.png, o/depth_2.pfm ... o/depth_6.pfm"), std::string::npos) << run.out;
    // The frame-2 block appears in the third frame: between the first two images, not after.
    const RgbaImage a = readPng(dir / "o/frame_0002.png"), b = readPng(dir / "o/frame_0004.png"), c = readPng(dir / "o/frame_0006.png");
    EXPECT_NE(a.rgba, b.rgba);
    EXPECT_EQ(b.rgba, c.rgba);
    EXPECT_NE(readPfm(dir / "o/depth_2.pfm").values, readPfm(dir / "o/depth_4.pfm").values);
}

// A file shape keeps its own materials unless the entity gives one, which then colours every voxel.
TEST_F(CliOutputs, AnEntitysMaterialOverridesItsFilesMaterials)
{
    writeNativeVolume(dir / "crate.vvol", makeBoxVolume({12, 10, 12}, 2));
    auto scene = [&](const std::string& name, const std::string& shapeAndMaterial) {
        write(name, concat(R"({"world": {"size": [64, 64, 64], "generator": "empty"},
          "camera": {"position": [40, 40, 0], "look_at": [32, 32, 32], "fov_deg": 40},
          "render": {"width": 64, "height": 48, "reflections": 0},
          "entities": [{"name": "crate", "position": [32, 32, 32], )",
                           shapeAndMaterial, "}]}"));
        const ToolRun run = runTool(concat("render ", name, " --out o/", name, ".png"), dir);
        EXPECT_EQ(run.status, 0) << run.err;
        return readPng(dir / "o" / (name + ".png")).rgba;
    };
    const auto fileRed = scene("file-red", R"("shape": {"file": {"path": "crate.vvol"}}, "material": 4)");
    const auto fileOwn = scene("file-own", R"("shape": {"file": {"path": "crate.vvol"}})");
    const auto boxRed = scene("box-red", R"("shape": {"box": {"size": [12, 10, 12]}}, "material": 4)");
    const auto boxStone = scene("box-stone", R"("shape": {"box": {"size": [12, 10, 12]}}, "material": 2)");
    EXPECT_EQ(fileRed, boxRed);
    EXPECT_EQ(fileOwn, boxStone);
    EXPECT_NE(fileRed, fileOwn);
}

TEST_F(CliOutputs, ABrokenEntityFileNamesTheSceneFileAndKey)
{
    write("crate.vvol", "not a volume");
    write("scene.json", R"({"world": {"size": [32, 32, 32]},
      "entities": [{"name": "ball", "shape": {"sphere": {"radius": 3}}},
                   {"name": "crate", "shape": {"file": {"path": "crate.vvol"}}}]})");
    for (const char* command : {"render scene.json --out o/x.png", "simulate scene.json --steps 1 --out o/s.json"}) {
        SCOPED_TRACE(command);
        const ToolRun run = runTool(command, dir);
        EXPECT_NE(run.status, 0);
        EXPECT_EQ(lines(run.err), 1u) << run.err;
        EXPECT_NE(run.err.find("scene.json: entities[1].shape.file.path: "), std::string::npos) << run.err;
        EXPECT_NE(run.err.find("crate.vvol"), std::string::npos) << run.err;
        EXPECT_TRUE(filesIn(dir / "o").empty());
    }
}

// Enable once engine/io/scene_world.cpp names the key of a world source it cannot load.
TEST_F(CliOutputs, ABrokenWorldSourceNamesTheSceneFileAndKey)
{
    write("world.vvol", "not a volume");
    write("scene.json", R"({"world": {"size": [32, 32, 32], "source": "world.vvol"}})");
    const ToolRun run = runTool("render scene.json --out o/x.png", dir);
    EXPECT_NE(run.status, 0);
    EXPECT_EQ(lines(run.err), 1u) << run.err;
    EXPECT_NE(run.err.find("scene.json: world.source: "), std::string::npos) << run.err;
}

TEST_F(CliOutputs, BenchRefusesListItemsItDoesNotKnow)
{
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--only bogus", "--only: unknown suite 'bogus' (the suites are render, entities, edit, import and ecs)"},
        {"--only ecs,bogus", "'bogus'"},
        {"--only ,", "--only: expected a comma-separated list"},
        {"--modes ,", "--modes: expected a comma-separated list"},
        {"--only ecs --modes plain", "--modes: used by the render suite only"},
        {"--only ecs --sizes 64x48", "--sizes: used by the render suite only"},
        {"--only render --entities 10", "--entities: used by the entities suite only"},
        {"--only import --camera ground", "--camera: used by the render and entities suites only"},
        {"--only ecs --start beam", "--start: used by the render and entities suites only"},
        {"--only render --modes shiny", "--modes: 'shiny' is not one of plain"},
        {"--camera sky", "--camera: 'sky' is not thesis, ground"},
        {"--start both", "--start: 'both' is not splat or beam"},
    };
    for (const auto& [args, message] : cases) {
        SCOPED_TRACE(args);
        const ToolRun run = runTool("bench --quick " + args, dir);
        EXPECT_NE(run.status, 0);
        EXPECT_EQ(lines(run.err), 1u) << run.err;
        EXPECT_NE(run.err.find(message), std::string::npos) << run.err;
        EXPECT_EQ(run.out, "");
    }
}

TEST_F(CliOutputs, HelpListsEveryEnvironmentVariableOfTheReadme)
{
    const std::string readme = readText(fs::path(__FILE__).parent_path().parent_path() / "README.md");
    const size_t start = readme.find("## The `voxel` command");
    ASSERT_NE(start, std::string::npos);
    const std::string section = readme.substr(start, readme.find("\n## ", start + 1) - start);
    const ToolRun help = runTool("--help", dir);
    ASSERT_EQ(help.status, 0);
    std::set<std::string> variables;
    const std::regex variable("VOXEL_[A-Z_]+");
    for (auto it = std::sregex_iterator(section.begin(), section.end(), variable); it != std::sregex_iterator(); ++it) variables.insert(it->str());
    EXPECT_GE(variables.size(), 3u) << section;
    for (const std::string& name : variables) EXPECT_NE(help.out.find(name), std::string::npos) << name << " is not in voxel --help:\n" << help.out;
}

// --- .vdb files made here with vdb_tool -------------------------------------------------------------

class CliVdb : public CliOutputs {
protected:
    void SetUp() override
    {
        if (std::system("command -v vdb_tool > /dev/null 2>&1") != 0) GTEST_SKIP() << "vdb_tool is not installed";
        CliOutputs::SetUp();
    }
    void make(const std::string& name, const std::string& actions)
    {
        const std::string command = concat("vdb_tool ", actions, " -write ", (dir / name).string(), " > /dev/null 2>&1");
        ASSERT_EQ(std::system(command.c_str()), 0) << command;
    }
};

// docs/vdb-import.md: a voxel larger than the asset is an error, not a one-voxel volume.
TEST_F(CliVdb, ImportRefusesAVoxelLargerThanTheGrid)
{
    make("sphere.vdb", "-sphere r=1 voxel=0.1 width=3"); // about 2.6 units across
    const ToolRun big = runTool("import sphere.vdb --voxel-size 100 --out o/sphere.vvol", dir);
    EXPECT_NE(big.status, 0);
    EXPECT_EQ(lines(big.err), 1u) << big.err;
    EXPECT_NE(big.err.find("--voxel-size 100: larger than grid 'sphere' itself"), std::string::npos) << big.err;
    EXPECT_TRUE(filesIn(dir / "o").empty());
    const ToolRun fits = runTool("import sphere.vdb --voxel-size 0.5 --out o/sphere.vvol", dir);
    ASSERT_EQ(fits.status, 0) << fits.err;
    EXPECT_GT(readNativeVolume(dir / "o/sphere.vvol").solidCount(), 1u);
}

// info's "import:" verdict is the importer's own: here a level set whose two far-apart spheres make a
// dense volume over the default limit passes every check of the file's layout but not the import.
TEST_F(CliVdb, InfoSaysWhatImportDoes)
{
    make("apart.vdb", "-sphere r=1 voxel=0.5 -sphere r=1 voxel=0.5 center=600,600,600 -union");
    make("sphere.vdb", "-sphere r=1 voxel=0.1 width=3");
    for (const char* file : {"apart.vdb", "sphere.vdb"}) {
        SCOPED_TRACE(file);
        const ToolRun info = runTool(concat("info ", file), dir);
        ASSERT_EQ(info.status, 0) << info.err;
        const size_t verdict = info.out.find("import:");
        ASSERT_NE(verdict, std::string::npos) << info.out;
        const std::string line = info.out.substr(verdict, info.out.find('\n', verdict) - verdict);
        const ToolRun import = runTool(concat("import ", file, " --out o/out.vvol"), dir);
        EXPECT_EQ(line.find("yes") != std::string::npos, import.status == 0) << line << " / " << import.err;
        if (import.status != 0) {
            EXPECT_NE(line.find("the dense volume would need"), std::string::npos) << line;
        }
    }
}

} // namespace
} // namespace voxel
