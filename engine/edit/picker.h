// Ray picks for tools and the game: the first solid voxel along a ray, the face it was entered
// through (outward normal) and the distance along the unit direction. The GPU pick traces many rays
// in one dispatch with the renderer's exact traversal (shaders/pick.comp); the CPU pick is the
// double-precision reference traversal (traceCpu).
#pragma once
#include <array>
#include <limits>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "gpu/resources.h"
#include "render/gpu_world.h"
#include "voxel/volume.h"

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
};

class GpuPicker {
public:
    GpuPicker(gpu::Context& context, GpuWorld& world);
    // Traces every ray against the world's current volume (blocking).
    std::vector<PickResult> pick(std::span<const PickRequest> rays, bool useOctree = true);
    PickResult pick(const PickRequest& ray, bool useOctree = true) { return pick(std::span<const PickRequest>(&ray, 1), useOctree).front(); }

private:
    gpu::Context& context_;
    GpuWorld& world_;
    gpu::Buffer info_, rays_, hits_;
    gpu::ComputePipeline pipeline_;
    std::array<gpu::Image*, 2> images_{};
    std::array<gpu::DescriptorSet, 2> sets_;
    bool setsValid_ = false;
};

// The CPU reference pick: direction normalised in double, then traceCpu.
PickResult pickCpu(const VoxelVolume& volume, glm::dvec3 origin, glm::dvec3 direction,
                   double maxDistance = std::numeric_limits<double>::infinity());

} // namespace voxel
