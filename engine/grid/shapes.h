// Voxel volumes of the scene file's entity shapes. A shape's volume is its own AABB: voxel (i,j,k)
// occupies [i,i+1)x[j,j+1)x[k,k+1) in local space, and the entity's position is the box centre.
#pragma once
#include "grid/volume.h"

namespace voxel {

// A box of size voxels, all solid.
VoxelVolume makeBoxVolume(glm::ivec3 size, MaterialId material);

// A ball of the given radius: a cube of edge ceil(2 * radius) whose voxels with centres within
// `radius` of the cube's centre are solid.
VoxelVolume makeSphereVolume(float radius, MaterialId material);

} // namespace voxel
