// ECS components of voxel entities: plain structs, no behaviour. Systems are free functions over
// registry views (engine/world/entity_systems.h, physics later).
#pragma once
#include <string>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "grid/volume.h"

namespace voxel {

struct EntityName {
    std::string name;
};

// Where the entity's local AABB centre lands in the world, and its rotation about that point.
struct Transform {
    glm::vec3 position{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
};

struct Motion {
    glm::vec3 velocity{0.0f};        // world units per second
    glm::vec3 angularVelocity{0.0f}; // radians per second, world axes
    bool dynamic = true;
};

// The entity's own voxel volume in its own AABB. `dirty` asks the render system to re-upload it.
struct VoxelBody {
    VoxelVolume volume;
    bool dirty = true;
};

} // namespace voxel
