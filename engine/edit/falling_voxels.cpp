// FallingVoxels: buffers, the three passes (seed, compact, tick) and the CPU reference of the rule.
#include "edit/falling_voxels.h"

#include <bit>
#include <cstring>

#include "core/error.h"
#include "core/log.h"
#include "edit/gpu_edit_support.h"
#include "edit_types.h"
#include "shaders/falling_compact_comp.h"
#include "shaders/falling_finish_comp.h"
#include "shaders/falling_seed_comp.h"
#include "shaders/falling_tick_comp.h"

namespace voxel {
namespace {

struct CompactPush {
    glm::ivec4 grid;
};

struct FinishPush {
    glm::ivec4 grid;
};

struct SeedPush {
    glm::uvec4 falling[2];
    glm::ivec4 grid;
    glm::ivec4 size;
};

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

} // namespace

FallingVoxels::FallingVoxels(gpu::Context& context, GpuWorld& world) : context_(context), world_(world)
{
    require(world.doubleBuffered(), "moving voxels: the world must be double buffered (old and new volumes)");
    edit_gpu::requireEditFeatures(context, "moving voxels");
    grid_ = (world.size() + (EDIT_BRICK - 1)) / EDIT_BRICK;
    brickCount_ = uint32_t(grid_.x) * uint32_t(grid_.y) * uint32_t(grid_.z);
    const VkDeviceSize maskBytes = VkDeviceSize((brickCount_ + 31) / 32) * sizeof(uint32_t);
    info_ = edit_gpu::makeOctreeInfoBuffer(context, world);
    pending_ = gpu::Buffer(context, {maskBytes, kStorage, gpu::MemoryUsage::DeviceLocal, "falling pending bricks"});
    scheduled_ = gpu::Buffer(context, {maskBytes, kStorage, gpu::MemoryUsage::DeviceLocal, "falling scheduled bricks"});
    list_ = gpu::Buffer(context, {VkDeviceSize(brickCount_) * sizeof(uint32_t), kStorage, gpu::MemoryUsage::DeviceLocal, "falling brick list"});
    args_ = gpu::Buffer(context, {FALLING_ARG_WORDS * sizeof(uint32_t), kStorage | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT, gpu::MemoryUsage::DeviceLocal,
                                  "falling dispatch"});
    // Per list slot: the net change and counts of its brick; falling_finish.comp clears what it read.
    slotSums_ = gpu::Buffer(context, {VkDeviceSize(brickCount_) * 2 * sizeof(uint32_t), kStorage, gpu::MemoryUsage::DeviceLocal, "falling brick sums"});
    // Counters add up in device memory (atomics over the bus would be slow) and are copied back once.
    stats_ = gpu::Buffer(context, {(FALLING_STAT_WORDS + 1) * sizeof(uint32_t), kStorage, gpu::MemoryUsage::DeviceLocal, "falling stats"});
    statsHost_ = gpu::Buffer(context, {(FALLING_STAT_WORDS + 1) * sizeof(uint32_t), kStorage, gpu::MemoryUsage::HostVisible, "falling stats readback"});
    std::vector<uint32_t> zeros((brickCount_ + 31) / 32, 0u);
    pending_.upload(zeros.data(), maskBytes);
    scheduled_.upload(zeros.data(), maskBytes);
    std::vector<uint32_t> zeroSums(size_t(brickCount_) * 2, 0u);
    slotSums_.upload(zeroSums.data(), zeroSums.size() * sizeof(uint32_t));
    std::memset(statsHost_.mapped(), 0, statsHost_.size());

    using T = VkDescriptorType;
    const T sb = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, si = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, ub = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    compact_ = gpu::ComputePipeline(context, {spirv_falling_compact, {sb, sb, sb, sb}, sizeof(CompactPush), "falling compact"});
    tickPipeline_ = gpu::ComputePipeline(context, {spirv_falling_tick, {si, si, sb, ub, sb, sb, sb, sb, sb, sb}, sizeof(Push), "falling tick"});
    finish_ = gpu::ComputePipeline(context, {spirv_falling_finish, {sb, sb, sb, sb, ub, sb, sb}, sizeof(FinishPush), "falling finish"});
    seed_ = gpu::ComputePipeline(context, {spirv_falling_seed, {si, sb}, sizeof(SeedPush), "falling seed"});
    compactSet_ = gpu::DescriptorSet(context, compact_);
    compactSet_.bind(0, pending_).bind(1, scheduled_).bind(2, list_).bind(3, args_);
    finishSet_ = gpu::DescriptorSet(context, finish_);
    finishSet_.bind(0, list_).bind(1, args_).bind(2, slotSums_).bind(3, world.octreeCounts()).bind(4, info_).bind(5, pending_).bind(6, stats_);
    images_[0] = &world.current();
    images_[1] = &world.next();
    for (int parity = 0; parity < 2; ++parity) {
        gpu::Image& oldImage = *images_[size_t(parity)];
        gpu::Image& newImage = *images_[size_t(1 - parity)];
        tickSets_[size_t(parity)] = gpu::DescriptorSet(context, tickPipeline_);
        tickSets_[size_t(parity)].bind(0, oldImage).bind(1, newImage).bind(2, world.octreeCounts()).bind(3, info_).bind(4, scheduled_)
            .bind(5, pending_).bind(6, list_).bind(7, args_).bind(8, stats_).bind(9, slotSums_);
        seedSets_[size_t(parity)] = gpu::DescriptorSet(context, seed_);
        seedSets_[size_t(parity)].bind(0, oldImage).bind(1, pending_);
    }
}

void FallingVoxels::setFallingMaterials(const Palette& palette)
{
    falling_.fill(0u);
    for (uint32_t m = 1; m < 256; ++m)
        if (palette.materials[m].falling) falling_[m >> 5] |= 1u << (m & 31u);
    wakeAll_ = true;
}

bool FallingVoxels::anyFalling() const
{
    for (uint32_t w : falling_)
        if (w != 0u) return true;
    return false;
}

void FallingVoxels::recordTick(VkCommandBuffer cmd)
{
    lastTick_ = tick_;
    if (!anyFalling()) {
        std::memset(statsHost_.mapped(), 0, statsHost_.size());
        ++tick_;
        return;
    }
    const int parity = &world_.current() == images_[0] ? 0 : 1;
    const glm::uvec4 fallingWords[2] = {{falling_[0], falling_[1], falling_[2], falling_[3]}, {falling_[4], falling_[5], falling_[6], falling_[7]}};
    gpu::computeBarrier(cmd);
    if (wakeAll_) {
        SeedPush push{{fallingWords[0], fallingWords[1]}, glm::ivec4(grid_, 0), glm::ivec4(world_.size(), 0)};
        seed_.bind(cmd, seedSets_[size_t(parity)].handle());
        seed_.pushConstants(cmd, &push, sizeof(push));
        vkCmdDispatch(cmd, uint32_t(grid_.x), uint32_t(grid_.y), uint32_t(grid_.z));
        wakeAll_ = false;
    }
    const uint32_t initialArgs[FALLING_ARG_WORDS] = {0u, 1u, 1u, 0u, 0u, 1u, 1u, 0u};
    vkCmdUpdateBuffer(cmd, args_.handle(), 0, sizeof(initialArgs), initialArgs);
    vkCmdFillBuffer(cmd, stats_.handle(), 0, VK_WHOLE_SIZE, 0u);
    gpu::computeBarrier(cmd);

    CompactPush compactPush{glm::ivec4(grid_, int(brickCount_))};
    compact_.bind(cmd, compactSet_.handle());
    compact_.pushConstants(cmd, &compactPush, sizeof(compactPush));
    const uint32_t words = (brickCount_ + 31) / 32;
    vkCmdDispatch(cmd, (words + FALLING_COMPACT_GROUP - 1) / FALLING_COMPACT_GROUP, 1, 1);
    gpu::computeBarrier(cmd);
    vkCmdFillBuffer(cmd, pending_.handle(), 0, VK_WHOLE_SIZE, 0u);
    gpu::indirectBarrier(cmd);

    Push push{{fallingWords[0], fallingWords[1]}, glm::ivec4(grid_, 0), glm::uvec4(tick_, 0u, 0u, 0u)};
    tickPipeline_.bind(cmd, tickSets_[size_t(parity)].handle());
    tickPipeline_.pushConstants(cmd, &push, sizeof(push));
    vkCmdDispatchIndirect(cmd, args_.handle(), 0);
    gpu::computeBarrier(cmd);
    FinishPush finishPush{glm::ivec4(grid_, 0)};
    finish_.bind(cmd, finishSet_.handle());
    finish_.pushConstants(cmd, &finishPush, sizeof(finishPush));
    vkCmdDispatchIndirect(cmd, args_.handle(), FALLING_ARG_FINISH_GROUPS * sizeof(uint32_t));
    gpu::computeBarrier(cmd);
    VkBufferCopy copy{FALLING_ARG_COUNT * sizeof(uint32_t), FALLING_STAT_WORDS * sizeof(uint32_t), sizeof(uint32_t)};
    vkCmdCopyBuffer(cmd, args_.handle(), stats_.handle(), 1, &copy);
    gpu::computeBarrier(cmd);
    VkBufferCopy readback{0, 0, stats_.size()};
    vkCmdCopyBuffer(cmd, stats_.handle(), statsHost_.handle(), 1, &readback);
    edit_gpu::hostReadBarrier(cmd);
    world_.swap();
    ++tick_;
}

FallingStats FallingVoxels::tick()
{
    context_.submitAndWait([&](VkCommandBuffer cmd) { recordTick(cmd); });
    return lastStats();
}

FallingStats FallingVoxels::lastStats() const
{
    const uint32_t* words = static_cast<const uint32_t*>(statsHost_.mapped());
    FallingStats stats;
    stats.tick = lastTick_;
    stats.movedVoxels = words[FALLING_STAT_MOVED];
    stats.changedBricks = words[FALLING_STAT_CHANGED_BRICKS];
    stats.deferredMoves = words[FALLING_STAT_BLOCKED];
    stats.scheduledBricks = words[FALLING_STAT_WORDS];
    return stats;
}

uint32_t FallingVoxels::pendingBrickCount() const
{
    uint32_t count = 0;
    for (uint32_t word : pending_.downloadAll<uint32_t>()) count += uint32_t(std::popcount(word));
    return count;
}

size_t FallingVoxels::deviceBytes() const { return size_t(pending_.size() + scheduled_.size() + list_.size() + args_.size() + slotSums_.size() + stats_.size()); }

// ---------------------------------------------------------------- CPU reference

namespace {

constexpr glm::ivec2 kDiagonals[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};

uint32_t diagonalRotation(glm::ivec3 s, uint32_t tick)
{
    uint32_t h = uint32_t(s.x) * 0x9E3779B1u ^ uint32_t(s.z) * 0x85EBCA77u ^ tick * 0xC2B2AE3Du;
    h ^= h >> 15;
    h *= 0x2C1B3C6Du;
    h ^= h >> 12;
    return h & 3u;
}

glm::ivec3 moveOffset(int move) { return move == 0 ? glm::ivec3(0, -1, 0) : glm::ivec3(kDiagonals[move - 1].x, -1, kDiagonals[move - 1].y); }

struct FallingRule {
    const VoxelVolume& old;
    const Palette& palette;
    uint32_t tick;

