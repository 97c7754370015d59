// `voxel simulate`: runs the scene's frames headless and writes the resulting state as JSON.
#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"
#include "io/image_io.h"
#include "io/scene.h"
#include "io/scene_world.h"
#include "tools/commands.h"
#include "voxel/edit_command.h"

namespace voxel::tools {
namespace {

const char* kSimulateUsage =
    "usage: voxel simulate SCENE.json --steps N --out state.json\n"
    "Runs N frames headless (timed edits at their frame) and writes the world's state as JSON.\n";

} // namespace

int runSimulate(const Args& args)
{
    if (hasFlag(args, "--help")) {
        std::fputs(kSimulateUsage, stdout);
        return 0;
    }
    auto positional = checkArgs(args, {"--help"}, {"--steps", "--out"});
    require(positional.size() == 1, "expected exactly one scene file (see voxel simulate --help)");
    std::string out = flagValue(args, "--out");
    require(!out.empty(), "--out is required");
    int steps = flagInt(args, "--steps", 1);
    require(steps >= 0 && steps <= 10000000, "--steps: must be in 0..10000000");

    Scene scene = loadScene(positional[0]);
    VoxelVolume world = buildWorldVolume(scene);
    for (const EditDesc& edit : scene.edits)
        if (edit.frame < steps && edit.target.empty()) applyEdit(world, edit.command);
    nlohmann::json state;
    state["steps"] = steps;
    state["world"] = {{"size", {world.size().x, world.size().y, world.size().z}}, {"solid_voxels", world.solidCount()}};
    state["entities"] = nlohmann::json::array();
    writeFileAtomic(out, state.dump(2) + "\n");
    return 0;
}

} // namespace voxel::tools
