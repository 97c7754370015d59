// Start of a moving-voxel tick: turns the pending bricks (woken by edits and by the last tick) into
// this tick's schedule and a compacted brick list for the indirect dispatch. The schedule also holds
// every brick a voxel of a pending brick can move into (the bricks beside and below it), so all
// moves of pending voxels stay inside scheduled bricks.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "edit_types.h"

layout(local_size_x = FALLING_COMPACT_GROUP) in;

layout(std430, set = 0, binding = 0) readonly buffer Pending { uint pending[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Scheduled { uint scheduled[]; };
layout(std430, set = 0, binding = 2) writeonly buffer List { uint list[]; };
layout(std430, set = 0, binding = 3) buffer Args { uint args[]; };

layout(push_constant) uniform Push {
    ivec4 grid; // xyz: brick grid, w: brick count
} pc;

bool pendingAt(ivec3 b)
{
    if (any(lessThan(b, ivec3(0))) || any(greaterThanEqual(b, pc.grid.xyz))) return false;
    uint i = uint(b.x + pc.grid.x * (b.y + pc.grid.y * b.z));
    return ((pending[i >> 5] >> (i & 31u)) & 1u) != 0u;
}

void main()
{
    uint word = gl_GlobalInvocationID.x;
    uint count = uint(pc.grid.w);
    if (word >= (count + 31u) / 32u) return;
    uint bits = 0u;
    for (uint j = 0u; j < 32u; ++j) {
        uint i = word * 32u + j;
        if (i >= count) break;
        ivec3 b = ivec3(int(i % uint(pc.grid.x)), int((i / uint(pc.grid.x)) % uint(pc.grid.y)), int(i / uint(pc.grid.x * pc.grid.y)));
        bool wanted = false;
        for (int dy = 0; dy <= 1 && !wanted; ++dy)
            for (int dz = -1; dz <= 1 && !wanted; ++dz)
                for (int dx = -1; dx <= 1 && !wanted; ++dx) wanted = pendingAt(b + ivec3(dx, dy, dz));
        if (wanted) bits |= 1u << j;
    }
    scheduled[word] = bits;
    if (bits == 0u) return;
    uint n = uint(bitCount(bits));
    uint base = atomicAdd(args[FALLING_ARG_COUNT], n);
    atomicMax(args[FALLING_ARG_GROUPS], min(base + n, uint(FALLING_MAX_GROUPS)));
    atomicMax(args[FALLING_ARG_FINISH_GROUPS], min((base + n + EDIT_FINISH_GROUP - 1u) / EDIT_FINISH_GROUP, uint(FALLING_MAX_GROUPS)));
    for (uint j = 0u; j < 32u; ++j)
        if (((bits >> j) & 1u) != 0u) list[base++] = word * 32u + j;
}
