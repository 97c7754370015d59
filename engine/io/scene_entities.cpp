// Scene entities -> ECS: each entity's voxel body from its shape, errors naming the scene file's key.
#include "io/scene_entities.h"

#include "core/error.h"
#include "core/log.h"
#include "io/scene_world.h"
#include "grid/components.h"
#include "grid/shapes.h"

namespace voxel {
namespace {

// A file shape keeps the file's own materials unless the entity names one (docs/scene-format.md); a
// .vdb has none, so its voxels get the entity's material, 1 when left out.
VoxelVolume shapeVolume(const EntityDesc& desc)
{
    switch (desc.shape.kind) {
    case ShapeDesc::Kind::Sphere: return makeSphereVolume(desc.shape.radius, desc.material);
    case ShapeDesc::Kind::Box: return makeBoxVolume(desc.shape.size, desc.material);
    case ShapeDesc::Kind::Vdb:
    case ShapeDesc::Kind::File: {
        VoxelVolume volume = loadVolumeFile(desc.shape.path, desc.shape.grid, desc.material);
        if (desc.materialGiven)
            for (MaterialId& voxel : volume.data())
                if (voxel != kEmpty) voxel = desc.material;
        return volume;
    }
    }
    throw Error("entity: unknown shape");
}

// The scene file key that names the shape's file, for errors in loading it.
std::string shapeKey(const ShapeDesc& shape)
{
    switch (shape.kind) {
    case ShapeDesc::Kind::Vdb: return "shape.vdb.path";
    case ShapeDesc::Kind::File: return "shape.file.path";
    default: return "shape";
    }
}

} // namespace

Entity spawnEntity(const EntityDesc& desc, Registry& registry, const std::string& context)
{
    VoxelVolume volume;
    try {
        volume = shapeVolume(desc);
    } catch (const Error& e) {
        throw Error(concat(context, ".", shapeKey(desc.shape), ": ", e.what()));
    }
    Entity e = registry.create();
    registry.emplace<EntityName>(e, EntityName{desc.name});
    registry.emplace<Transform>(e, Transform{desc.position, glm::normalize(desc.rotation)});
    registry.emplace<Motion>(e, Motion{desc.velocity, desc.angularVelocity, desc.dynamic});
    registry.emplace<VoxelBody>(e, VoxelBody{std::move(volume), true});
    return e;
}

std::vector<Entity> spawnSceneEntities(const Scene& scene, Registry& registry)
{
    std::vector<Entity> created;
    const std::string sceneName = scene.displayName.empty() ? std::string("scene") : scene.displayName;
    for (size_t i = 0; i < scene.entities.size(); ++i)
        created.push_back(spawnEntity(scene.entities[i], registry, concat(sceneName, ": entities[", i, "]")));
    return created;
}

} // namespace voxel
