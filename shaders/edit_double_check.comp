// Test pass for edit_exact.glsl: applies the integer double arithmetic to pairs of doubles (as bit
// patterns) so tests/edit_gpu_test.cpp can compare every result bit for bit with the CPU's doubles.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "edit_exact.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = 0) readonly buffer Inputs { uvec4 inputs[]; };   // xy: a, zw: b
layout(std430, set = 0, binding = 1) writeonly buffer Outputs { uvec4 outputs[]; }; // per input: a+b, a-b | a*b, a/b | (a<=b, a<b)

layout(push_constant) uniform Push { uint count; } pc;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    Dbl a = dblFromBits(inputs[i].xy), b = dblFromBits(inputs[i].zw);
    outputs[3u * i] = uvec4(dblBits(dblAdd(a, b)), dblBits(dblSub(a, b)));
    outputs[3u * i + 1u] = uvec4(dblBits(dblMul(a, b)), b.m != 0ul ? dblBits(dblDiv(a, b)) : uvec2(0u));
    outputs[3u * i + 2u] = uvec4(dblLessEqual(a, b) ? 1u : 0u, dblLess(a, b) ? 1u : 0u, 0u, 0u);
}
