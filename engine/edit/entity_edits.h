// Edits that target an entity: applied to the entity's own voxel volume with the exact CPU
// reference (entity volumes are small), after which the body is marked dirty so the render system
// re-uploads its voxels and rebuilt counts.
#pragma once
#include <string>

#include "core/ecs.h"
#include "grid/edit_command.h"

namespace voxel {

// The entity whose EntityName is `name`, or Entity::null().
Entity findEntity(Registry& registry, const std::string& name);

// Applies the edit to the named entity's VoxelBody; throws Error naming `context` if there is none.
// Returns the change in the entity's solid voxel count.
int64_t applyEntityEdit(Registry& registry, const std::string& name, const EditCommand& edit, const std::string& context);

} // namespace voxel
