// One tick of the moving-voxel pass over the scheduled bricks (the compacted list of
// falling_compact.comp): reads `old` and writes every voxel of the brick into `new` (the host swaps
// the two afterwards). Octree levels finer than the brick follow per voxel; each subgroup adds its
// net change and its counts into the brick's slot, and falling_finish.comp then updates the coarser
// levels once per brick and schedules the neighbours of changed bricks. No workgroup barrier (see
// edit_apply.comp).
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "voxel_types.h"
#include "edit_types.h"

layout(local_size_x = EDIT_BRICK, local_size_y = EDIT_BRICK, local_size_z = EDIT_BRICK) in;

layout(set = 0, binding = 0, r8ui) uniform readonly uimage3D oldVolume;
layout(set = 0, binding = 1, r8ui) uniform writeonly uimage3D newVolume;
layout(std430, set = 0, binding = 2) buffer OctreeCounts { uint octreeCounts[]; };
layout(std140, set = 0, binding = 3) uniform Info { OctreeInfo info; };
layout(std430, set = 0, binding = 4) readonly buffer Scheduled { uint scheduled[]; };
layout(std430, set = 0, binding = 5) buffer Pending { uint pending[]; };
layout(std430, set = 0, binding = 6) readonly buffer List { uint list[]; };
layout(std430, set = 0, binding = 7) readonly buffer Args { uint args[]; };
layout(std430, set = 0, binding = 8) buffer Stats { uint stats[]; };
// Per list slot: x net solid change (int), y changed voxels | moved voxels << 16 (each <= 512).
layout(std430, set = 0, binding = 9) buffer SlotSums { uvec2 slotSums[]; };

layout(push_constant) uniform Push {
    uvec4 falling[2]; // bit m: material m falls
    ivec4 grid;       // xyz: brick grid
    uvec4 params;     // x: tick number
} pc;

uint brickIndex(ivec3 b) { return uint(b.x + pc.grid.x * (b.y + pc.grid.y * b.z)); }
bool brickScheduled(ivec3 b)
{
    uint i = brickIndex(b);
    return ((scheduled[i >> 5] >> (i & 31u)) & 1u) != 0u;
}
void wake(ivec3 b)
{
    uint i = brickIndex(b);
    atomicOr(pending[i >> 5], 1u << (i & 31u));
}

#include "falling_rules.glsl"

uint cellIndex(int level, ivec3 voxel)
{
    ivec4 L = info.levels[level];
    ivec3 c = voxel >> (info.leaf.x + level);
    return uint(L.w + c.x + L.x * (c.y + L.y * c.z));
}

void main()
{
    const uint tick = pc.params.x;
    const uint count = args[FALLING_ARG_COUNT];
    for (uint slot = gl_WorkGroupID.x; slot < count; slot += gl_NumWorkGroups.x) {
        uint index = list[slot];
        ivec3 brick = ivec3(int(index % uint(pc.grid.x)), int((index / uint(pc.grid.x)) % uint(pc.grid.y)), int(index / uint(pc.grid.x * pc.grid.y)));
        ivec3 p = brick * EDIT_BRICK + ivec3(gl_LocalInvocationID);
        uint before = 0u, after = 0u;
        bool moved = false;
        if (insideVolume(p)) {
            before = imageLoad(oldVolume, p).r;
            after = before;
            bool deferred = false;
            if (before == 0u) {
                int k = chosenSource(p, tick, deferred);
                if (k >= 0) after = imageLoad(oldVolume, p - moveOffset(k)).r;
                if (deferred) wake(brick);
            } else if (fallingMaterial(before)) {
                int k = wantedMove(p, tick);
                if (k >= 0) {
                    ivec3 t = p + moveOffset(k);
                    if (!brickScheduled(t >> EDIT_BRICK_SHIFT)) {
                        deferred = true;
                        wake(brick);
                        wake(t >> EDIT_BRICK_SHIFT);
                    } else {
                        bool ignored;
                        if (chosenSource(t, tick, ignored) == k) {
                            after = 0u;
                            moved = true;
                        }
                    }
                }
            }
            if (deferred) atomicAdd(stats[FALLING_STAT_BLOCKED], 1u);
            imageStore(newVolume, p, uvec4(after));
        }
        int delta = int(after != 0u) - int(before != 0u);
        int firstCoarse = max(0, EDIT_BRICK_SHIFT - info.leaf.x);
        if (delta != 0)
            for (int level = 0; level < firstCoarse && level < info.volume.w; ++level)
                atomicAdd(octreeCounts[cellIndex(level, p)], uint(delta));

        int sumDelta = subgroupAdd(delta);
        uint sumChanged = subgroupAdd(after != before ? 1u : 0u);
        uint sumMoved = subgroupAdd(moved ? 1u : 0u);
        if (subgroupElect() && sumChanged != 0u) {
            if (sumDelta != 0) atomicAdd(slotSums[slot].x, uint(sumDelta));
            atomicAdd(slotSums[slot].y, sumChanged | (sumMoved << 16));
        }
    }
}
