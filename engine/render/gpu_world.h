// The world on the GPU: the voxel volume as r8ui 3D images (old/new for passes that move voxels;
// the renderer reads `current`), its count octree as one storage buffer, and the palette.
#pragma once
#include <array>
#include <memory>

#include "gpu/resources.h"
#include "voxel/count_octree.h"
#include "voxel/volume.h"
#include "voxel_types.h"

namespace voxel {

struct GpuWorldDesc {
    glm::ivec3 size{128};
    int leafSize = 8;
    bool doubleBuffered = true; // allocate the second (`new`) volume image
};

class GpuWorld {
public:
    GpuWorld(gpu::Context& context, const GpuWorldDesc& desc);

    const CountOctreeLayout& layout() const { return layout_; }
    glm::ivec3 size() const { return layout_.volumeSize(); }
    gpu::OctreeInfo octreeInfo() const;
    // The octree level rays start their traversal at (clamped to the top level).
    void setStartLevel(int level) { startLevel_ = level; }

    gpu::Image& current() { return volumes_[currentIndex_]; }
    gpu::Image& next() { return volumes_[1 - currentIndex_]; }
    bool doubleBuffered() const { return bool(volumes_[1]); }
    void swap() { currentIndex_ = 1 - currentIndex_; }
    gpu::Buffer& octreeCounts() { return counts_; }
    gpu::Buffer& palette() { return palette_; }

    // Uploads voxels into the current volume (and the next one when double buffered) and rebuilds the
    // octree on the GPU.
    void upload(const VoxelVolume& volume);
    void uploadPalette(const Palette& palette);
    // Zeroes the counts and recounts from the current volume (thesis 4.3), recorded into cmd.
    void recordOctreeBuild(VkCommandBuffer cmd);
    void buildOctree();

    VoxelVolume downloadVolume();
    std::vector<uint32_t> downloadCounts() const { return counts_.downloadAll<uint32_t>(); }

    // Device memory of the volumes and the octree, per voxel of the world.
    size_t deviceBytes() const;

    gpu::Context& context() { return context_; }

private:
    gpu::Context& context_;
    CountOctreeLayout layout_;
    std::array<gpu::Image, 2> volumes_;
    int currentIndex_ = 0;
    int startLevel_ = 3;
    gpu::Buffer counts_;
    gpu::Buffer palette_;
    gpu::Buffer infoBuffer_;
    gpu::ComputePipeline buildPipeline_;
    std::array<gpu::DescriptorSet, 2> buildSets_;
};

} // namespace voxel
