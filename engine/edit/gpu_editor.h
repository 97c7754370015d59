// Applies edit commands to the GPU world: a batch of edits becomes one compute dispatch over the
// 8^3 bricks it touches (shaders/edit_apply.comp), each voxel folding the batch's edits in order with
// the exact coverage rules of voxel/edit_command.h, octree counts following by atomic +1/-1 along
// each changed voxel's path, both volume images written. Small CPU-side edits can instead be
// uploaded as a region of voxels through the same pass. A second small dispatch
// (shaders/edit_finish.comp) adds each brick's net change to the coarse octree levels.
#pragma once
#include <array>
#include <span>
#include <vector>

#include "gpu/resources.h"
#include "world/gpu_world.h"
#include "grid/edit_command.h"
#include "grid/volume.h"

namespace voxel {

struct EditStats {
    uint32_t commands = 0;      // edits and regions in the batch
    uint32_t bricks = 0;        // 8^3 bricks the dispatch processed
    uint64_t changedVoxels = 0; // voxels whose material changed
    uint64_t filledVoxels = 0;  // empty -> solid
    uint64_t emptiedVoxels = 0; // solid -> empty
    int64_t solidDelta() const { return int64_t(filledVoxels) - int64_t(emptiedVoxels); }
};

// A box of voxels to write into the world at `origin` (clipped to the world).
struct RegionUpload {
    glm::ivec3 origin{0};
    const VoxelVolume* voxels = nullptr;
};

class GpuEditor {
public:
    // activityMask: a bit per 8^3 brick (FallingVoxels::pendingMask()) set around every changed
    // voxel so the moving-voxel pass wakes there; nullptr when nothing moves.
    GpuEditor(gpu::Context& context, GpuWorld& world, gpu::Buffer* activityMask = nullptr);

    // Records one batch (edits and regions in this order) into cmd. Host-visible staging of the
    // batch stays in use until cmd has completed; kSlots batches may be in flight at once.
    void recordApply(VkCommandBuffer cmd, std::span<const EditCommand> edits, std::span<const RegionUpload> regions = {});
    void recordUploadRegion(VkCommandBuffer cmd, glm::ivec3 origin, const VoxelVolume& voxels);
    // Blocking versions: submit, wait, return what the GPU counted.
    EditStats apply(std::span<const EditCommand> edits);
    EditStats uploadRegion(glm::ivec3 origin, const VoxelVolume& voxels);
    // Counters of the most recently recorded batch; valid once its command buffer has completed.
    EditStats lastStats() const;

    // Tests: decide every sphere and capsule voxel with the exact double arithmetic, skipping the
    // float pre-test, so the exact path is checked on every voxel.
    void setForceExact(bool force) { forceExact_ = force; }

    static constexpr int kSlots = 4;

private:
    // A batch's lists live in device memory (copied from one host-visible staging buffer inside the
    // command buffer), so workgroups read them at device speed; counters are added up in device
    // memory and copied back once.
    struct Slot {
        gpu::Buffer staging, edits, bricks, indices, regionData, brickSums, stats, statsHost;
        std::array<gpu::DescriptorSet, 2> sets; // by which image is current
        gpu::DescriptorSet finishSet;
        bool setsValid = false;
        uint32_t commands = 0, bricksUsed = 0;
    };
    void recordBatch(VkCommandBuffer cmd, std::span<const EditCommand> edits, std::span<const RegionUpload> regions);
    void bindSlot(Slot& slot);

    gpu::Context& context_;
    GpuWorld& world_;
    gpu::Buffer* activity_;
    gpu::Buffer dummyActivity_;
    gpu::Buffer info_;
    gpu::ComputePipeline pipeline_, finish_;
    std::array<gpu::Image*, 2> images_{};
    glm::ivec3 brickGrid_{0};
    std::array<Slot, kSlots> slots_;
    int nextSlot_ = 0;
    int lastSlot_ = -1;
    bool forceExact_ = false;

    // CPU-side scratch reused between batches: (brick << 32 | item) pairs, and a count per brick
    // of the world that is all zero between batches.
    std::vector<uint64_t> pairs_;
    std::vector<uint32_t> brickCounts_;
};

} // namespace voxel
