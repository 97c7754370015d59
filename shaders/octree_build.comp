// Full GPU build of the count octree (thesis 4.3) at load time: one workgroup per 8^3 block of
// voxels reduces its solid count in shared memory, then one invocation adds it to every level with
// atomics. Counts must be zeroed before the dispatch. Works for any leaf size >= 1 because the block's
// count is added to the level-l cell containing the block's origin only when the block lies inside
// one cell; smaller leaves (B < 8) fall back to per-voxel atomics for the levels finer than 8.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "voxel_types.h"

layout(local_size_x = OCTREE_BUILD_GROUP, local_size_y = OCTREE_BUILD_GROUP, local_size_z = OCTREE_BUILD_GROUP) in;

layout(set = 0, binding = 0, r8ui) uniform readonly uimage3D worldVolume;
layout(std430, set = 0, binding = 1) buffer OctreeCounts { uint octreeCounts[]; };
layout(std140, set = 0, binding = 2) uniform Info { OctreeInfo info; };

shared uint blockCount;

uint cellIndex(int level, ivec3 voxel)
{
    ivec4 L = info.levels[level];
    ivec3 c = voxel >> (info.leaf.x + level);
    return uint(L.w + c.x + L.x * (c.y + L.y * c.z));
}

void main()
{
    ivec3 voxel = ivec3(gl_GlobalInvocationID);
    bool inside = all(lessThan(voxel, info.volume.xyz));
    bool solid = inside && imageLoad(worldVolume, voxel).r != 0u;
    if (gl_LocalInvocationIndex == 0u) blockCount = 0u;
    barrier();
    int firstShared = 0; // levels whose cells contain the whole 8^3 block
    while (info.leaf.x + firstShared < 3) firstShared++;
    if (solid) {
        for (int level = 0; level < firstShared && level < info.volume.w; ++level)
            atomicAdd(octreeCounts[cellIndex(level, voxel)], 1u);
        atomicAdd(blockCount, 1u);
    }
    barrier();
    if (gl_LocalInvocationIndex == 0u && blockCount > 0u) {
        ivec3 origin = ivec3(gl_WorkGroupID) * OCTREE_BUILD_GROUP;
        for (int level = firstShared; level < info.volume.w; ++level)
            atomicAdd(octreeCounts[cellIndex(level, origin)], blockCount);
    }
}
