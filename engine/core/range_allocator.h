// Offset allocator for a fixed-size GPU pool (the entity voxel atlas, counted in bricks or any other
// unit): best-fit placement over free blocks kept by size, with free neighbours merged on release.
// Best fit keeps fragmentation low under random churn (see tests/range_allocator_test.cpp for the
// bound we hold it to); every operation is O(log n) in the number of blocks. Holds no GPU memory.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <utility>

namespace voxel {

struct Allocation {
    std::uint32_t offset = 0; // first unit
    std::uint32_t size = 0;   // units, as requested
    friend bool operator==(const Allocation&, const Allocation&) = default;
};

class RangeAllocator {
public:
    explicit RangeAllocator(std::uint32_t capacity);

    // The lowest-waste free range of `size` units starting at a multiple of `alignment` (any value
    // >= 1, not only powers of two); nullopt when no such range exists. Throws std::invalid_argument
    // for size 0 or alignment 0.
    std::optional<Allocation> allocate(std::uint32_t size, std::uint32_t alignment = 1);
    // Returns a range from allocate(); throws std::logic_error for anything else (double release,
    // a different size), leaving the allocator unchanged.
    void release(const Allocation& allocation);
    // Forgets every allocation: one free block of the whole capacity.
    void reset();

    std::uint32_t capacity() const { return capacity_; }
    std::uint32_t usedUnits() const { return used_; }
    std::uint32_t freeUnits() const { return capacity_ - used_; }
    std::uint32_t largestFreeBlock() const { return bySize_.empty() ? 0 : bySize_.rbegin()->first; }
    std::size_t freeBlockCount() const { return freeByOffset_.size(); }
    std::size_t allocationCount() const { return allocated_.size(); }

    // Debug check of every invariant: free blocks and allocations tile [0, capacity) exactly, no two
    // free blocks touch, the size index mirrors the free list, the counters agree. Throws
    // std::logic_error naming the first violation.
    void validate() const;

private:
    void addFree(std::uint32_t offset, std::uint32_t size);
    void removeFree(std::map<std::uint32_t, std::uint32_t>::iterator block);

    std::uint32_t capacity_;
    std::uint32_t used_ = 0;
    std::map<std::uint32_t, std::uint32_t> freeByOffset_;     // offset -> size
    std::set<std::pair<std::uint32_t, std::uint32_t>> bySize_; // (size, offset): best fit, then lowest
    std::map<std::uint32_t, std::uint32_t> allocated_;        // offset -> size
};

} // namespace voxel
