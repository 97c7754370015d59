// Test-only: echoes every field of RenderParams (a uniform block) and of two BvhNodes (a storage
// buffer) as the shader sees them, so tests/gpu_layout_test.cpp can prove the C++ and GLSL views of
// shaders/shared/voxel_types.h agree.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "voxel_types.h"

layout(local_size_x = 1) in;
layout(std140, set = 0, binding = 0) uniform Params { RenderParams params; };
layout(std430, set = 0, binding = 1) writeonly buffer Echo {
    vec4 floats[6];
    ivec4 ints[5 + VOXEL_MAX_LEVELS + OCCUPANCY_MAX_LEVELS + 1];
    vec4 sunAxes[2];
    ivec4 sunMap;
    ivec4 splat[1 + SPLAT_MAX_LEVELS];
};
layout(std430, set = 0, binding = 2) readonly buffer Nodes { BvhNode nodes[2]; };
layout(std430, set = 0, binding = 3) writeonly buffer NodeEcho { vec4 nodeFields[8]; };

void main()
{
    floats[0] = params.cameraPosition;
    floats[1] = params.cameraForward;
    floats[2] = params.cameraRight;
    floats[3] = params.cameraUp;
    floats[4] = params.sunDirection;
    floats[5] = params.skyColor;
    ints[0] = params.image;
    ints[1] = params.entities;
    ints[2] = params.beam;
    ints[3] = params.octree.volume;
    ints[4] = params.octree.leaf;
    for (int l = 0; l < VOXEL_MAX_LEVELS; ++l) ints[5 + l] = params.octree.levels[l];
    for (int l = 0; l < OCCUPANCY_MAX_LEVELS; ++l) ints[5 + VOXEL_MAX_LEVELS + l] = params.occupancy.levels[l];
    ints[5 + VOXEL_MAX_LEVELS + OCCUPANCY_MAX_LEVELS] = params.occupancy.counts;
    sunAxes[0] = params.sunAxisU;
    sunAxes[1] = params.sunAxisV;
    sunMap = params.sunMap;
    splat[0] = params.splat;
    for (int l = 0; l < SPLAT_MAX_LEVELS; ++l) splat[1 + l] = params.splatLevels[l];
    for (int i = 0; i < 2; ++i) {
        nodeFields[4 * i + 0] = nodes[i].min0;
        nodeFields[4 * i + 1] = nodes[i].max0;
        nodeFields[4 * i + 2] = nodes[i].min1;
        nodeFields[4 * i + 3] = nodes[i].max1;
    }
}
