// simulationDesc: a scene's world, palette, leaf size and timed edits for WorldSimulation.
#include "api/scene_simulation.h"

#include "io/scene_world.h"

namespace voxel {

SimulationDesc simulationDesc(const Scene& scene)
{
    return {buildWorldVolume(scene), scene.palette(), scene.render.leafSize, scene.edits,
            scene.file.empty() ? std::string("scene") : scene.file.filename().string()};
}

} // namespace voxel
