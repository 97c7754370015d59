// The occupancy pyramid: the world's 64-tree of bits (one 64-bit mask per 4x4x4 cells, levels of 4^3,
// 16^3, 64^3 ... voxels) that the raycaster traverses. It holds less than the count octree (a bit, not
// a count) but one level finer and two octree levels per step; the GPU copy is rebuilt from the voxels
// whenever they change, and this CPU build is the reference it is tested against. The memory layout is
// drawn in shaders/shared/voxel_types.h.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "grid/volume.h"

namespace voxel {

class OccupancyLayout {
public:
    static constexpr int kMaxLevels = 8;

    OccupancyLayout() = default;
    explicit OccupancyLayout(glm::ivec3 volumeSize);

    int levelCount() const { return int(wordDims_.size()); }
    static int cellShift(int level) { return 2 + 2 * level; }
    glm::ivec3 cellDims(int level) const { return cellDims_[size_t(level)]; }
    glm::ivec3 wordDims(int level) const { return wordDims_[size_t(level)]; }
    uint32_t firstWord(int level) const { return firstWords_[size_t(level)]; }
    size_t totalWords() const { return total_; }

    // Index of the word of `group` (a cell of level + 1) at `level`, and of the word holding `cell`.
    size_t groupWordIndex(int level, glm::ivec3 group) const
    {
        glm::ivec3 d = wordDims_[size_t(level)];
        return firstWords_[size_t(level)] + size_t(group.x) + size_t(d.x) * (size_t(group.y) + size_t(d.y) * size_t(group.z));
    }
    size_t wordIndex(int level, glm::ivec3 cell) const { return groupWordIndex(level, cell >> 2); }
    static int bitIndex(glm::ivec3 cell) { return (cell.x & 3) + 4 * (cell.y & 3) + 16 * (cell.z & 3); }

private:
    std::vector<glm::ivec3> cellDims_, wordDims_;
    std::vector<uint32_t> firstWords_;
    size_t total_ = 0;
};

// Every word of the pyramid of `volume`, bit 0 of a word in its lowest bit.
std::vector<uint64_t> buildOccupancyPyramid(const VoxelVolume& volume);

} // namespace voxel
