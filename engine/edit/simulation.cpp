// WorldSimulation: frame loop of the world's edits and moving voxels, one submit per frame.
#include "edit/simulation.h"

#include "edit/entity_edits.h"

#include <algorithm>

#include "core/error.h"
#include "core/log.h"

namespace voxel {

WorldSimulation::WorldSimulation(gpu::Context& context, const SimulationDesc& desc) : context_(context), sceneName_(desc.name)
{
    std::vector<size_t> order(desc.edits.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return desc.edits[a].frame < desc.edits[b].frame; });
    for (size_t i : order) timedEdits_.push_back(desc.edits[i]);
    editIndex_ = order; // each edit's place in the file, for error messages

    world_ = std::make_unique<GpuWorld>(context_, GpuWorldDesc{desc.world.size(), desc.leafSize, true});
    world_->upload(desc.world);
    world_->uploadPalette(desc.palette);
    falling_ = std::make_unique<FallingVoxels>(context_, *world_);
    falling_->setFallingMaterials(desc.palette);
    editor_ = std::make_unique<GpuEditor>(context_, *world_, &falling_->pendingMask());
}

void WorldSimulation::advanceFrame()
{
    while (nextTimedEdit_ < timedEdits_.size() && timedEdits_[nextTimedEdit_].frame <= frame_) {
        const EditDesc& edit = timedEdits_[nextTimedEdit_];
        if (edit.frame == frame_) queue_.push(edit.command, edit.target);
        ++nextTimedEdit_;
    }
    lastFrame_.appliedEdits.clear();
    for (const std::string& target : queue_.targets()) {
        if (target.empty() || target == "world") continue;
        require(entities_ != nullptr, concat(sceneName_, ": edit target \"", target, "\": no entities attached to this simulation"));
        for (const EditCommand& command : queue_.take(target)) {
            applyEntityEdit(*entities_, target, command, sceneName_);
            lastFrame_.appliedEdits.emplace_back(target, command);
        }
    }
    const std::vector<EditCommand> edits = queue_.take();
    for (const EditCommand& command : edits) lastFrame_.appliedEdits.emplace_back(std::string(), command);
    context_.submitAndWait([&](VkCommandBuffer cmd) {
        if (!edits.empty()) editor_->recordApply(cmd, edits);
        falling_->recordTick(cmd);
    });
    lastFrame_.frame = frame_;
    lastFrame_.edits = edits.empty() ? EditStats{} : editor_->lastStats();
    lastFrame_.falling = falling_->lastStats();
    ++frame_;
}

uint64_t WorldSimulation::solidCount() const
{
    uint32_t root = 0;
    const gpu::Buffer& counts = world_->octreeCounts();
    counts.download(&root, sizeof(root), counts.size() - sizeof(root));
    return root;
}

} // namespace voxel
