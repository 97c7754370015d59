// Ray picks for tools and the game: the first solid voxel along a ray in the world or in any entity
// volume, which volume it is in, the voxel in that volume's local coordinates, the face it was
// entered through (outward normal, in the same space) and the distance along the unit direction.
// The GPU pick traces many rays in one dispatch with the renderer's exact traversal
// (shaders/pick.comp); the CPU pick is the double-precision reference traversal (traceSceneCpu).
#pragma once
#include <array>
#include <limits>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "gpu/resources.h"
#include "grid/cpu_raycaster.h"
#include "world/gpu_entities.h"
#include "world/gpu_world.h"
#include "grid/volume.h"

namespace voxel {

struct PickRequest {
    glm::vec3 origin{0.0f};
    glm::vec3 direction{0.0f, 0.0f, 1.0f}; // need not be unit; must not be zero
    float maxDistance = 0.0f;              // along the unit direction; <= 0: unlimited
};

struct PickResult {
    bool hit = false;
    glm::ivec3 voxel{0};
    glm::ivec3 normal{0}; // outward normal of the entry face; from the direction if the ray starts inside
    double distance = std::numeric_limits<double>::infinity();
    MaterialId material = kEmpty;
    int entity = -1; // -1: the world; else the GPU pick's pool handle or the CPU pick's entity index
};

class GpuPicker {
public:
    // With a pool, its committed entities are picked too (commit it after moving them).
    GpuPicker(gpu::Context& context, GpuWorld& world, const GpuEntityPool* entities = nullptr);
    // Traces every ray against the world's current volume (blocking).
    std::vector<PickResult> pick(std::span<const PickRequest> rays, bool useOctree = true);
    PickResult pick(const PickRequest& ray, bool useOctree = true) { return pick(std::span<const PickRequest>(&ray, 1), useOctree).front(); }

private:
    gpu::Context& context_;
    GpuWorld& world_;
    const GpuEntityPool* entities_;
    gpu::Buffer info_, rays_, hits_;
    gpu::Buffer noEntities_; // bound to the entity slots without a pool
    gpu::ComputePipeline pipeline_;
    std::array<gpu::Image*, 2> images_{};
    std::array<gpu::DescriptorSet, 2> sets_;
    bool setsValid_ = false;
};

// The CPU reference pick: direction normalised in double, then traceSceneCpu over the world and the
// entities (PickResult::entity indexes `entities`).
PickResult pickCpu(const VoxelVolume& world, glm::dvec3 origin, glm::dvec3 direction,
                   double maxDistance = std::numeric_limits<double>::infinity(), const std::vector<CpuEntity>& entities = {});

} // namespace voxel
