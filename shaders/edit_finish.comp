// Second half of the edit pass: one invocation per brick of the batch adds the brick's net solid
// change (summed by edit_apply.comp) to every octree level whose cells hold the whole brick, wakes
// the moving-voxel pass in the 27 bricks around a changed brick, and adds up the batch's counters.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "voxel_types.h"
#include "edit_types.h"

layout(local_size_x = EDIT_FINISH_GROUP) in;

layout(std430, set = 0, binding = 0) readonly buffer Bricks { uvec4 bricks[]; };
layout(std430, set = 0, binding = 1) readonly buffer BrickSums { uvec4 brickSums[]; };
layout(std430, set = 0, binding = 2) buffer OctreeCounts { uint octreeCounts[]; };
layout(std140, set = 0, binding = 3) uniform Info { OctreeInfo info; };
layout(std430, set = 0, binding = 4) buffer Activity { uint activity[]; };
layout(std430, set = 0, binding = 5) buffer Stats { uint stats[]; };

layout(push_constant) uniform Push {
    ivec4 grid;  // xyz: brick grid of the world, w: EDIT_FLAG_*
    uvec4 batch; // x: brick records
} pc;

uint cellIndex(int level, ivec3 voxel)
{
    ivec4 L = info.levels[level];
    ivec3 c = voxel >> (info.leaf.x + level);
    return uint(L.w + c.x + L.x * (c.y + L.y * c.z));
}

void main()
{
    const uint stride = gl_NumWorkGroups.x * EDIT_FINISH_GROUP;
    for (uint base = gl_WorkGroupID.x * EDIT_FINISH_GROUP; base < pc.batch.x; base += stride) {
        uint b = base + gl_LocalInvocationID.x;
        uvec4 sums = b < pc.batch.x ? brickSums[b] : uvec4(0u);
        if (sums.y != 0u) {
            ivec3 brick = ivec3(bricks[b].xyz);
            int delta = int(sums.x);
            if (delta != 0)
                for (int level = max(0, EDIT_BRICK_SHIFT - info.leaf.x); level < info.volume.w; ++level)
                    atomicAdd(octreeCounts[cellIndex(level, brick * EDIT_BRICK)], uint(delta));
            if ((pc.grid.w & EDIT_FLAG_MARK_ACTIVE) != 0)
                for (int n = 0; n < 27; ++n) {
                    ivec3 neighbour = brick + ivec3(n % 3, (n / 3) % 3, n / 9) - 1;
                    if (any(lessThan(neighbour, ivec3(0))) || any(greaterThanEqual(neighbour, pc.grid.xyz))) continue;
                    uint index = uint(neighbour.x + pc.grid.x * (neighbour.y + pc.grid.y * neighbour.z));
                    atomicOr(activity[index >> 5], 1u << (index & 31u));
                }
        }
        uint changed = subgroupAdd(sums.y), filled = subgroupAdd(sums.z), emptied = subgroupAdd(sums.w);
        if (subgroupElect() && changed != 0u) {
            atomicAdd(stats[EDIT_STAT_CHANGED], changed);
            atomicAdd(stats[EDIT_STAT_FILLED], filled);
            atomicAdd(stats[EDIT_STAT_EMPTIED], emptied);
        }
    }
}
