// `voxel pick`: first solid voxel along a ray through the scene's world (CPU reference traversal).
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "io/scene.h"
#include "io/scene_world.h"
#include "render/cpu_raycaster.h"
#include "tools/commands.h"
#include "voxel/edit_command.h"

namespace voxel::tools {
namespace {

const char* kPickUsage =
    "usage: voxel pick SCENE.json --origin X,Y,Z --dir X,Y,Z [--json]\n"
    "Prints the first solid voxel along the ray, the face normal it was entered through and the distance.\n";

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
        size_t used = 0;
        double value = 0.0;
        try {
            value = std::stod(part, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        require(used == part.size() && used > 0 && std::isfinite(value), concat(flag, ": expected three comma-separated numbers, got '", text, "'"));
        v[n++] = value;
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
    auto positional = checkArgs(args, {"--help", "--json"}, {"--origin", "--dir"});
    require(positional.size() == 1, "expected exactly one scene file (see voxel pick --help)");
    glm::dvec3 origin = parseVector(args, "--origin");
    glm::dvec3 dir = parseVector(args, "--dir");
    require(glm::length(dir) > 0.0, "--dir: must not be zero");
    dir = glm::normalize(dir);

    Scene scene = loadScene(positional[0]);
    VoxelVolume world = buildWorldVolume(scene);
    for (const EditDesc& edit : scene.edits)
        if (edit.frame < 1 && edit.target.empty()) applyEdit(world, edit.command);
    CpuHit hit = traceCpu(world, origin, dir);
    if (hasFlag(args, "--json")) {
        if (hit.hit)
            std::printf("{\"hit\": true, \"voxel\": [%d, %d, %d], \"normal\": [%d, %d, %d], \"distance\": %.9g, \"material\": %d}\n", hit.voxel.x, hit.voxel.y,
                        hit.voxel.z, hit.normal.x, hit.normal.y, hit.normal.z, hit.t, int(hit.material));
        else
            std::printf("{\"hit\": false}\n");
    } else if (hit.hit) {
        std::printf("hit voxel %d %d %d normal %d %d %d distance %.9g material %d\n", hit.voxel.x, hit.voxel.y, hit.voxel.z, hit.normal.x, hit.normal.y,
                    hit.normal.z, hit.t, int(hit.material));
    } else {
        std::printf("miss\n");
    }
    return 0;
}

} // namespace voxel::tools
