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
#include "shaders/edit_finish_comp.h"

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
    using T = VkDescriptorType;
    const T si = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, sb = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, ub = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    pipeline_ = gpu::ComputePipeline(context, {spirv_edit_apply, {si, si, sb, ub, sb, sb, sb, sb, sb}, sizeof(EditPush), "edit apply"});
    finish_ = gpu::ComputePipeline(context, {spirv_edit_finish, {sb, sb, sb, ub, sb, sb}, sizeof(EditPush), "edit finish"});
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
            .bind(6, slot.indices).bind(7, slot.regionData).bind(8, slot.brickSums);
        slot.sets[size_t(parity)] = std::move(set);
    }
    slot.finishSet = gpu::DescriptorSet(context_, finish_);
    slot.finishSet.bind(0, slot.bricks).bind(1, slot.brickSums).bind(2, world_.octreeCounts()).bind(3, info_)
        .bind(4, activity_ ? *activity_ : dummyActivity_).bind(5, slot.stats);
    slot.setsValid = true;
}

void GpuEditor::recordBatch(VkCommandBuffer cmd, std::span<const EditCommand> edits, std::span<const RegionUpload> regions)
{
    Slot& slot = slots_[size_t(nextSlot_)];
    lastSlot_ = nextSlot_;
    nextSlot_ = (nextSlot_ + 1) % kSlots;

    const glm::ivec3 size = world_.size();
    if (brickCounts_.empty()) brickCounts_.assign(size_t(brickGrid_.x) * size_t(brickGrid_.y) * size_t(brickGrid_.z), 0u);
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
        glm::ivec3 lo, hi;
        for (int a = 0; a < 3; ++a) { // in 64 bits: origin + size may overflow int
            lo[a] = int(std::clamp<int64_t>(region.origin[a], 0, size[a]));
            hi[a] = int(std::clamp<int64_t>(int64_t(region.origin[a]) + region.voxels->size()[a], 0, size[a]));
        }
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
    // Group the (brick, item) pairs by brick with a counting sort over a dense per-brick table:
    // O(pairs), and since pairs were produced item by item, each brick's edits stay in batch order.
    // Bricks are listed in the order they were first touched (any order works).
    std::vector<uint32_t> touched;
    for (uint64_t pair : pairs_) {
        const uint32_t brick = uint32_t(pair >> 32);
        if (brickCounts_[brick]++ == 0) touched.push_back(brick);
    }
    std::vector<glm::uvec4> bricks;
    bricks.reserve(touched.size() + 1);
    uint32_t running = 0;
    for (uint32_t brick : touched) {
        const uint32_t count = brickCounts_[brick];
        brickCounts_[brick] = running; // becomes the brick's write cursor
        const uint32_t x = brick % uint32_t(brickGrid_.x);
        const uint32_t y = (brick / uint32_t(brickGrid_.x)) % uint32_t(brickGrid_.y);
        const uint32_t z = brick / (uint32_t(brickGrid_.x) * uint32_t(brickGrid_.y));
        bricks.push_back(glm::uvec4(x, y, z, running));
        running += count;
    }
    std::vector<uint32_t> indices(pairs_.size());
    for (uint64_t pair : pairs_) indices[brickCounts_[uint32_t(pair >> 32)]++] = uint32_t(pair & 0xffffffffu);
    for (uint32_t brick : touched) brickCounts_[brick] = 0;
    const uint32_t brickCount = uint32_t(bricks.size());
    bricks.push_back(glm::uvec4(0u, 0u, 0u, uint32_t(indices.size()))); // sentinel

    slot.commands = uint32_t(items.size());
    slot.bricksUsed = brickCount;
    edit_gpu::ensureHostBuffer(context_, slot.statsHost, EDIT_STAT_WORDS * sizeof(uint32_t), "edit stats readback");
    std::memset(slot.statsHost.mapped(), 0, EDIT_STAT_WORDS * sizeof(uint32_t));
    if (brickCount == 0) return;

    struct Section {
        const void* data;
        VkDeviceSize bytes;
        gpu::Buffer* target;
        const char* name;
    };
    const Section sections[] = {{items.data(), items.size() * sizeof(gpu::GpuEdit), &slot.edits, "edit list"},
                                {bricks.data(), bricks.size() * sizeof(glm::uvec4), &slot.bricks, "edit bricks"},
                                {indices.data(), indices.size() * sizeof(uint32_t), &slot.indices, "edit indices"},
                                {regionBytes.data(), regionBytes.size(), &slot.regionData, "edit regions"}};
    VkDeviceSize stagingBytes = 0;
    for (const Section& section : sections) stagingBytes += (section.bytes + 255) & ~VkDeviceSize(255);
    edit_gpu::ensureHostBuffer(context_, slot.staging, stagingBytes, "edit staging"); // named by copies only
    bool rebind = !slot.setsValid;
    for (const Section& section : sections) rebind |= edit_gpu::ensureDeviceBuffer(context_, *section.target, section.bytes, section.name);
    rebind |= edit_gpu::ensureDeviceBuffer(context_, slot.brickSums, VkDeviceSize(brickCount) * sizeof(glm::uvec4), "edit brick sums");
    rebind |= edit_gpu::ensureDeviceBuffer(context_, slot.stats, EDIT_STAT_WORDS * sizeof(uint32_t), "edit stats");
    if (rebind) bindSlot(slot);

    gpu::computeBarrier(cmd); // earlier passes on the world, and an earlier batch's copies, finish first
    VkDeviceSize offset = 0;
    for (const Section& section : sections) {
        if (section.bytes == 0) continue;
        std::memcpy(static_cast<char*>(slot.staging.mapped()) + offset, section.data, section.bytes);
        VkBufferCopy copy{offset, 0, section.bytes};
        vkCmdCopyBuffer(cmd, slot.staging.handle(), section.target->handle(), 1, &copy);
        offset += (section.bytes + 255) & ~VkDeviceSize(255);
    }
    vkCmdFillBuffer(cmd, slot.stats.handle(), 0, VK_WHOLE_SIZE, 0u);
    vkCmdFillBuffer(cmd, slot.brickSums.handle(), 0, VkDeviceSize(brickCount) * sizeof(glm::uvec4), 0u);

    const int parity = &world_.current() == images_[0] ? 0 : 1;
    int flags = 0;
    if (world_.doubleBuffered()) flags |= EDIT_FLAG_WRITE_NEXT;
    if (activity_) flags |= EDIT_FLAG_MARK_ACTIVE;
    if (forceExact_) flags |= EDIT_FLAG_FORCE_EXACT;
    EditPush push{glm::ivec4(brickGrid_, flags), glm::uvec4(brickCount, 0u, 0u, 0u)};
    world_.markVoxelsChanged();
    gpu::computeBarrier(cmd);
    pipeline_.bind(cmd, slot.sets[size_t(parity)].handle());
    pipeline_.pushConstants(cmd, &push, sizeof(push));
    vkCmdDispatch(cmd, edit_gpu::loopedGroups(brickCount), 1, 1);
    gpu::computeBarrier(cmd);
    finish_.bind(cmd, slot.finishSet.handle());
    finish_.pushConstants(cmd, &push, sizeof(push));
    vkCmdDispatch(cmd, edit_gpu::loopedGroups((uint64_t(brickCount) + EDIT_FINISH_GROUP - 1) / EDIT_FINISH_GROUP), 1, 1);
    gpu::computeBarrier(cmd);
    VkBufferCopy statsCopy{0, 0, EDIT_STAT_WORDS * sizeof(uint32_t)};
    vkCmdCopyBuffer(cmd, slot.stats.handle(), slot.statsHost.handle(), 1, &statsCopy);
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
    const uint32_t* words = static_cast<const uint32_t*>(slot.statsHost.mapped());
    stats.commands = slot.commands;
    stats.bricks = slot.bricksUsed;
    stats.changedVoxels = words[EDIT_STAT_CHANGED];
    stats.filledVoxels = words[EDIT_STAT_FILLED];
    stats.emptiedVoxels = words[EDIT_STAT_EMPTIED];
    return stats;
}

} // namespace voxel
