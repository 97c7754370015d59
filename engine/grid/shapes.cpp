// Entity shape volumes.
#include "grid/shapes.h"

#include <cmath>

#include "core/error.h"
#include "core/log.h"

namespace voxel {

VoxelVolume makeBoxVolume(glm::ivec3 size, MaterialId material)
{
    checkVolumeSize(size, "box shape");
    return VoxelVolume(size, material);
}

VoxelVolume makeSphereVolume(float radius, MaterialId material)
{
    require(radius > 0.0f && radius <= 512.0f, concat("sphere shape: radius ", radius, " outside (0, 512]"));
    int edge = std::max(1, int(std::ceil(2.0 * double(radius))));
    VoxelVolume v({edge, edge, edge});
    double c = edge * 0.5, r2 = double(radius) * double(radius);
    for (int z = 0; z < edge; ++z)
        for (int y = 0; y < edge; ++y)
            for (int x = 0; x < edge; ++x) {
                double dx = x + 0.5 - c, dy = y + 0.5 - c, dz = z + 0.5 - c;
                if (dx * dx + dy * dy + dz * dz <= r2) v.set({x, y, z}, material);
            }
    return v;
}

} // namespace voxel
