// A scene file's world as a WorldSimulation starts from: here, above both the scene parser (io) and
// the simulation (edit), which know nothing of each other.
#pragma once
#include "edit/simulation.h"
#include "io/scene.h"

namespace voxel {

// The scene's world (generator or file), palette, octree leaf size and timed edits.
SimulationDesc simulationDesc(const Scene& scene);

} // namespace voxel
