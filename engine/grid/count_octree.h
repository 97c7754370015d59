// The count octree: every node holds the number of solid voxels below it, so an edit that fills or
// empties one voxel adds +1/-1 along its path and the structure stays exact without a rebuild.
// It is a dense pyramid (no pointers): level 0 has cells of edge leafSize, each level above halves
// the resolution until one cell covers the volume. The same flat uint32 layout lives on the GPU; see
// shaders/shared/voxel_types.h for the drawing.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "grid/volume.h"

namespace voxel {

class CountOctreeLayout {
public:
    CountOctreeLayout() = default;
    // leafSize: power of two >= 1. Throws Error otherwise.
    CountOctreeLayout(glm::ivec3 volumeSize, int leafSize);

    glm::ivec3 volumeSize() const { return volumeSize_; }
    int leafSize() const { return 1 << leafShift_; }
    int leafShift() const { return leafShift_; }
    int levelCount() const { return int(dims_.size()); }
    glm::ivec3 levelDims(int level) const { return dims_[size_t(level)]; }
    uint32_t levelOffset(int level) const { return offsets_[size_t(level)]; }
    int cellShift(int level) const { return leafShift_ + level; }
    size_t totalCells() const { return total_; }

    // Index in the flat counts array of the level-`level` cell containing voxel p.
    size_t cellIndexOfVoxel(int level, glm::ivec3 p) const
    {
        glm::ivec3 c = p >> cellShift(level);
        glm::ivec3 d = dims_[size_t(level)];
        return offsets_[size_t(level)] + size_t(c.x) + size_t(d.x) * (size_t(c.y) + size_t(d.y) * size_t(c.z));
    }

private:
    glm::ivec3 volumeSize_{0};
    int leafShift_ = 0;
    std::vector<glm::ivec3> dims_;
    std::vector<uint32_t> offsets_;
    size_t total_ = 0;
};

class CountOctree {
public:
    CountOctree() = default;
    CountOctree(glm::ivec3 volumeSize, int leafSize);

    // Recounts everything from the voxels (the load-time build), multi-threaded.
    void build(const VoxelVolume& volume);
    // Adds delta (+1 filled, -1 emptied) to every node on voxel p's path.
    void addVoxel(glm::ivec3 p, int delta);

    const CountOctreeLayout& layout() const { return layout_; }
    uint32_t count(int level, glm::ivec3 voxelInCell) const { return counts_[layout_.cellIndexOfVoxel(level, voxelInCell)]; }
    uint32_t rootCount() const { return counts_.back(); }
    const std::vector<uint32_t>& counts() const { return counts_; }
    std::vector<uint32_t>& counts() { return counts_; }

    // Bytes the counts take, and that per voxel of the volume.
    size_t memoryBytes() const { return counts_.size() * sizeof(uint32_t); }

private:
    CountOctreeLayout layout_;
    std::vector<uint32_t> counts_;
};

// Index of the first node whose count differs between the two arrays, or -1 if they agree.
int64_t firstCountMismatch(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b);

} // namespace voxel
