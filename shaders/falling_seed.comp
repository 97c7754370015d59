// Wakes every brick that holds a falling voxel: run after the world is uploaded or the palette's
// falling flags change, so loose material placed at load time starts to move.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_vote : require
#include "edit_types.h"

layout(local_size_x = EDIT_BRICK, local_size_y = EDIT_BRICK, local_size_z = EDIT_BRICK) in;

layout(set = 0, binding = 0, r8ui) uniform readonly uimage3D volume;
layout(std430, set = 0, binding = 1) buffer Pending { uint pending[]; };

layout(push_constant) uniform Push {
    uvec4 falling[2];
    ivec4 grid; // xyz: brick grid; w: unused
    ivec4 size; // xyz: volume size
} pc;

void main()
{
    ivec3 p = ivec3(gl_GlobalInvocationID);
    bool falls = false;
    if (all(lessThan(p, pc.size.xyz))) {
        uint m = imageLoad(volume, p).r;
        uvec4 words = m < 128u ? pc.falling[0] : pc.falling[1];
        falls = m != 0u && ((words[(m >> 5) & 3u] >> (m & 31u)) & 1u) != 0u;
    }
    // One atomic per subgroup that found loose material (no workgroup barrier, see edit_apply.comp).
    if (subgroupAny(falls) && subgroupElect()) {
        ivec3 b = ivec3(gl_WorkGroupID);
        uint i = uint(b.x + pc.grid.x * (b.y + pc.grid.y * b.z));
        atomicOr(pending[i >> 5], 1u << (i & 31u));
    }
}
