// Test-only: echoes every field of RenderParams as the shader sees it, so tests/gpu_layout_test.cpp
// can prove the C++ and GLSL views of shaders/shared/voxel_types.h agree.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "voxel_types.h"

layout(local_size_x = 1) in;
layout(std140, set = 0, binding = 0) uniform Params { RenderParams params; };
layout(std430, set = 0, binding = 1) writeonly buffer Echo { vec4 floats[6]; ivec4 ints[4 + VOXEL_MAX_LEVELS]; };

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
    ints[2] = params.octree.volume;
    ints[3] = params.octree.leaf;
    for (int l = 0; l < VOXEL_MAX_LEVELS; ++l) ints[4 + l] = params.octree.levels[l];
}
