// `voxel pick`: the first solid voxel along a ray through the scene's world after N frames (timed
// edits and moving voxels advance as in `voxel render`): GPU pick by default, --cpu for the
// double-precision reference traversal.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "edit/picker.h"
#include "edit/simulation.h"
#include "gpu/context.h"
#include "io/scene.h"
#include "io/scene_entities.h"
#include "tools/commands.h"

namespace voxel::tools {
namespace {

const char* kPickUsage =
    "usage: voxel pick SCENE.json --origin X,Y,Z --dir X,Y,Z [--json] [--cpu] [--frames N] [--device NAME]\n"
    "Prints the first solid voxel along the ray, the outward normal of the face it was entered through\n"
    "and the distance along the unit direction, or \"miss\". The world is the scene's after N frames\n"
    "(default 1, as voxel render shows it). GPU pick by default; --cpu uses the CPU reference traversal.\n";

glm::dvec3 parseVector(const Args& args, const std::string& flag)
{
    std::string text = flagValue(args, flag);
    require(!text.empty(), concat(flag, " is required (X,Y,Z)"));
    std::stringstream in(text);
    glm::dvec3 v(0.0);
    std::string part;
    int n = 0;
    while (std::getline(in, part, ',')) {
        require(n < 3, concat(flag, ": expected three comma-separated numbers, got '", text, "'"));
        std::optional<double> value = parseNumber(part);
        require(value && std::isfinite(*value), concat(flag, ": expected three comma-separated numbers, got '", text, "'"));
        v[n++] = *value;
    }
    require(n == 3, concat(flag, ": expected three comma-separated numbers, got '", text, "'"));
    return v;
}

} // namespace

int runPick(const Args& args)
{
    if (hasFlag(args, "--help")) {
        std::fputs(kPickUsage, stdout);
        return 0;
    }
    auto positional = checkArgs(args, {"--help", "--json", "--cpu"}, {"--origin", "--dir", "--frames", "--device"});
    require(positional.size() == 1, "expected exactly one scene file (see voxel pick --help)");
    const glm::dvec3 origin = parseVector(args, "--origin");
    const glm::dvec3 dir = parseVector(args, "--dir");
    require(glm::length(dir) > 0.0, "--dir: must not be zero");
    const int frames = flagInt(args, "--frames", 1);
    require(frames >= 0 && frames <= 1000000, "--frames: must be in 0..1000000");

    Scene scene = loadScene(positional[0]);
    gpu::ContextDesc contextDesc;
    contextDesc.device = flagValue(args, "--device");
    gpu::Context context(contextDesc);
    WorldSimulation simulation(context, scene);
    Registry registry; // entity edits in the scene apply to entities; picks hit the world volume
    spawnSceneEntities(scene, registry);
    simulation.attachEntities(&registry);
    for (int f = 0; f < frames; ++f) simulation.advanceFrame();
    PickResult hit;
    if (hasFlag(args, "--cpu")) {
        hit = pickCpu(simulation.world().downloadVolume(), origin, dir);
    } else {
        GpuPicker picker(context, simulation.world());
        hit = picker.pick(PickRequest{glm::vec3(origin), glm::vec3(dir), 0.0f});
    }
    if (context.validationMessageCount() > 0)
        throw Error(concat(context.validationMessageCount(), " Vulkan validation message(s); see the log above"));
    if (hasFlag(args, "--json")) {
        if (hit.hit)
            std::printf("{\"hit\": true, \"voxel\": [%d, %d, %d], \"normal\": [%d, %d, %d], \"distance\": %.9g, \"material\": %d}\n", hit.voxel.x, hit.voxel.y,
                        hit.voxel.z, hit.normal.x, hit.normal.y, hit.normal.z, hit.distance, int(hit.material));
        else
            std::printf("{\"hit\": false}\n");
    } else if (hit.hit) {
        std::printf("hit voxel %d %d %d normal %d %d %d distance %.9g material %d\n", hit.voxel.x, hit.voxel.y, hit.voxel.z, hit.normal.x, hit.normal.y,
                    hit.normal.z, hit.distance, int(hit.material));
    } else {
        std::printf("miss\n");
    }
    return 0;
}

} // namespace voxel::tools
