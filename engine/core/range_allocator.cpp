// Best-fit offset allocator over a fixed pool; see range_allocator.h.
#include "core/range_allocator.h"

#include <limits>
#include <stdexcept>
#include <string>

namespace voxel {

namespace {

// How many too-small-for-sure candidates an aligned request inspects before taking the smallest
// block that fits whatever its offset; keeps aligned requests cheap when many blocks just miss.
constexpr int alignedScanLimit = 32;

std::optional<std::uint32_t> placeIn(std::uint32_t blockOffset, std::uint32_t blockSize, std::uint32_t size,
                                     std::uint32_t alignment)
{
    const std::uint64_t start = (std::uint64_t(blockOffset) + alignment - 1) / alignment * alignment;
    if (start + size > std::uint64_t(blockOffset) + blockSize) return std::nullopt;
    return std::uint32_t(start);
}

} // namespace

RangeAllocator::RangeAllocator(std::uint32_t capacity) : capacity_(capacity)
{
    reset();
}

void RangeAllocator::reset()
{
    freeByOffset_.clear();
    bySize_.clear();
    allocated_.clear();
    used_ = 0;
    if (capacity_ > 0) addFree(0, capacity_);
}

std::optional<Allocation> RangeAllocator::allocate(std::uint32_t size, std::uint32_t alignment)
{
    if (size == 0) throw std::invalid_argument("RangeAllocator::allocate: size must be at least 1");
    if (alignment == 0) throw std::invalid_argument("RangeAllocator::allocate: alignment must be at least 1");
    if (size > freeUnits()) return std::nullopt;

    // Any block of at least `sure` units fits, wherever it starts; smaller ones must be checked.
    const std::uint64_t sure = std::uint64_t(size) + alignment - 1;
    auto candidate = bySize_.lower_bound({size, 0});
    std::optional<std::uint32_t> start;
    int scanned = 0;
    for (; candidate != bySize_.end() && candidate->first < sure && scanned < alignedScanLimit; ++candidate, ++scanned)
        if ((start = placeIn(candidate->second, candidate->first, size, alignment))) break;
    if (!start && sure <= std::numeric_limits<std::uint32_t>::max()) {
        auto roomy = bySize_.lower_bound({std::uint32_t(sure), 0});
        if (roomy != bySize_.end()) {
            candidate = roomy;
            start = placeIn(candidate->second, candidate->first, size, alignment);
        }
    }
    // Only a nearly full pool gets here: finish the scan so a fitting block is never missed.
    for (; !start && candidate != bySize_.end() && candidate->first < sure; ++candidate)
        if ((start = placeIn(candidate->second, candidate->first, size, alignment))) break;
    if (!start) return std::nullopt;

    const std::uint32_t blockOffset = candidate->second;
    const std::uint32_t blockEnd = blockOffset + candidate->first;
    removeFree(freeByOffset_.find(blockOffset));
    if (*start > blockOffset) addFree(blockOffset, *start - blockOffset);
    if (*start + size < blockEnd) addFree(*start + size, blockEnd - (*start + size));
    allocated_.emplace(*start, size);
    used_ += size;
    return Allocation{*start, size};
}

void RangeAllocator::release(const Allocation& allocation)
{
    const auto found = allocated_.find(allocation.offset);
    if (found == allocated_.end() || found->second != allocation.size)
        throw std::logic_error("RangeAllocator::release: [" + std::to_string(allocation.offset) + ", +" +
                               std::to_string(allocation.size) + ") is not a live allocation");
    allocated_.erase(found);
    used_ -= allocation.size;

    std::uint32_t offset = allocation.offset;
    std::uint32_t size = allocation.size;
    const auto next = freeByOffset_.find(offset + size);
    if (next != freeByOffset_.end()) {
        size += next->second;
        removeFree(next);
    }
    auto prev = freeByOffset_.lower_bound(offset);
    if (prev != freeByOffset_.begin()) {
        --prev;
        if (prev->first + prev->second == offset) {
            offset = prev->first;
            size += prev->second;
            removeFree(prev);
        }
    }
    addFree(offset, size);
}

void RangeAllocator::addFree(std::uint32_t offset, std::uint32_t size)
{
    freeByOffset_.emplace(offset, size);
    bySize_.emplace(size, offset);
}

void RangeAllocator::removeFree(std::map<std::uint32_t, std::uint32_t>::iterator block)
{
    bySize_.erase({block->second, block->first});
    freeByOffset_.erase(block);
}

void RangeAllocator::validate() const
{
    auto fail = [](const std::string& what) { throw std::logic_error("RangeAllocator::validate: " + what); };
    if (bySize_.size() != freeByOffset_.size()) fail("size index and free list differ in length");

    std::uint64_t cursor = 0;
    std::uint64_t used = 0;
    bool previousFree = false;
    auto freeBlock = freeByOffset_.begin();
    auto allocation = allocated_.begin();
    while (freeBlock != freeByOffset_.end() || allocation != allocated_.end()) {
        const bool takeFree =
            allocation == allocated_.end() || (freeBlock != freeByOffset_.end() && freeBlock->first < allocation->first);
        const auto [offset, size] = takeFree ? *freeBlock : *allocation;
        const std::string where = "block at " + std::to_string(offset);
        if (size == 0) fail(where + " is empty");
        if (offset != cursor) fail(where + (offset > cursor ? " leaves a gap before it" : " overlaps the one before"));
        if (takeFree) {
            if (previousFree) fail(where + " touches another free block (not coalesced)");
            if (!bySize_.count({size, offset})) fail(where + " is missing from the size index");
            ++freeBlock;
        } else {
            used += size;
            ++allocation;
        }
        previousFree = takeFree;
        cursor += size;
    }
    if (cursor != capacity_) fail("blocks cover " + std::to_string(cursor) + " of " + std::to_string(capacity_) + " units");
    if (used != used_) fail("used counter is " + std::to_string(used_) + ", allocations sum to " + std::to_string(used));
}

} // namespace voxel
