// GpuEditor: turns a batch of edits into per-brick work lists (CSR: brick records, then the edit
// indices of each brick in batch order) and records the edit pass.
#include "edit/gpu_editor.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/log.h"
#include "edit/gpu_edit_support.h"
#include "edit_types.h"
#include "shaders/edit_apply_comp.h"

namespace voxel {
namespace {

struct EditPush {
    glm::ivec4 grid;  // xyz brick grid, w flags
    glm::uvec4 batch; // x brick records
};

uint32_t floatBits(float f)
{
    uint32_t bits;
    std::memcpy(&bits, &f, sizeof(bits));
    return bits;
}

gpu::GpuEdit toGpu(const EditCommand& edit)
{
    gpu::GpuEdit g{};
    g.op = glm::ivec4(int(edit.op), int(edit.material), 0, 0);
    if (edit.op == EditOp::SetVoxel) {
        g.boxMin = glm::ivec4(edit.at, 0);
        g.boxMax = glm::ivec4(edit.at + 1, 0);
    } else {
        g.boxMin = glm::ivec4(edit.min, 0);
        g.boxMax = glm::ivec4(edit.max, 0);
    }
    g.sphere = glm::uvec4(floatBits(edit.center.x), floatBits(edit.center.y), floatBits(edit.center.z), floatBits(edit.radius));
    g.from = glm::uvec4(floatBits(edit.from.x), floatBits(edit.from.y), floatBits(edit.from.z), 0u);
    g.to = glm::uvec4(floatBits(edit.to.x), floatBits(edit.to.y), floatBits(edit.to.z), 0u);
    return g;
}

// Whether a brick can hold a voxel the edit covers. Every voxel centre of a brick lies within
// 3.5 * sqrt(3) of the brick's centre; the slack keeps the cull conservative under rounding.
bool brickMayBeCovered(const EditCommand& edit, glm::ivec3 brick)
{
    const glm::dvec3 centre = glm::dvec3(brick * EDIT_BRICK) + 4.0;
    const double reach = double(edit.radius) + 3.5 * std::sqrt(3.0);
    switch (edit.op) {
    case EditOp::FillSphere:
    case EditOp::CarveSphere:
    case EditOp::Paint: {
        const glm::dvec3 d = centre - glm::dvec3(edit.center);
        return glm::length(d) <= reach * (1.0 + 1e-9) + 1e-6;
    }
    case EditOp::FillCapsule:
    case EditOp::CarveCapsule: {
        const glm::dvec3 a(edit.from), ab = glm::dvec3(edit.to) - a;
        const double len2 = glm::dot(ab, ab);
        const double t = len2 > 0.0 ? std::clamp(glm::dot(centre - a, ab) / len2, 0.0, 1.0) : 0.0;
        return glm::length(centre - (a + t * ab)) <= reach * (1.0 + 1e-9) + 1e-6 * (1.0 + std::sqrt(len2));
    }
    default:
        return true;
    }
}

} // namespace

GpuEditor::GpuEditor(gpu::Context& context, GpuWorld& world, gpu::Buffer* activityMask)
    : context_(context), world_(world), activity_(activityMask)
{
    edit_gpu::requireEditFeatures(context, "edit pass");
    brickGrid_ = (world.size() + (EDIT_BRICK - 1)) / EDIT_BRICK;
    info_ = edit_gpu::makeOctreeInfoBuffer(context, world);
    dummyActivity_ = gpu::Buffer(context, {16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, gpu::MemoryUsage::DeviceLocal, "edit activity (unused)"});
    std::vector<VkDescriptorType> bindings = {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,  VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,  VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                              VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                              VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                              VK_DESCRIPTOR_TYPE_STORAGE_BUFFER};
    pipeline_ = gpu::ComputePipeline(context, {spirv_edit_apply, bindings, sizeof(EditPush), "edit apply"});
    // Parity 0: the image current now is current; parity 1 after a swap. A single-buffered world
    // binds its one image twice and never writes the second binding.
    images_[0] = &world.current();
    images_[1] = world.doubleBuffered() ? &world.next() : &world.current();
}

void GpuEditor::bindSlot(Slot& slot)
{
    for (int parity = 0; parity < 2; ++parity) {
        gpu::Image& current = *images_[size_t(parity)];
        gpu::Image& next = *images_[size_t(1 - parity)];
        gpu::DescriptorSet set(context_, pipeline_);
        set.bind(0, current).bind(1, next).bind(2, world_.octreeCounts()).bind(3, info_).bind(4, slot.edits).bind(5, slot.bricks)
            .bind(6, slot.indices).bind(7, slot.regionData).bind(8, activity_ ? *activity_ : dummyActivity_).bind(9, slot.stats);
        slot.sets[size_t(parity)] = std::move(set);
    }
    slot.setsValid = true;
}

void GpuEditor::recordBatch(VkCommandBuffer cmd, std::span<const EditCommand> edits, std::span<const RegionUpload> regions)
{
    Slot& slot = slots_[size_t(nextSlot_)];
    lastSlot_ = nextSlot_;
    nextSlot_ = (nextSlot_ + 1) % kSlots;

    const glm::ivec3 size = world_.size();
    std::vector<gpu::GpuEdit> items;
    items.reserve(edits.size() + regions.size());
    std::vector<uint8_t> regionBytes;
    pairs_.clear();
    auto addBricks = [&](VoxelBox box, const EditCommand* edit) {
        const uint32_t item = uint32_t(items.size() - 1);
        const glm::ivec3 lo = box.min / EDIT_BRICK, hi = (box.max - 1) / EDIT_BRICK;
        for (int z = lo.z; z <= hi.z; ++z)
            for (int y = lo.y; y <= hi.y; ++y)
                for (int x = lo.x; x <= hi.x; ++x) {
                    if (edit && !brickMayBeCovered(*edit, {x, y, z})) continue;
                    const uint64_t brick = uint64_t(x) + uint64_t(brickGrid_.x) * (uint64_t(y) + uint64_t(brickGrid_.y) * uint64_t(z));
                    pairs_.push_back(brick << 32 | item);
                }
    };
    for (const EditCommand& edit : edits) {
        const VoxelBox box = editBounds(edit, size);
        if (box.empty()) continue;
        items.push_back(toGpu(edit));
        addBricks(box, &edit);
    }
    for (const RegionUpload& region : regions) {
        require(region.voxels != nullptr, "region upload: no voxels");
        const glm::ivec3 lo = glm::clamp(region.origin, glm::ivec3(0), size);
        const glm::ivec3 hi = glm::clamp(region.origin + region.voxels->size(), glm::ivec3(0), size);
        const VoxelBox box{lo, hi};
        if (box.empty()) continue;
        gpu::GpuEdit g{};
        g.op = glm::ivec4(EDIT_OP_REGION, 0, int(regionBytes.size()), 0);
        g.boxMin = glm::ivec4(lo, 0);
        g.boxMax = glm::ivec4(hi, 0);
        for (int z = lo.z; z < hi.z; ++z)
            for (int y = lo.y; y < hi.y; ++y) {
                const size_t start = region.voxels->index(glm::ivec3(lo.x, y, z) - region.origin);
                regionBytes.insert(regionBytes.end(), region.voxels->data().begin() + ptrdiff_t(start),
                                   region.voxels->data().begin() + ptrdiff_t(start) + (hi.x - lo.x));
            }
        regionBytes.resize((regionBytes.size() + 3) & ~size_t(3));
        items.push_back(g);
        addBricks(box, nullptr);
    }
    // Pairs were produced item by item, so sorting by (brick, item) keeps each brick's edits in order.
    if (!std::is_sorted(pairs_.begin(), pairs_.end())) std::sort(pairs_.begin(), pairs_.end());

    std::vector<glm::uvec4> bricks;
    std::vector<uint32_t> indices(pairs_.size());
    for (size_t i = 0; i < pairs_.size(); ++i) {
        const uint64_t brick = pairs_[i] >> 32;
        indices[i] = uint32_t(pairs_[i] & 0xffffffffu);
        if (i == 0 || (pairs_[i - 1] >> 32) != brick) {
            const uint32_t x = uint32_t(brick % uint64_t(brickGrid_.x));
            const uint32_t y = uint32_t((brick / uint64_t(brickGrid_.x)) % uint64_t(brickGrid_.y));
            const uint32_t z = uint32_t(brick / (uint64_t(brickGrid_.x) * uint64_t(brickGrid_.y)));
            bricks.push_back(glm::uvec4(x, y, z, uint32_t(i)));
        }
    }
    const uint32_t brickCount = uint32_t(bricks.size());
    bricks.push_back(glm::uvec4(0u, 0u, 0u, uint32_t(indices.size()))); // sentinel

    bool grown = false;
    grown |= edit_gpu::ensureHostBuffer(context_, slot.edits, items.size() * sizeof(gpu::GpuEdit), "edit list");
    grown |= edit_gpu::ensureHostBuffer(context_, slot.bricks, bricks.size() * sizeof(glm::uvec4), "edit bricks");
    grown |= edit_gpu::ensureHostBuffer(context_, slot.indices, indices.size() * sizeof(uint32_t), "edit indices");
    grown |= edit_gpu::ensureHostBuffer(context_, slot.regionData, regionBytes.size(), "edit regions");
    grown |= edit_gpu::ensureHostBuffer(context_, slot.stats, EDIT_STAT_WORDS * sizeof(uint32_t), "edit stats");
    if (grown || !slot.setsValid) bindSlot(slot);
    if (!items.empty()) std::memcpy(slot.edits.mapped(), items.data(), items.size() * sizeof(gpu::GpuEdit));
    std::memcpy(slot.bricks.mapped(), bricks.data(), bricks.size() * sizeof(glm::uvec4));
    if (!indices.empty()) std::memcpy(slot.indices.mapped(), indices.data(), indices.size() * sizeof(uint32_t));
    if (!regionBytes.empty()) std::memcpy(slot.regionData.mapped(), regionBytes.data(), regionBytes.size());
    std::memset(slot.stats.mapped(), 0, EDIT_STAT_WORDS * sizeof(uint32_t));
    slot.commands = uint32_t(items.size());
    slot.bricksUsed = brickCount;
    if (brickCount == 0) return;

    const int parity = &world_.current() == images_[0] ? 0 : 1;
    int flags = 0;
    if (world_.doubleBuffered()) flags |= EDIT_FLAG_WRITE_NEXT;
    if (activity_) flags |= EDIT_FLAG_MARK_ACTIVE;
    if (forceExact_) flags |= EDIT_FLAG_FORCE_EXACT;
    EditPush push{glm::ivec4(brickGrid_, flags), glm::uvec4(brickCount, 0u, 0u, 0u)};
    gpu::computeBarrier(cmd);
    pipeline_.bind(cmd, slot.sets[size_t(parity)].handle());
    pipeline_.pushConstants(cmd, &push, sizeof(push));
    vkCmdDispatch(cmd, edit_gpu::loopedGroups(brickCount), 1, 1);
    gpu::computeBarrier(cmd);
    edit_gpu::hostReadBarrier(cmd);
}

void GpuEditor::recordApply(VkCommandBuffer cmd, std::span<const EditCommand> edits, std::span<const RegionUpload> regions)
{
    recordBatch(cmd, edits, regions);
}

void GpuEditor::recordUploadRegion(VkCommandBuffer cmd, glm::ivec3 origin, const VoxelVolume& voxels)
{
    RegionUpload region{origin, &voxels};
    recordBatch(cmd, {}, std::span<const RegionUpload>(&region, 1));
}

EditStats GpuEditor::apply(std::span<const EditCommand> edits)
{
    context_.submitAndWait([&](VkCommandBuffer cmd) { recordApply(cmd, edits); });
    return lastStats();
}

EditStats GpuEditor::uploadRegion(glm::ivec3 origin, const VoxelVolume& voxels)
{
    context_.submitAndWait([&](VkCommandBuffer cmd) { recordUploadRegion(cmd, origin, voxels); });
    return lastStats();
}

EditStats GpuEditor::lastStats() const
{
    EditStats stats;
    if (lastSlot_ < 0) return stats;
    const Slot& slot = slots_[size_t(lastSlot_)];
    const uint32_t* words = static_cast<const uint32_t*>(slot.stats.mapped());
    stats.commands = slot.commands;
    stats.bricks = slot.bricksUsed;
    stats.changedVoxels = words[EDIT_STAT_CHANGED];
    stats.filledVoxels = words[EDIT_STAT_FILLED];
    stats.emptiedVoxels = words[EDIT_STAT_EMPTIED];
    return stats;
}

} // namespace voxel
