// GpuWorld: allocation, uploads and the GPU octree build.
#include "world/gpu_world.h"

#include <algorithm>

#include "core/error.h"
#include "core/log.h"
#include "shaders/occupancy_build_comp.h"
#include "shaders/octree_build_comp.h"

namespace voxel {

GpuWorld::GpuWorld(gpu::Context& context, const GpuWorldDesc& desc)
    : context_(context), layout_(desc.size, desc.leafSize), occupancyLayout_(desc.size)
{
    checkVolumeSize(desc.size, "world");
    uint32_t limit = context.properties().limits.maxImageDimension3D;
    require(uint32_t(desc.size.x) <= limit && uint32_t(desc.size.y) <= limit && uint32_t(desc.size.z) <= limit,
            concat("world: size ", desc.size.x, "x", desc.size.y, "x", desc.size.z, " exceeds the device's 3D image limit of ", limit));
    require(layout_.levelCount() <= VOXEL_MAX_LEVELS, "world: too many octree levels for this leaf size");
    gpu::ImageDesc imageDesc;
    imageDesc.type = VK_IMAGE_TYPE_3D;
    imageDesc.format = VK_FORMAT_R8_UINT;
    imageDesc.extent = {uint32_t(desc.size.x), uint32_t(desc.size.y), uint32_t(desc.size.z)};
    imageDesc.name = "world volume";
    imageDesc.usage |= VK_IMAGE_USAGE_SAMPLED_BIT; // the raycaster reads through the texture path
    volumes_[0] = gpu::Image(context, imageDesc);
    if (desc.doubleBuffered) volumes_[1] = gpu::Image(context, imageDesc);
    counts_ = gpu::Buffer(context, {layout_.totalCells() * sizeof(uint32_t)});
    palette_ = gpu::Buffer(context, {256 * sizeof(glm::vec4)});
    gpu::OctreeInfo info = octreeInfo();
    infoBuffer_ = gpu::Buffer(context, {sizeof(info), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, gpu::MemoryUsage::HostVisible, "octree info"});
    infoBuffer_.upload(&info, sizeof(info));

    buildPipeline_ = gpu::ComputePipeline(context, {spirv_octree_build,
                                                    {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER},
                                                    0, "octree build"});
    for (int i = 0; i < 2; ++i) {
        if (!volumes_[size_t(i)]) continue;
        buildSets_[size_t(i)] = gpu::DescriptorSet(context, buildPipeline_);
        buildSets_[size_t(i)].bind(0, volumes_[size_t(i)]).bind(1, counts_).bind(2, infoBuffer_);
    }

    occupancyWords_ = gpu::Buffer(context, {occupancyLayout_.totalWords() * sizeof(uint64_t)});
    gpu::OccupancyInfo occupancy = occupancyInfo();
    occupancyInfo_ = gpu::Buffer(context, {sizeof(occupancy), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, gpu::MemoryUsage::HostVisible, "occupancy info"});
    occupancyInfo_.upload(&occupancy, sizeof(occupancy));
    occupancyPipeline_ = gpu::ComputePipeline(context, {spirv_occupancy_build,
                                                        {VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                                                        sizeof(int32_t), "occupancy build"});
    for (int i = 0; i < 2; ++i) {
        if (!volumes_[size_t(i)]) continue;
        occupancySets_[size_t(i)] = gpu::DescriptorSet(context, occupancyPipeline_);
        occupancySets_[size_t(i)].bind(0, volumes_[size_t(i)]).bind(1, occupancyInfo_).bind(2, occupancyWords_);
    }
}

gpu::OccupancyInfo GpuWorld::occupancyInfo() const
{
    gpu::OccupancyInfo info{};
    const OccupancyLayout& L = occupancyLayout_;
    for (int k = 0; k < L.levelCount(); ++k) info.levels[k] = glm::ivec4(L.wordDims(k), int(L.firstWord(k)));
    // Rays start one level below the top: its one word is tested by every ray, and the climb rule
    // gets back there in open space anyway.
    info.counts = glm::ivec4(L.levelCount(), int(L.totalWords()), std::max(0, L.levelCount() - 2), 0);
    return info;
}

void GpuWorld::recordOccupancyUpdate(VkCommandBuffer cmd)
{
    if (!occupancyStale()) return;
    occupancyVersion_ = version_;
    occupancyImage_ = currentIndex_;
    gpu::computeBarrier(cmd);
    occupancyPipeline_.bind(cmd, occupancySets_[size_t(currentIndex_)].handle());
    for (int level = 0; level < occupancyLayout_.levelCount(); ++level) {
        occupancyPipeline_.pushConstants(cmd, &level, sizeof(level));
        if (level == 0) {
            glm::ivec3 groups = occupancyLayout_.wordDims(0);
            vkCmdDispatch(cmd, uint32_t(groups.x), uint32_t(groups.y), uint32_t(groups.z));
        } else {
            glm::ivec3 w = occupancyLayout_.wordDims(level);
            uint32_t words = uint32_t(w.x * w.y * w.z);
            vkCmdDispatch(cmd, (words + OCCUPANCY_BUILD_GROUP - 1) / OCCUPANCY_BUILD_GROUP, 1, 1);
        }
        gpu::computeBarrier(cmd);
    }
}

gpu::OctreeInfo GpuWorld::octreeInfo() const
{
    gpu::OctreeInfo info{};
    info.volume = glm::ivec4(layout_.volumeSize(), layout_.levelCount());
    info.leaf = glm::ivec4(layout_.leafShift(), int(layout_.totalCells()), startLevel_, 0);
    for (int l = 0; l < layout_.levelCount(); ++l) info.levels[l] = glm::ivec4(layout_.levelDims(l), int(layout_.levelOffset(l)));
    return info;
}

void GpuWorld::upload(const VoxelVolume& volume)
{
    require(volume.size() == size(), "world upload: volume size does not match the GPU world");
    for (auto& image : volumes_)
        if (image) image.upload(volume.data().data(), volume.data().size());
    markVoxelsChanged();
    buildOctree();
}

void GpuWorld::uploadPalette(const Palette& palette)
{
    std::array<glm::vec4, 256> packed;
    for (size_t i = 0; i < 256; ++i) packed[i] = glm::vec4(palette.materials[i].color, palette.materials[i].reflect);
    palette_.upload(packed.data(), sizeof(packed));
}

void GpuWorld::recordOctreeBuild(VkCommandBuffer cmd)
{
    vkCmdFillBuffer(cmd, counts_.handle(), 0, VK_WHOLE_SIZE, 0);
    gpu::computeBarrier(cmd);
    buildPipeline_.bind(cmd, buildSets_[size_t(currentIndex_)].handle());
    glm::ivec3 groups = (size() + OCTREE_BUILD_GROUP - 1) / OCTREE_BUILD_GROUP;
    vkCmdDispatch(cmd, uint32_t(groups.x), uint32_t(groups.y), uint32_t(groups.z));
    gpu::computeBarrier(cmd);
}

void GpuWorld::buildOctree()
{
    context_.submitAndWait([&](VkCommandBuffer cmd) { recordOctreeBuild(cmd); });
}

VoxelVolume GpuWorld::downloadVolume()
{
    VoxelVolume volume(size());
    current().download(volume.data().data(), volume.data().size());
    return volume;
}

size_t GpuWorld::deviceBytes() const
{
    size_t bytes = counts_.size() + occupancyWords_.size();
    for (auto& image : volumes_)
        if (image) bytes += image.memorySize();
    return bytes;
}

} // namespace voxel
