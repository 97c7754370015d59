// Systems that keep the GPU entity pool in step with the ECS: entities with a VoxelBody get pool
// storage (a GpuEntity component), whose destruction releases it; each frame transforms are copied
// and the pool committed.
#pragma once
#include "core/ecs.h"
#include "world/gpu_entities.h"
#include "grid/components.h"

namespace voxel {

struct GpuEntity {
    GpuEntityPool::Handle handle = 0;
};

// Installs the hook that releases pool storage when a GpuEntity goes (component removed or entity
// destroyed). Call once per registry/pool pair; the pool must outlive the registry's entities.
void connectEntityPool(Registry& registry, GpuEntityPool& pool);

// Allocates pool storage for new VoxelBody entities, re-uploads dirty ones, copies transforms and
// commits the pool. Once per frame before rendering.
void syncEntitiesToGpu(Registry& registry, GpuEntityPool& pool);

} // namespace voxel
