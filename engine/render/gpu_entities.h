// Entity volumes on the GPU: every entity's voxels and count octree live in two shared pools
// (lavapipe has no descriptor arrays, so one image per entity is not an option), allocated with a
// coalescing range allocator so memory does not fragment without bound as entities come and go.
// Each frame commit() writes the per-entity records (transforms) and rebuilds the BVH over their
// world bounds.
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "core/range_allocator.h"
#include "gpu/resources.h"
#include "voxel/count_octree.h"
#include "voxel/volume.h"
#include "voxel_types.h"

namespace voxel {

struct GpuEntityPoolDesc {
    uint32_t voxelBytes = 64u << 20;   // pool for all entity voxels
    uint32_t countCapacity = 4u << 20; // pool for all entity octree counts (uint32 each)
    uint32_t maxEntities = 65536;
    int leafSize = 8;
};

class GpuEntityPool {
public:
    using Handle = uint32_t;

    GpuEntityPool(gpu::Context& context, const GpuEntityPoolDesc& desc = {});

    // Allocates room for the volume and queues its voxels and counts for upload at commit().
    // Throws Error when a pool is full.
    Handle add(const VoxelVolume& volume);
    // Re-uploads an entity's voxels and counts (after edits); the size must not change.
    void update(Handle handle, const VoxelVolume& volume);
    void remove(Handle handle);
    void setTransform(Handle handle, glm::vec3 position, glm::quat rotation);
    bool valid(Handle handle) const { return handle < slots_.size() && slots_[handle].used; }
    glm::ivec3 size(Handle handle) const { return slots_[handle].size; }

    // Uploads queued voxels, all records and a fresh BVH. Call once per frame before rendering.
    void commit();

    uint32_t entityCount() const { return liveCount_; }
    uint32_t bvhNodeCount() const { return bvhNodeCount_; }
    const gpu::Buffer& records() const { return records_; }
    const gpu::Buffer& bvhNodes() const { return bvhNodes_; }
    const gpu::Buffer& bvhEntities() const { return bvhEntities_; }
    const gpu::Buffer& voxels() const { return voxels_; }
    const gpu::Buffer& counts() const { return counts_; }

    uint32_t usedVoxelBytes() const { return voxelAllocator_.usedUnits() * kVoxelUnit; }

    // World-space bounds of an entity (its rotated local box).
    static void worldBounds(glm::ivec3 size, glm::vec3 position, glm::quat rotation, glm::vec3& lo, glm::vec3& hi);

private:
    static constexpr uint32_t kVoxelUnit = 64; // allocation granularity of the voxel pool, bytes

    struct Slot {
        bool used = false;
        glm::ivec3 size{0};
        Allocation voxels{}, counts{};
        CountOctreeLayout layout;
        glm::vec3 position{0.0f};
        glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
    };
    struct PendingUpload {
        const gpu::Buffer* buffer;
        VkDeviceSize offset;
        std::vector<uint8_t> bytes;
    };

    void queueVolume(Handle handle, const VoxelVolume& volume);
    gpu::EntityRecord record(const Slot& slot) const;
    void buildBvh(std::vector<gpu::BvhNode>& nodes, uint32_t index, std::vector<int>& order, const std::vector<glm::vec3>& lo,
                  const std::vector<glm::vec3>& hi, const std::vector<glm::vec3>& centre, uint32_t begin, uint32_t end);

    gpu::Context& context_;
    GpuEntityPoolDesc desc_;
    RangeAllocator voxelAllocator_, countAllocator_;
    std::vector<Slot> slots_;
    std::vector<Handle> freeHandles_;
    uint32_t liveCount_ = 0;
    uint32_t bvhNodeCount_ = 0;
    std::vector<PendingUpload> pending_;
    gpu::Buffer records_, bvhNodes_, bvhEntities_, voxels_, counts_;
};

} // namespace voxel
