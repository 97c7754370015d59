// GpuEntityPool: pool allocation, batched uploads, per-frame records and BVH.
#include "render/gpu_entities.h"

#include <algorithm>
#include <cstring>

#include "core/error.h"
#include "core/log.h"

namespace voxel {

GpuEntityPool::GpuEntityPool(gpu::Context& context, const GpuEntityPoolDesc& desc)
    : context_(context), desc_(desc), voxelAllocator_(desc.voxelBytes / kVoxelUnit), countAllocator_(desc.countCapacity)
{
    require(desc.maxEntities > 0 && desc.voxelBytes >= kVoxelUnit && desc.countCapacity > 0, "entity pool: empty capacity");
    records_ = gpu::Buffer(context, {VkDeviceSize(desc.maxEntities) * sizeof(gpu::EntityRecord)});
    bvhNodes_ = gpu::Buffer(context, {VkDeviceSize(2 * desc.maxEntities) * sizeof(gpu::BvhNode)});
    bvhEntities_ = gpu::Buffer(context, {VkDeviceSize(desc.maxEntities) * sizeof(int)});
    voxels_ = gpu::Buffer(context, {VkDeviceSize(desc.voxelBytes)});
    counts_ = gpu::Buffer(context, {VkDeviceSize(desc.countCapacity) * sizeof(uint32_t)});
}

void GpuEntityPool::worldBounds(glm::ivec3 size, glm::vec3 position, glm::quat rotation, glm::vec3& lo, glm::vec3& hi)
{
    glm::mat3 r = glm::mat3_cast(rotation);
    glm::vec3 half = glm::vec3(size) * 0.5f;
    // Extent of a rotated box: |R| applied to the half size.
    glm::vec3 extent(0.0f);
    for (int col = 0; col < 3; ++col) extent += glm::abs(r[col]) * half[col];
    // A hair of slack so float error in the shader's box test never culls a touching ray.
    extent += glm::vec3(1e-3f) + 1e-5f * glm::abs(position);
    lo = position - extent;
    hi = position + extent;
}

GpuEntityPool::Handle GpuEntityPool::add(const VoxelVolume& volume)
{
    glm::ivec3 size = volume.size();
    require(size.x >= 1 && size.y >= 1 && size.z >= 1 && size.x <= 1024 && size.y <= 1024 && size.z <= 1024,
            concat("entity volume ", size.x, "x", size.y, "x", size.z, " outside 1..1024 per axis"));
    Handle handle;
    if (!freeHandles_.empty()) {
        handle = freeHandles_.back();
        freeHandles_.pop_back();
    } else {
        require(slots_.size() < desc_.maxEntities, concat("entity pool: more than ", desc_.maxEntities, " entities"));
        handle = Handle(slots_.size());
        slots_.emplace_back();
    }
    Slot& slot = slots_[handle];
    slot.layout = CountOctreeLayout(size, desc_.leafSize);
    require(slot.layout.levelCount() <= ENTITY_MAX_LEVELS, "entity volume: too many octree levels");
    uint64_t voxelUnits = (volume.voxelCount() + kVoxelUnit - 1) / kVoxelUnit;
    auto voxels = voxelAllocator_.allocate(uint32_t(voxelUnits));
    auto counts = voxels ? countAllocator_.allocate(uint32_t(slot.layout.totalCells())) : std::nullopt;
    if (!voxels || !counts) {
        if (voxels) voxelAllocator_.release(*voxels);
        freeHandles_.push_back(handle);
        throw Error(concat("entity pool full: no room for a ", size.x, "x", size.y, "x", size.z, " volume (",
                           voxelAllocator_.freeUnits() * kVoxelUnit, " voxel bytes free, largest block ",
                           voxelAllocator_.largestFreeBlock() * kVoxelUnit, ")"));
    }
    slot.used = true;
    slot.size = size;
    slot.voxels = *voxels;
    slot.counts = *counts;
    slot.position = glm::vec3(size) * 0.5f;
    slot.rotation = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
    ++liveCount_;
    queueVolume(handle, volume);
    return handle;
}

void GpuEntityPool::update(Handle handle, const VoxelVolume& volume)
{
    require(valid(handle), "entity pool: update of a removed entity");
    require(volume.size() == slots_[handle].size, "entity pool: update must keep the volume size");
    queueVolume(handle, volume);
}

void GpuEntityPool::remove(Handle handle)
{
    require(valid(handle), "entity pool: remove of a removed entity");
    Slot& slot = slots_[handle];
    voxelAllocator_.release(slot.voxels);
    countAllocator_.release(slot.counts);
    slot.used = false;
    freeHandles_.push_back(handle);
    --liveCount_;
}

void GpuEntityPool::setTransform(Handle handle, glm::vec3 position, glm::quat rotation)
{
    require(valid(handle), "entity pool: transform of a removed entity");
    slots_[handle].position = position;
    slots_[handle].rotation = glm::normalize(rotation);
}

void GpuEntityPool::queueVolume(Handle handle, const VoxelVolume& volume)
{
    const Slot& slot = slots_[handle];
    PendingUpload voxels{&voxels_, VkDeviceSize(slot.voxels.offset) * kVoxelUnit, {}};
    voxels.bytes.assign(volume.data().begin(), volume.data().end());
    voxels.bytes.resize((voxels.bytes.size() + 3) & ~size_t(3), 0);
    pending_.push_back(std::move(voxels));
    CountOctree octree(volume.size(), desc_.leafSize);
    octree.build(volume);
    PendingUpload counts{&counts_, VkDeviceSize(slot.counts.offset) * sizeof(uint32_t), {}};
    counts.bytes.resize(octree.memoryBytes());
    std::memcpy(counts.bytes.data(), octree.counts().data(), counts.bytes.size());
    pending_.push_back(std::move(counts));
}

gpu::EntityRecord GpuEntityPool::record(const Slot& slot) const
{
    gpu::EntityRecord r{};
    glm::mat3 rot = glm::mat3_cast(slot.rotation); // column-major: rot[c][r]
    glm::mat3 inv = glm::transpose(rot);
    glm::vec3 t = -(inv * slot.position) + glm::vec3(slot.size) * 0.5f;
    for (int row = 0; row < 3; ++row) {
        r.worldToLocal[row] = glm::vec4(inv[0][row], inv[1][row], inv[2][row], t[row]);
        r.localToWorld[row] = glm::vec4(rot[0][row], rot[1][row], rot[2][row], 0.0f);
    }
    r.size = glm::ivec4(slot.size, slot.layout.levelCount());
    r.data = glm::ivec4(int(slot.voxels.offset * kVoxelUnit), int(slot.counts.offset), slot.layout.leafShift(), 0);
    for (int l = 0; l < slot.layout.levelCount(); ++l) r.levelOffsets[l / 4][l % 4] = int(slot.layout.levelOffset(l));
    return r;
}

void GpuEntityPool::buildBvh(std::vector<gpu::BvhNode>& nodes, uint32_t index, std::vector<int>& order, const std::vector<glm::vec3>& lo,
                             const std::vector<glm::vec3>& hi, const std::vector<glm::vec3>& centre, uint32_t begin, uint32_t end)
{
    glm::vec3 bmin(1e30f), bmax(-1e30f), cmin(1e30f), cmax(-1e30f);
    for (uint32_t i = begin; i < end; ++i) {
        bmin = glm::min(bmin, lo[size_t(order[i])]);
        bmax = glm::max(bmax, hi[size_t(order[i])]);
        cmin = glm::min(cmin, centre[size_t(order[i])]);
        cmax = glm::max(cmax, centre[size_t(order[i])]);
    }
    auto bits = [](int v) {
        float f;
        std::memcpy(&f, &v, sizeof(f));
        return f;
    };
    if (end - begin <= BVH_LEAF_SIZE) {
        nodes[index] = {glm::vec4(bmin, bits(int(begin))), glm::vec4(bmax, bits(int(end - begin)))};
        return;
    }
    // Median split on the widest axis of the centres; children adjacent so the shader finds the
    // second at first + 1.
    glm::vec3 extent = cmax - cmin;
    int axis = extent.x >= extent.y ? (extent.x >= extent.z ? 0 : 2) : (extent.y >= extent.z ? 1 : 2);
    uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int a, int b) { return centre[size_t(a)][axis] < centre[size_t(b)][axis]; });
    uint32_t children = uint32_t(nodes.size());
    nodes.resize(nodes.size() + 2);
    buildBvh(nodes, children, order, lo, hi, centre, begin, mid);
    buildBvh(nodes, children + 1, order, lo, hi, centre, mid, end);
    nodes[index] = {glm::vec4(bmin, bits(int(children))), glm::vec4(bmax, bits(0))};
}

