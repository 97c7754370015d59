// Scene entities -> ECS.
#include "io/scene_entities.h"

#include "core/error.h"
#include "core/log.h"
#include "io/scene_world.h"
#include "voxel/components.h"
#include "voxel/shapes.h"

namespace voxel {
namespace {

VoxelVolume shapeVolume(const EntityDesc& desc)
{
    switch (desc.shape.kind) {
    case ShapeDesc::Kind::Sphere: return makeSphereVolume(desc.shape.radius, desc.material);
    case ShapeDesc::Kind::Box: return makeBoxVolume(desc.shape.size, desc.material);
    case ShapeDesc::Kind::Vdb:
    case ShapeDesc::Kind::File: return loadVolumeFile(desc.shape.path, desc.shape.grid, desc.material);
    }
    throw Error("entity: unknown shape");
}

} // namespace

std::vector<Entity> spawnSceneEntities(const Scene& scene, Registry& registry)
{
    std::vector<Entity> created;
    for (const EntityDesc& desc : scene.entities) {
        VoxelVolume volume;
        try {
            volume = shapeVolume(desc);
        } catch (const Error& e) {
            throw Error(concat("entity '", desc.name, "': ", e.what()));
        }
        Entity e = registry.create();
        registry.emplace<EntityName>(e, EntityName{desc.name});
        registry.emplace<Transform>(e, Transform{desc.position, glm::normalize(desc.rotation)});
        registry.emplace<Motion>(e, Motion{desc.velocity, desc.angularVelocity, desc.dynamic});
        registry.emplace<VoxelBody>(e, VoxelBody{std::move(volume), true});
        created.push_back(e);
    }
    return created;
}

} // namespace voxel
