// Entity volumes on the GPU: every entity's voxels and count octree live in two shared pools
// (lavapipe has no descriptor arrays, so one image per entity is not an option), allocated with a
// coalescing range allocator so memory does not fragment without bound as entities come and go.
// Each frame commit() writes the per-entity records (transforms) and rebuilds the BVH over their
// world bounds (binned SAH, in the two-boxes-per-node layout of voxel_types.h).
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "core/range_allocator.h"
#include "core/serial.h"
#include "gpu/resources.h"
#include "grid/count_octree.h"
#include "grid/volume.h"
#include "voxel_types.h"

namespace voxel {

// One box of the BVH build: an entity's world bounds and the id its leaf lists. 32 bytes with each
// corner on a 16-byte boundary, so the build loads a corner (with id or padding as a fourth lane
// it ignores) as one vector.
struct alignas(16) EntityBox {
    glm::vec3 lo;
    int id = 0;
    glm::vec3 hi;
    float unused = 0.0f;
};

// The entity BVH exactly as the shader reads it: `nodes` is the BvhNode array (node 0 the root),
// `entities` the ids in leaf order.
struct EntityBvh {
    std::vector<gpu::BvhNode> nodes;
    std::vector<int> entities;
    int depth = 0; // inner nodes on the longest root-to-leaf path, at most BVH_STACK_SIZE
};

// Builds the entity BVH by the surface area heuristic: 16 bins across the widest axis of the
// centres, an exact sorted sweep for nodes of up to 8 boxes, leaves of up to BVH_LEAF_SIZE where
// they cost less than a split. It runs every frame, so it keeps its working memory, and the
// caller's vectors keep theirs, between builds.
class EntityBvhBuilder {
public:
    // Builds `bvh` over `boxes`, leaving their order unspecified. No boxes: an empty BVH.
    void build(std::vector<EntityBox>& boxes, EntityBvh& bvh);

private:
    std::vector<EntityBox> scratch_;
};

// The count level rays entering an entity with this octree start at (EntityRecord::data.w): just below
// the lowest level whose every cell holds a solid voxel (-1: the voxel level; an empty volume its
// root). Any level gives the same hits; this one skips only descents that are certain.
int entityStartLevel(const CountOctree& octree);

// Where an entity's solid voxels lie in its local space: their box [lo, hi) and a sphere, centred on
// that box, that holds every point of every solid voxel (EntityRecord::bounds). Rays skip an entity
// whose sphere they miss and walk it only between the sphere's entry and exit, the tile lists and
// the sun grid drop entities by it, and the BVH boxes the world box of both. They are recomputed
// from the voxels at every upload (the only way an entity's voxels change), so they never cull a
// hit. Without a solid voxel: radius < 0 (rays skip the entity).
struct EntitySolidBounds {
    glm::ivec3 lo{0}, hi{0};
    glm::vec3 centre{0.0f};
    float radius = -1.0f;
    bool empty() const { return radius < 0.0f; }
};
EntitySolidBounds entitySolidBounds(const VoxelVolume& volume);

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
    // Records the last commit wrote, one per slot (a handle indexes them; unused slots have size 0).
    uint32_t slotCount() const { return uint32_t(frameRecords_.size()); }
    uint32_t bvhNodeCount() const { return uint32_t(bvh_.nodes.size()); }
    // The BVH of the last commit (CPU copy of what the GPU buffers hold).
    const EntityBvh& bvh() const { return bvh_; }
    const gpu::Buffer& records() const { return records_; }
    const gpu::Buffer& bvhNodes() const { return bvhNodes_; }
    const gpu::Buffer& bvhEntities() const { return bvhEntities_; }
    const gpu::Buffer& voxels() const { return voxels_; }
    const gpu::Buffer& counts() const { return counts_; }
    // What renderers key their per-pool sets by (core/serial.h).
    uint64_t serial() const { return serial_; }

    uint32_t usedVoxelBytes() const { return voxelAllocator_.usedUnits() * kVoxelUnit; }

    // World-space bounds of an entity (its rotated local box).
    static void worldBounds(glm::ivec3 size, glm::vec3 position, glm::quat rotation, glm::vec3& lo, glm::vec3& hi);
    // World-space bounds of an entity's solid voxels: the world box of their rotated local box and of
    // their sphere, whichever is smaller per axis (the rotated local box for an empty entity). What
    // its BVH leaf holds.
    static void solidWorldBounds(glm::ivec3 size, const EntitySolidBounds& solid, glm::vec3 position, glm::quat rotation, glm::vec3& lo,
                                 glm::vec3& hi);

private:
    static constexpr uint32_t kVoxelUnit = 64; // allocation granularity of the voxel pool, bytes
    uint64_t serial_ = nextSerial();

    struct Slot {
        bool used = false;
        glm::ivec3 size{0};
        Allocation voxels{}, counts{};
        CountOctreeLayout layout;
        int startLevel = 0; // where rays entering the volume start (EntityRecord::data.w)
        EntitySolidBounds solid;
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

    gpu::Context& context_;
    GpuEntityPoolDesc desc_;
    RangeAllocator voxelAllocator_, countAllocator_;
    std::vector<Slot> slots_;
    std::vector<Handle> freeHandles_;
    uint32_t liveCount_ = 0;
    std::vector<PendingUpload> pending_;
    // Per-frame scratch kept between commits so the rebuild does not allocate.
    std::vector<gpu::EntityRecord> frameRecords_;
    std::vector<EntityBox> bvhBoxes_;
    EntityBvhBuilder bvhBuilder_;
    EntityBvh bvh_;
    gpu::Buffer records_, bvhNodes_, bvhEntities_, voxels_, counts_;
};

} // namespace voxel