void GpuEntityPool::commit()
{
    // Records for every slot (unused ones are never referenced), BVH over live entities.
    std::vector<gpu::EntityRecord> records(slots_.size());
    std::vector<int> order;
    std::vector<glm::vec3> lo(slots_.size()), hi(slots_.size()), centre(slots_.size());
    for (size_t i = 0; i < slots_.size(); ++i) {
        if (!slots_[i].used) continue;
        records[i] = record(slots_[i]);
        worldBounds(slots_[i].size, slots_[i].position, slots_[i].rotation, lo[i], hi[i]);
        centre[i] = (lo[i] + hi[i]) * 0.5f;
        order.push_back(int(i));
    }
    std::vector<gpu::BvhNode> nodes;
    if (!order.empty()) {
        nodes.reserve(2 * order.size());
        nodes.resize(1);
        buildBvh(nodes, 0, order, lo, hi, centre, 0, uint32_t(order.size()));
    }
    bvhNodeCount_ = uint32_t(nodes.size());
    require(nodes.size() <= 2 * size_t(desc_.maxEntities) + 8 && nodes.size() * sizeof(gpu::BvhNode) <= bvhNodes_.size(),
            "entity pool: BVH larger than its buffer");

    auto queue = [&](const gpu::Buffer& buffer, const void* data, size_t bytes) {
        if (bytes == 0) return;
        PendingUpload p{&buffer, 0, std::vector<uint8_t>(bytes)};
        std::memcpy(p.bytes.data(), data, bytes);
        pending_.push_back(std::move(p));
    };
    queue(records_, records.data(), records.size() * sizeof(gpu::EntityRecord));
    queue(bvhNodes_, nodes.data(), nodes.size() * sizeof(gpu::BvhNode));
    queue(bvhEntities_, order.data(), order.size() * sizeof(int));

    // One staging buffer and one submit for everything queued.
    size_t total = 0;
    for (const auto& p : pending_) total += p.bytes.size();
    if (total == 0) return;
    gpu::Buffer staging(context_, {total, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, gpu::MemoryUsage::HostVisible, "entity staging"});
    size_t at = 0;
    for (const auto& p : pending_) {
        std::memcpy(static_cast<uint8_t*>(staging.mapped()) + at, p.bytes.data(), p.bytes.size());
        at += p.bytes.size();
    }
    context_.submitAndWait([&](VkCommandBuffer cmd) {
        size_t from = 0;
        for (const auto& p : pending_) {
            VkBufferCopy copy{from, p.offset, p.bytes.size()};
            vkCmdCopyBuffer(cmd, staging.handle(), p.buffer->handle(), 1, &copy);
            from += p.bytes.size();
        }
    });
    pending_.clear();
}

} // namespace voxel
