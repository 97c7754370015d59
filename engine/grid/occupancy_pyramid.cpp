// Occupancy pyramid: level layout and the CPU build.
#include "grid/occupancy_pyramid.h"

#include "core/error.h"

namespace voxel {

OccupancyLayout::OccupancyLayout(glm::ivec3 volumeSize)
{
    require(volumeSize.x > 0 && volumeSize.y > 0 && volumeSize.z > 0, "occupancy pyramid: empty volume");
    for (int level = 0;; ++level) {
        require(level < kMaxLevels, "occupancy pyramid: volume too large");
        int edge = 1 << cellShift(level);
        glm::ivec3 cells = (volumeSize + edge - 1) / edge;
        glm::ivec3 words = (cells + 3) / 4;
        cellDims_.push_back(cells);
        wordDims_.push_back(words);
        firstWords_.push_back(uint32_t(total_));
        total_ += size_t(words.x) * size_t(words.y) * size_t(words.z);
        if (words == glm::ivec3(1)) break;
    }
}

std::vector<uint64_t> buildOccupancyPyramid(const VoxelVolume& volume)
{
    OccupancyLayout layout(volume.size());
    std::vector<uint64_t> words(layout.totalWords(), 0);
    glm::ivec3 size = volume.size();
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x)
                if (volume.at({x, y, z}) != kEmpty) {
                    glm::ivec3 cell = glm::ivec3(x, y, z) >> OccupancyLayout::cellShift(0);
                    words[layout.wordIndex(0, cell)] |= uint64_t(1) << OccupancyLayout::bitIndex(cell);
                }
    for (int level = 1; level < layout.levelCount(); ++level) {
        glm::ivec3 cells = layout.cellDims(level);
        // Cell c of this level is word c of the level below.
        for (int z = 0; z < cells.z; ++z)
            for (int y = 0; y < cells.y; ++y)
                for (int x = 0; x < cells.x; ++x) {
                    glm::ivec3 c(x, y, z);
                    if (words[layout.groupWordIndex(level - 1, c)] != 0) words[layout.wordIndex(level, c)] |= uint64_t(1) << OccupancyLayout::bitIndex(c);
                }
    }
    return words;
}

} // namespace voxel
