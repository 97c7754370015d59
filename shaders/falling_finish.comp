// Second half of a moving-voxel tick: one invocation per scheduled brick adds the brick's net
// solid change (summed by falling_tick.comp) to every octree level whose cells hold the whole brick,
// schedules the 27 bricks around a brick that changed for the next tick (a changed brick runs once
// more so old and new agree there again), clears the brick's sums and adds up the tick's counters.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "voxel_types.h"
#include "edit_types.h"

layout(local_size_x = EDIT_FINISH_GROUP) in;

layout(std430, set = 0, binding = 0) readonly buffer List { uint list[]; };
layout(std430, set = 0, binding = 1) readonly buffer Args { uint args[]; };
layout(std430, set = 0, binding = 2) buffer SlotSums { uvec2 slotSums[]; };
layout(std430, set = 0, binding = 3) buffer OctreeCounts { uint octreeCounts[]; };
layout(std140, set = 0, binding = 4) uniform Info { OctreeInfo info; };
layout(std430, set = 0, binding = 5) buffer Pending { uint pending[]; };
layout(std430, set = 0, binding = 6) buffer Stats { uint stats[]; };

layout(push_constant) uniform Push {
    ivec4 grid; // xyz: brick grid
} pc;

uint cellIndex(int level, ivec3 voxel)
{
    ivec4 L = info.levels[level];
    ivec3 c = voxel >> (info.leaf.x + level);
    return uint(L.w + c.x + L.x * (c.y + L.y * c.z));
}

void main()
{
    const uint count = args[FALLING_ARG_COUNT];
    const uint stride = gl_NumWorkGroups.x * EDIT_FINISH_GROUP;
    for (uint base = gl_WorkGroupID.x * EDIT_FINISH_GROUP; base < count; base += stride) {
        uint slot = base + gl_LocalInvocationID.x;
        uvec2 sums = uvec2(0u);
        if (slot < count) {
            sums = slotSums[slot];
            slotSums[slot] = uvec2(0u);
        }
        uint changed = sums.y & 0xffffu;
        if (changed != 0u) {
            uint index = list[slot];
            ivec3 brick = ivec3(int(index % uint(pc.grid.x)), int((index / uint(pc.grid.x)) % uint(pc.grid.y)), int(index / uint(pc.grid.x * pc.grid.y)));
            int delta = int(sums.x);
            if (delta != 0)
                for (int level = max(0, EDIT_BRICK_SHIFT - info.leaf.x); level < info.volume.w; ++level)
                    atomicAdd(octreeCounts[cellIndex(level, brick * EDIT_BRICK)], uint(delta));
            for (int n = 0; n < 27; ++n) {
                ivec3 neighbour = brick + ivec3(n % 3, (n / 3) % 3, n / 9) - 1;
                if (any(lessThan(neighbour, ivec3(0))) || any(greaterThanEqual(neighbour, pc.grid.xyz))) continue;
                uint i = uint(neighbour.x + pc.grid.x * (neighbour.y + pc.grid.y * neighbour.z));
                atomicOr(pending[i >> 5], 1u << (i & 31u));
            }
        }
        uint moved = subgroupAdd(sums.y >> 16);
        uint changedBricks = subgroupAdd(changed != 0u ? 1u : 0u);
        if (subgroupElect() && changedBricks != 0u) {
            atomicAdd(stats[FALLING_STAT_MOVED], moved);
            atomicAdd(stats[FALLING_STAT_CHANGED_BRICKS], changedBricks);
        }
    }
}
