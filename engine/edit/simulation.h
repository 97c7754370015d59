// The world of a scene as it advances frame by frame: the GPU world (old/new volumes and count
// octree), the GPU editor and the moving-voxel pass. Each frame applies the scene's timed edits for
// that frame plus whatever was queued, then runs one moving-voxel tick.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/ecs.h"
#include "edit/edit_queue.h"
#include "edit/falling_voxels.h"
#include "edit/gpu_editor.h"
#include "gpu/context.h"
#include "grid/edit_command.h"
#include "grid/volume.h"
#include "world/gpu_world.h"

namespace voxel {

struct FrameReport {
    int frame = -1;       // the frame that was advanced
    EditStats edits;      // the world's edits of that frame
    FallingStats falling; // its moving-voxel tick
    // Every edit the frame applied, in order, with its target ("" the world, else an entity name).
    std::vector<std::pair<std::string, EditCommand>> appliedEdits;
};

// What a simulation starts from: the world's voxels before any timed edit, its palette, the octree
// leaf size and the timed edits (scene order).
struct SimulationDesc {
    VoxelVolume world;
    Palette palette;
    int leafSize = 32;
    std::vector<EditDesc> edits;
    std::string name = "world"; // for error messages, e.g. the scene file's name
};

class WorldSimulation {
public:
    WorldSimulation(gpu::Context& context, const SimulationDesc& desc);

    // Applies the timed edits whose frame is frame() and the queued ones, runs one moving-voxel tick,
    // and advances frame() by one. Edits naming an entity go to that entity's voxel body in the
    // attached registry (an Error when none is attached or no entity has that name).
    void advanceFrame();
    // Entities that edits may target (EntityName + VoxelBody); nullptr detaches.
    void attachEntities(Registry* registry) { entities_ = registry; }
    int frame() const { return frame_; }
    const FrameReport& lastFrame() const { return lastFrame_; }

    // Solid voxels of the world, read back from the octree's root count.
    uint64_t solidCount() const;

    EditQueue& queue() { return queue_; }
    GpuWorld& world() { return *world_; }
    GpuEditor& editor() { return *editor_; }
    FallingVoxels& falling() { return *falling_; }
    // Device memory of the volumes, the octree and the moving-voxel bookkeeping.
    size_t deviceBytes() const { return world_->deviceBytes() + falling_->deviceBytes(); }

private:
    gpu::Context& context_;
    std::string sceneName_;
    std::vector<EditDesc> timedEdits_; // sorted by frame, stable
    std::vector<size_t> editIndex_;    // each timed edit's index in the scene file
    size_t nextTimedEdit_ = 0;
    std::unique_ptr<GpuWorld> world_;
    std::unique_ptr<FallingVoxels> falling_;
    std::unique_ptr<GpuEditor> editor_;
    EditQueue queue_;
    int frame_ = 0;
    FrameReport lastFrame_;
    Registry* entities_ = nullptr;
};

} // namespace voxel
