// Small pieces the editing service's GPU passes share: the octree description as a uniform buffer,
// a barrier for host readback, growable host-visible buffers, and the device features the edit
// shaders rely on.
#pragma once
#include "gpu/resources.h"
#include "world/gpu_world.h"

namespace voxel::edit_gpu {

// A uniform buffer holding world.octreeInfo().
gpu::Buffer makeOctreeInfoBuffer(gpu::Context& context, const GpuWorld& world);

// Compute/transfer writes -> host reads of mapped buffers after the fence.
void hostReadBarrier(VkCommandBuffer cmd);

// Makes `buffer` a host-visible storage buffer of at least `bytes` (growing by doubling); returns
// true when it was reallocated (descriptor sets naming it must be rebuilt).
bool ensureHostBuffer(gpu::Context& context, gpu::Buffer& buffer, VkDeviceSize bytes, const char* name);

// The same for a device-local storage buffer (transfer source and destination too).
bool ensureDeviceBuffer(gpu::Context& context, gpu::Buffer& buffer, VkDeviceSize bytes, const char* name);

// Throws Error naming `what` unless the device offers 64-bit integers in shaders (enabled by the
// context when supported) and subgroup arithmetic in compute shaders.
void requireEditFeatures(gpu::Context& context, const char* what);

// Groups for a 1D dispatch of `count` workgroups whose shader loops past the guaranteed limit.
uint32_t loopedGroups(uint64_t count);

} // namespace voxel::edit_gpu
