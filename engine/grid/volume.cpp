// VoxelVolume storage and size checks.
#include "grid/volume.h"

#include <algorithm>

#include "core/error.h"
#include "core/log.h"

namespace voxel {

void checkVolumeSize(glm::ivec3 size, const char* what)
{
    require(size.x > 0 && size.y > 0 && size.z > 0,
            concat(what, ": volume size must be positive, got ", size.x, "x", size.y, "x", size.z));
    require(size.x <= kMaxVolumeEdge && size.y <= kMaxVolumeEdge && size.z <= kMaxVolumeEdge,
            concat(what, ": volume edge larger than ", kMaxVolumeEdge));
    require(uint64_t(size.x) * uint64_t(size.y) * uint64_t(size.z) <= kMaxVolumeVoxels,
            concat(what, ": volume of ", size.x, "x", size.y, "x", size.z, " voxels exceeds the limit of ",
                   kMaxVolumeVoxels, " voxels"));
}

VoxelVolume::VoxelVolume(glm::ivec3 size, MaterialId fill) : size_(size)
{
    checkVolumeSize(size, "volume");
    voxels_.assign(voxelCount(), fill);
}

uint64_t VoxelVolume::solidCount() const
{
    return uint64_t(voxels_.size()) - uint64_t(std::count(voxels_.begin(), voxels_.end(), kEmpty));
}

} // namespace voxel
