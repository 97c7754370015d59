// Moving voxels through the double-buffered world (thesis 5.3.7): each tick, loose voxels (materials
// with Material::falling) fall one cell, straight down or else diagonally down, reading `old`
// (current) and writing `new` (next), then the two swap. The rule (shaders/falling_rules.glsl and
// fallingTickCpu below) matches every target cell with at most one source, so no voxel is lost or
// duplicated. Only scheduled 8^3 bricks are processed: those woken by edits or by last tick's moves,
// plus the bricks their voxels can move into; a brick that changed runs once more so old and new
// agree there again, then goes quiet. A tick is four dispatches: compact the pending bricks into a
// list (falling_compact.comp), the voxels of the listed bricks (falling_tick.comp, indirect), the
// per-brick octree update and wake-ups (falling_finish.comp, indirect); a seed pass
// (falling_seed.comp) wakes every brick holding loose material after a load or palette change.
#pragma once
#include <array>
#include <cstdint>

#include "gpu/resources.h"
#include "world/gpu_world.h"
#include "grid/volume.h"

namespace voxel {

struct FallingStats {
    uint32_t tick = 0;            // tick number this was (the rule's diagonal order depends on it)
    uint32_t scheduledBricks = 0; // bricks the tick processed
    uint32_t movedVoxels = 0;     // voxels that moved one cell
    uint32_t changedBricks = 0;   // bricks with at least one change (run again next tick)
    uint32_t deferredMoves = 0;   // moves postponed because a brick was not scheduled (expected 0)
};

class FallingVoxels {
public:
    FallingVoxels(gpu::Context& context, GpuWorld& world);

    // Which materials fall; wakes every brick holding one at the next tick.
    void setFallingMaterials(const Palette& palette);
    // After the world's voxels were replaced wholesale (GpuWorld::upload): rescans at the next tick.
    void requestWakeAll() { wakeAll_ = true; }

    // Records one tick into cmd and swaps the world's images (host side, at record time: commands
    // recorded after this see the new volume as current). Nothing is recorded when no material falls.
    void recordTick(VkCommandBuffer cmd);
    FallingStats tick(); // blocking
    // Counters of the last recorded tick; valid once its command buffer has completed.
    FallingStats lastStats() const;

    // Bits per brick woken for the next tick; GpuEditor sets them around changed voxels.
    gpu::Buffer& pendingMask() { return pending_; }
    uint32_t pendingBrickCount() const; // downloads the mask (tests, tools)
    glm::ivec3 brickGrid() const { return grid_; }
    uint32_t tickCount() const { return tick_; }
    bool anyFalling() const;
    size_t deviceBytes() const;

private:
    struct Push {
        glm::uvec4 falling[2];
        glm::ivec4 grid;
        glm::uvec4 params;
    };
    gpu::Context& context_;
    GpuWorld& world_;
    glm::ivec3 grid_{0};
    uint32_t brickCount_ = 0;
    std::array<uint32_t, 8> falling_{};
    gpu::Buffer info_, pending_, scheduled_, list_, args_, slotSums_, stats_, statsHost_;
    gpu::ComputePipeline compact_, tickPipeline_, finish_, seed_;
    gpu::DescriptorSet compactSet_, finishSet_;
    std::array<gpu::DescriptorSet, 2> tickSets_, seedSets_;
    std::array<gpu::Image*, 2> images_{};
    uint32_t tick_ = 0;
    uint32_t lastTick_ = 0;
    bool wakeAll_ = true;
};

// The same rule on the CPU over the whole volume: one tick, `old` = the volume as passed in.
// Returns the number of voxels that moved.
uint64_t fallingTickCpu(VoxelVolume& volume, const Palette& palette, uint32_t tick);

} // namespace voxel
