// The world on the GPU: the voxel volume as r8ui 3D images (old/new for passes that move voxels;
// the renderer reads `current`), its count octree as one storage buffer, the occupancy pyramid the
// raycaster traverses, and the palette.
#pragma once
#include <array>
#include <memory>

#include "core/serial.h"
#include "gpu/resources.h"
#include "grid/count_octree.h"
#include "grid/occupancy_pyramid.h"
#include "grid/volume.h"
#include "voxel_types.h"

namespace voxel {

struct GpuWorldDesc {
    glm::ivec3 size{128};
    int leafSize = 32; // the count octree's; the raycaster walks the occupancy pyramid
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
    void swap()
    {
        currentIndex_ = 1 - currentIndex_;
        markVoxelsChanged();
    }
    gpu::Buffer& octreeCounts() { return counts_; }
    const gpu::Buffer& octreeCounts() const { return counts_; }

    // Every pass that writes the voxels says so (uploads, edits and swaps do it here), so structures
    // derived from them, the occupancy pyramid and the renderer's beam pyramid, know to rebuild.
    void markVoxelsChanged() { ++version_; }
    uint64_t version() const { return version_; }

    // The occupancy pyramid of the current volume (voxel_types.h): rebuilt by
    // recordOccupancyUpdate when the voxels changed since its last build, a no-op otherwise.
    const OccupancyLayout& occupancyLayout() const { return occupancyLayout_; }
    gpu::OccupancyInfo occupancyInfo() const;
    gpu::Buffer& occupancyWords() { return occupancyWords_; }
    void recordOccupancyUpdate(VkCommandBuffer cmd);
    bool occupancyStale() const { return occupancyVersion_ != version_ || occupancyImage_ != currentIndex_; }
    std::vector<uint64_t> downloadOccupancy() const { return occupancyWords_.downloadAll<uint64_t>(); }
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

    // Device memory of the volumes, the octree and the occupancy pyramid.
    size_t deviceBytes() const;

    gpu::Context& context() { return context_; }
    // What renderers key their per-world sets by (core/serial.h).
    uint64_t serial() const { return serial_; }

private:
    gpu::Context& context_;
    uint64_t serial_ = nextSerial();
    CountOctreeLayout layout_;
    std::array<gpu::Image, 2> volumes_;
    int currentIndex_ = 0;
    int startLevel_ = 3;
    gpu::Buffer counts_;
    gpu::Buffer palette_;
    gpu::Buffer infoBuffer_;
    gpu::ComputePipeline buildPipeline_;
    std::array<gpu::DescriptorSet, 2> buildSets_;
    uint64_t version_ = 1;
    OccupancyLayout occupancyLayout_;
    gpu::Buffer occupancyWords_, occupancyInfo_;
    gpu::ComputePipeline occupancyPipeline_;
    std::array<gpu::DescriptorSet, 2> occupancySets_;
    uint64_t occupancyVersion_ = 0; // version_ the pyramid was built from; 0: never
    int occupancyImage_ = -1;       // and the image it was built from
};

} // namespace voxel