    bool empty(glm::ivec3 p) const { return old.contains(p) && old.at(p) == kEmpty; }
    bool falls(glm::ivec3 p) const
    {
        if (!old.contains(p)) return false;
        const MaterialId m = old.at(p);
        return m != kEmpty && palette.materials[m].falling;
    }
    int wantedMove(glm::ivec3 s) const
    {
        if (empty(s + glm::ivec3(0, -1, 0))) return 0;
        const uint32_t r = diagonalRotation(s, tick);
        for (uint32_t k = 0; k < 4; ++k) {
            const uint32_t j = (r + k) & 3u;
            if (empty(s + glm::ivec3(kDiagonals[j].x, -1, kDiagonals[j].y))) return 1 + int(j);
        }
        return -1;
    }
    int chosenSource(glm::ivec3 t) const
    {
        for (int k = 0; k < 5; ++k) {
            const glm::ivec3 c = t - moveOffset(k);
            if (falls(c) && wantedMove(c) == k) return k;
        }
        return -1;
    }
};

} // namespace

uint64_t fallingTickCpu(VoxelVolume& volume, const Palette& palette, uint32_t tick)
{
    const VoxelVolume old = volume;
    const FallingRule rule{old, palette, tick};
    uint64_t moved = 0;
    const glm::ivec3 size = volume.size();
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x) {
                const glm::ivec3 p(x, y, z);
                const MaterialId m = old.at(p);
                if (m == kEmpty) {
                    const int k = rule.chosenSource(p);
                    if (k >= 0) volume.set(p, old.at(p - moveOffset(k)));
                } else if (palette.materials[m].falling) {
                    const int k = rule.wantedMove(p);
                    if (k >= 0 && rule.chosenSource(p + moveOffset(k)) == k) {
                        volume.set(p, kEmpty);
                        ++moved;
                    }
                }
            }
    return moved;
}

} // namespace voxel
