// Applies a batch of edits (and region uploads) on the GPU: one workgroup per 8^3 brick touched by
// the batch; each voxel folds every edit of its brick in order over its old material, so a batch of
// overlapping edits gives exactly the sequential CPU result while every voxel is read and written
// once. Voxels that change between empty and solid add +1/-1 to the octree levels finer than the
// brick directly; for the coarser levels each subgroup adds its sum into the brick's record, and
// edit_finish.comp adds each brick's total once per level. Both volume images (old and new) are
// written so they stay equal outside moving regions. No workgroup barrier: software rasterisers
// (lavapipe) run barrier-free shaders without per-invocation coroutine stacks.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "voxel_types.h"
#include "edit_types.h"

layout(local_size_x = EDIT_BRICK, local_size_y = EDIT_BRICK, local_size_z = EDIT_BRICK) in;

layout(set = 0, binding = 0, r8ui) uniform uimage3D currentVolume;
layout(set = 0, binding = 1, r8ui) uniform writeonly uimage3D nextVolume;
layout(std430, set = 0, binding = 2) buffer OctreeCounts { uint octreeCounts[]; };
layout(std140, set = 0, binding = 3) uniform Info { OctreeInfo info; };
layout(std430, set = 0, binding = 4) readonly buffer Edits { GpuEdit edits[]; };
// xyz: brick coordinate, w: first entry in editIndices; one sentinel record follows the last brick.
layout(std430, set = 0, binding = 5) readonly buffer Bricks { uvec4 bricks[]; };
layout(std430, set = 0, binding = 6) readonly buffer EditIndices { uint editIndices[]; };
layout(std430, set = 0, binding = 7) readonly buffer RegionData { uint regionData[]; };
// Per brick record: x net solid change (int), y changed, z filled, w emptied.
layout(std430, set = 0, binding = 8) buffer BrickSums { uvec4 brickSums[]; };

layout(push_constant) uniform Push {
    ivec4 grid; // xyz: brick grid of the world, w: EDIT_FLAG_*
    uvec4 batch; // x: brick records
} pc;

#include "edit_coverage.glsl"

uint cellIndex(int level, ivec3 voxel)
{
    ivec4 L = info.levels[level];
    ivec3 c = voxel >> (info.leaf.x + level);
    return uint(L.w + c.x + L.x * (c.y + L.y * c.z));
}

uint regionMaterial(GpuEdit e, ivec3 p)
{
    ivec3 q = p - e.boxMin.xyz;
    ivec3 s = e.boxMax.xyz - e.boxMin.xyz;
    uint byteIndex = uint(e.op.z) + uint(q.x + s.x * (q.y + s.y * q.z));
    return (regionData[byteIndex >> 2] >> ((byteIndex & 3u) * 8u)) & 0xffu;
}

void main()
{
    const int flags = pc.grid.w;
    const bool forceExact = (flags & EDIT_FLAG_FORCE_EXACT) != 0;
    for (uint b = gl_WorkGroupID.x; b < pc.batch.x; b += gl_NumWorkGroups.x) {
        uvec4 record = bricks[b];
        uint first = record.w, last = bricks[b + 1u].w;
        ivec3 p = ivec3(record.xyz) * EDIT_BRICK + ivec3(gl_LocalInvocationID);
        uint before = 0u, after = 0u;
        if (all(lessThan(p, info.volume.xyz))) {
            before = imageLoad(currentVolume, p).r;
            after = before;
            for (uint i = first; i < last; ++i) {
                GpuEdit e = edits[editIndices[i]];
                if (e.op.x == EDIT_OP_REGION) {
                    if (boxCovers(e, p)) after = regionMaterial(e, p);
                } else {
                    after = editResult(e, after, p, forceExact);
                }
            }
        }
        bool changed = after != before;
        if (changed) {
            imageStore(currentVolume, p, uvec4(after));
            if ((flags & EDIT_FLAG_WRITE_NEXT) != 0) imageStore(nextVolume, p, uvec4(after));
        }
        int delta = int(after != 0u) - int(before != 0u);
        int firstCoarse = max(0, EDIT_BRICK_SHIFT - info.leaf.x); // levels whose cells hold the whole brick
        if (delta != 0)
            for (int level = 0; level < firstCoarse && level < info.volume.w; ++level)
                atomicAdd(octreeCounts[cellIndex(level, p)], uint(delta));

        int sumDelta = subgroupAdd(delta);
        uint sumChanged = subgroupAdd(changed ? 1u : 0u);
        uint sumFilled = subgroupAdd(delta > 0 ? 1u : 0u);
        uint sumEmptied = subgroupAdd(delta < 0 ? 1u : 0u);
        if (subgroupElect() && sumChanged != 0u) {
            if (sumDelta != 0) atomicAdd(brickSums[b].x, uint(sumDelta));
            atomicAdd(brickSums[b].y, sumChanged);
            if (sumFilled != 0u) atomicAdd(brickSums[b].z, sumFilled);
            if (sumEmptied != 0u) atomicAdd(brickSums[b].w, sumEmptied);
        }
    }
}
