// Rebuilds the occupancy pyramid (OccupancyInfo in voxel_types.h) from the world's voxels, one level
// per dispatch, bottom up (the level is a push constant):
//   level 0: one workgroup per word; each invocation tests one 4^3 cell and the group ORs the bits;
//   level k: one invocation per word; bit c is set iff word c of level k-1 is non-zero.
// Every word is written, so nothing needs clearing first.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require
#include "voxel_types.h"
#include "occupancy.glsl"

layout(local_size_x = OCCUPANCY_BUILD_GROUP) in;
layout(push_constant) uniform Push { int level; } push;

layout(set = 0, binding = 0) uniform utexture3D worldVolume;
layout(std140, set = 0, binding = 1) uniform Info { OccupancyInfo occupancy; };
layout(std430, set = 0, binding = 2) buffer Words { uvec2 words[]; };

shared uint groupBits[2];

void main()
{
    uint lane = gl_LocalInvocationIndex;
    if (push.level == 0) {
        if (lane < 2u) groupBits[lane] = 0u;
        barrier();
        ivec3 group = ivec3(gl_WorkGroupID);
        ivec3 cell = group * 4 + ivec3(lane & 3u, (lane >> 2) & 3u, lane >> 4);
        ivec3 size = textureSize(worldVolume, 0);
        ivec3 lo = cell * 4, hi = min(lo + 4, size);
        bool solid = false;
        for (int z = lo.z; z < hi.z && !solid; ++z)
            for (int y = lo.y; y < hi.y && !solid; ++y)
                for (int x = lo.x; x < hi.x; ++x)
                    if (texelFetch(worldVolume, ivec3(x, y, z), 0).r != 0u) { solid = true; break; }
        if (solid) atomicOr(groupBits[lane >> 5], 1u << (lane & 31u));
        barrier();
        if (lane == 0u) words[occupancyWordIndex(occupancy.levels[0], group)] = uvec2(groupBits[0], groupBits[1]);
        return;
    }
    ivec4 L = occupancy.levels[push.level], below = occupancy.levels[push.level - 1];
    int word = int(gl_GlobalInvocationID.x);
    if (word >= L.x * L.y * L.z) return;
    ivec3 group = ivec3(word % L.x, (word / L.x) % L.y, word / (L.x * L.y));
    uvec2 bits = uvec2(0u);
    for (uint i = 0u; i < 64u; ++i) {
        ivec3 cell = group * 4 + ivec3(i & 3u, (i >> 2) & 3u, i >> 4);
        if (any(greaterThanEqual(cell, below.xyz))) continue;
        uvec2 child = words[occupancyWordIndex(below, cell)]; // cell c of this level is word c below
        if ((child.x | child.y) != 0u) bits[i >> 5] |= 1u << (i & 31u);
    }
    words[L.w + word] = bits;
}
