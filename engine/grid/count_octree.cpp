// Count octree layout and CPU build.
#include "grid/count_octree.h"

#include <algorithm>
#include <thread>

#include "core/error.h"
#include "core/log.h"

namespace voxel {

CountOctreeLayout::CountOctreeLayout(glm::ivec3 volumeSize, int leafSize) : volumeSize_(volumeSize)
{
    require(leafSize >= 1 && (leafSize & (leafSize - 1)) == 0, concat("octree leaf size must be a power of two, got ", leafSize));
    while ((1 << leafShift_) < leafSize) ++leafShift_;
    glm::ivec3 d = (volumeSize + leafSize - 1) / leafSize;
    for (;;) {
        offsets_.push_back(uint32_t(total_));
        dims_.push_back(d);
        total_ += size_t(d.x) * size_t(d.y) * size_t(d.z);
        if (d == glm::ivec3(1)) break;
        d = (d + 1) / 2;
    }
}

CountOctree::CountOctree(glm::ivec3 volumeSize, int leafSize) : layout_(volumeSize, leafSize), counts_(layout_.totalCells(), 0) {}

void CountOctree::build(const VoxelVolume& volume)
{
    require(volume.size() == layout_.volumeSize(), "octree build: volume size does not match the octree");
    std::fill(counts_.begin(), counts_.end(), 0u);
    const glm::ivec3 size = volume.size();
    const int shift = layout_.leafShift();
    const glm::ivec3 leafDims = layout_.levelDims(0);

    // Leaves in parallel by z-slab of leaves (each leaf is written by one thread), then levels above.
    unsigned threads = std::max(1u, std::min(std::thread::hardware_concurrency(), unsigned(leafDims.z)));
    auto countSlabs = [&](int zBegin, int zEnd) {
        const std::vector<MaterialId>& v = volume.data();
        for (int lz = zBegin; lz < zEnd; ++lz)
            for (int z = lz << shift; z < std::min(size.z, (lz + 1) << shift); ++z)
                for (int y = 0; y < size.y; ++y) {
                    size_t row = volume.index({0, y, z});
                    size_t leafRow = size_t(leafDims.x) * (size_t(y >> shift) + size_t(leafDims.y) * size_t(lz));
                    for (int x = 0; x < size.x; ++x)
                        if (v[row + size_t(x)] != kEmpty) counts_[leafRow + size_t(x >> shift)]++;
                }
    };
    std::vector<std::thread> pool;
    int per = (leafDims.z + int(threads) - 1) / int(threads);
    for (unsigned t = 0; t < threads; ++t) {
        int b = int(t) * per, e = std::min(leafDims.z, b + per);
        if (b < e) pool.emplace_back(countSlabs, b, e);
    }
    for (auto& th : pool) th.join();

    for (int level = 1; level < layout_.levelCount(); ++level) {
        glm::ivec3 child = layout_.levelDims(level - 1), parent = layout_.levelDims(level);
        uint32_t co = layout_.levelOffset(level - 1), po = layout_.levelOffset(level);
        for (int z = 0; z < child.z; ++z)
            for (int y = 0; y < child.y; ++y)
                for (int x = 0; x < child.x; ++x) {
                    uint32_t c = counts_[co + size_t(x) + size_t(child.x) * (size_t(y) + size_t(child.y) * size_t(z))];
                    counts_[po + size_t(x >> 1) + size_t(parent.x) * (size_t(y >> 1) + size_t(parent.y) * size_t(z >> 1))] += c;
                }
    }
}

void CountOctree::addVoxel(glm::ivec3 p, int delta)
{
    for (int level = 0; level < layout_.levelCount(); ++level) {
        uint32_t& c = counts_[layout_.cellIndexOfVoxel(level, p)];
        c = uint32_t(int64_t(c) + delta);
    }
}

int64_t firstCountMismatch(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b)
{
    if (a.size() != b.size()) return 0;
    for (size_t i = 0; i < a.size(); ++i)
        if (a[i] != b[i]) return int64_t(i);
    return -1;
}

} // namespace voxel
