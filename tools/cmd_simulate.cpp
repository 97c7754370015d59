// `voxel simulate`: runs the scene's frames headless (timed edits at their frame, one moving-voxel
// tick per frame) and writes the resulting state as JSON, atomically.
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"
#include "voxel/engine.h"
#include "voxel/image.h"
#include "tools/commands.h"
#include "tools/outputs.h"

namespace voxel::tools {
namespace {

const char* kSimulateUsage =
    "usage: voxel simulate SCENE.json --steps N --out state.json [--device NAME]\n"
    "Runs N frames headless (N >= 0: the scene's edits with frame < N apply, frame 0's in the first\n"
    "frame, and loose voxels fall one cell per frame; 0 gives the world before any timed edit) and\n"
    "writes the state as JSON: the world's solid voxel count and every scene entity. The output is\n"
    "checked before the run and replaced only when the run succeeds.\n";

nlohmann::json vec3Json(glm::vec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); }

// Voxels of an entity's own volume as its shape describes it: a box fills its size; a sphere covers
// the voxels of a cube of edge 2*ceil(radius) whose centres lie within the radius of the cube's
// centre (the fill_sphere rule); file shapes are loaded.

} // namespace

int runSimulate(const Args& args)
{
    if (hasFlag(args, "--help")) {
        std::fputs(kSimulateUsage, stdout);
        return 0;
    }
    auto positional = checkArgs(args, {"--help"}, {"--steps", "--out", "--device"});
    require(positional.size() == 1, "expected exactly one scene file (see voxel simulate --help)");
    const std::string out = flagValue(args, "--out");
    require(!out.empty(), "--out is required");
    require(!flagValue(args, "--steps").empty(), "--steps is required");
    const int steps = flagInt(args, "--steps", 0);
    require(steps >= 0 && steps <= 10000000, "--steps: must be in 0..10000000");
    OutputFiles outputs;
    outputs.addInput(positional[0]);
    outputs.add("--out", out, ".json");

    Engine engine(EngineDesc{flagValue(args, "--device")});
    engine.loadScene(positional[0]);
    uint64_t moved = 0, movedLast = 0;
    for (int step = 0; step < steps; ++step) {
        movedLast = engine.step().movedVoxels;
        moved += movedLast;
    }
    requireNoValidationMessages(engine);
    const glm::ivec3 size = engine.worldSize();
    const uint64_t solid = engine.worldSolidCount();

    nlohmann::json state;
    state["steps"] = steps;
    state["world"] = {{"size", {size.x, size.y, size.z}}, {"solid_voxels", solid}, {"moving_voxels_last_step", movedLast}, {"voxel_moves", moved}};
    // Entities do not move yet (the physics issue simulates them): they are listed as the scene
    // places them, so the file's format is the one later versions fill in.
    nlohmann::json entities = nlohmann::json::array();
    for (EntityId id : engine.entities()) {
        const EntityState entity = engine.entity(id);
        const glm::quat q = entity.rotation;
        entities.push_back({{"name", entity.name},
                            {"position", vec3Json(entity.position)},
                            {"rotation", {q.w, q.x, q.y, q.z}},
                            {"velocity", vec3Json(entity.velocity)},
                            {"angular_velocity", vec3Json(entity.angularVelocity)},
                            {"voxel_count", entity.solidVoxels},
                            {"mass", double(entity.solidVoxels)},
                            {"dynamic", entity.dynamic},
                            {"asleep", !entity.dynamic}});
    }
    state["entities"] = entities;
    state["physics_simulated"] = false;
    outputs.stage(out, state.dump(2) + "\n");
    outputs.commit();
    logInfo("simulated ", steps, " frames: ", solid, " solid voxels, ", moved, " voxel moves");
    return 0;
}

} // namespace voxel::tools
