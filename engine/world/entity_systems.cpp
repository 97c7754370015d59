// Entity render systems.
#include "world/entity_systems.h"

#include <vector>

namespace voxel {

void connectEntityPool(Registry& registry, GpuEntityPool& pool)
{
    registry.onDestroy<GpuEntity>([&pool](Entity, GpuEntity& gpu) { pool.remove(gpu.handle); });
}

void syncEntitiesToGpu(Registry& registry, GpuEntityPool& pool)
{
    // Collect first: emplacing GpuEntity while iterating could move the storage under the view.
    std::vector<Entity> fresh;
    registry.view<VoxelBody>().each([&](Entity e, VoxelBody& body) {
        GpuEntity* gpu = registry.tryGet<GpuEntity>(e);
        if (!gpu) {
            fresh.push_back(e);
        } else if (body.dirty) {
            pool.update(gpu->handle, body.volume);
            body.dirty = false;
        }
    });
    for (Entity e : fresh) {
        VoxelBody& body = registry.get<VoxelBody>(e);
        registry.emplace<GpuEntity>(e, GpuEntity{pool.add(body.volume)});
        body.dirty = false;
    }
    registry.view<Transform, GpuEntity>().each(
        [&](Entity, Transform& t, GpuEntity& gpu) { pool.setTransform(gpu.handle, t.position, t.rotation); });
    pool.commit();
}

} // namespace voxel
