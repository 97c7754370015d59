// Shared GPU helpers of the editing service.
#include "edit/gpu_edit_support.h"

#include <algorithm>

#include "core/error.h"
#include "core/log.h"
#include "edit_types.h"

namespace voxel::edit_gpu {

gpu::Buffer makeOctreeInfoBuffer(gpu::Context& context, const GpuWorld& world)
{
    gpu::OctreeInfo info = world.octreeInfo();
    gpu::Buffer buffer(context, {sizeof(info), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, gpu::MemoryUsage::HostVisible, "edit octree info"});
    buffer.upload(&info, sizeof(info));
    return buffer;
}

void hostReadBarrier(VkCommandBuffer cmd)
{
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0,
                         nullptr, 0, nullptr);
}

namespace {

// Grows `buffer` to a power of two of at least `bytes` (and 256) in the given memory; false if it
// already fits.
bool ensureBuffer(gpu::Context& context, gpu::Buffer& buffer, VkDeviceSize bytes, gpu::MemoryUsage memory, const char* name)
{
    bytes = std::max<VkDeviceSize>(bytes, 256);
    if (buffer && buffer.size() >= bytes) return false;
    VkDeviceSize size = buffer ? buffer.size() : 256;
    while (size < bytes) size *= 2;
    buffer = gpu::Buffer(context, {size, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                   memory, name});
    return true;
}

} // namespace

bool ensureHostBuffer(gpu::Context& context, gpu::Buffer& buffer, VkDeviceSize bytes, const char* name)
{
    return ensureBuffer(context, buffer, bytes, gpu::MemoryUsage::HostVisible, name);
}

bool ensureDeviceBuffer(gpu::Context& context, gpu::Buffer& buffer, VkDeviceSize bytes, const char* name)
{
    return ensureBuffer(context, buffer, bytes, gpu::MemoryUsage::DeviceLocal, name);
}

void requireEditFeatures(gpu::Context& context, const char* what)
{
    VkPhysicalDeviceFeatures features{};
    vkGetPhysicalDeviceFeatures(context.physicalDevice(), &features);
    require(features.shaderInt64 == VK_TRUE, concat(what, ": the device '", context.deviceName(), "' has no 64-bit shader integers (shaderInt64)"));
    VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
    VkPhysicalDeviceProperties2 properties{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    properties.pNext = &subgroup;
    vkGetPhysicalDeviceProperties2(context.physicalDevice(), &properties);
    require((subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) != 0 && (subgroup.supportedOperations & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT) != 0,
            concat(what, ": the device '", context.deviceName(), "' has no subgroup arithmetic in compute shaders"));
}

uint32_t loopedGroups(uint64_t count) { return uint32_t(std::min<uint64_t>(count, FALLING_MAX_GROUPS)); }

} // namespace voxel::edit_gpu
