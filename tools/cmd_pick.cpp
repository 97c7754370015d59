// `voxel pick`: the first solid voxel along a ray through the scene's world after N frames (timed
// edits and moving voxels advance as in `voxel render`): GPU pick by default, --cpu for the
// double-precision reference traversal.
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "voxel/engine.h"
#include "voxel/image.h"
#include "tools/commands.h"

namespace voxel::tools {
namespace {

const char* kPickUsage =
    "usage: voxel pick SCENE.json --origin X,Y,Z --dir X,Y,Z [--json] [--cpu] [--frames N] [--device NAME]\n"
    "Prints the first solid voxel along the ray in the world or in any entity: which volume it is in\n"
    "(world or the entity's name), the voxel in that volume's local coordinates, the outward normal of\n"
    "the face it was entered through (in the same space) and the distance along the unit direction, or\n"
    "\"miss\". The scene is as it is after N frames\n"
    "(N >= 0, default 1, as voxel render shows it: edits with frame < N have applied, so 0 is the world\n"
    "before any timed edit). GPU pick by default; --cpu uses the CPU reference traversal. A ray that\n"
    "starts inside a solid voxel hits it at distance 0.\n";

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

// A JSON string literal (entity names are the scene's, so they may hold quotes).
std::string jsonString(const std::string& text) { return nlohmann::json(text).dump(); }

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

    Engine engine(EngineDesc{flagValue(args, "--device")});
    engine.loadScene(positional[0]);
    for (int f = 0; f < frames; ++f) engine.step();
    const PickHit hit = hasFlag(args, "--cpu") ? engine.pickReference(origin, dir) : engine.pick(glm::vec3(origin), glm::vec3(dir));
    requireNoValidationMessages(engine);
    const std::string volume = hit.entity ? engine.entity(*hit.entity).name : std::string("world");
    if (hasFlag(args, "--json")) {
        if (hit.hit)
            std::printf("{\"hit\": true, \"volume\": %s, \"voxel\": [%d, %d, %d], \"normal\": [%d, %d, %d], \"distance\": %.9g, \"material\": %d}\n",
                        jsonString(volume).c_str(), hit.voxel.x, hit.voxel.y, hit.voxel.z, hit.normal.x, hit.normal.y, hit.normal.z, hit.distance,
                        int(hit.material));
        else
            std::printf("{\"hit\": false}\n");
    } else if (hit.hit) {
        std::printf("hit %s voxel %d %d %d normal %d %d %d distance %.9g material %d\n", volume.c_str(), hit.voxel.x, hit.voxel.y, hit.voxel.z,
                    hit.normal.x, hit.normal.y, hit.normal.z, hit.distance, int(hit.material));
    } else {
        std::printf("miss\n");
    }
    return 0;
}

} // namespace voxel::tools
