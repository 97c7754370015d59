// Process-unique serial numbers for objects that other objects key caches by: an object made after
// another is destroyed may take its address, never its serial.
#pragma once
#include <atomic>
#include <cstdint>

namespace voxel {

inline uint64_t nextSerial()
{
    static std::atomic<uint64_t> next{1};
    return next.fetch_add(1, std::memory_order_relaxed);
}

} // namespace voxel
