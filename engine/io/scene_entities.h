// Creates the scene file's entities in a registry: name, transform, motion and the voxel body built
// from the shape (sphere, box, native file or .vdb).
#pragma once
#include <vector>

#include "core/ecs.h"
#include "edit/entity_edits.h" // findEntity
#include "io/scene.h"

namespace voxel {

// Returns the created entities in scene order.
std::vector<Entity> spawnSceneEntities(const Scene& scene, Registry& registry);

} // namespace voxel
