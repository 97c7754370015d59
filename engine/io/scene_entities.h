// Creates the scene file's entities in a registry: name, transform, motion and the voxel body built
// from the shape (sphere, box, native file or .vdb).
#pragma once
#include <vector>

#include "core/ecs.h"
#include "io/scene.h"

namespace voxel {

// Creates one entity from its description; a shape that cannot be built throws an Error naming
// `context` and the shape's key (e.g. "scene.json: entities[2].shape.file.path: ...").
Entity spawnEntity(const EntityDesc& desc, Registry& registry, const std::string& context);

// Returns the created entities in scene order.
std::vector<Entity> spawnSceneEntities(const Scene& scene, Registry& registry);

} // namespace voxel
