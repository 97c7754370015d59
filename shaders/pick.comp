// GPU ray picks for tools and the game: one invocation per ray, the renderer's exact hierarchical
// DDA (traversal.glsl) over the current volume; returns the first solid voxel, the face normal it
// was entered through and the distance along the unit direction.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "voxel_types.h"
#include "edit_types.h"

layout(local_size_x = PICK_GROUP) in;

layout(set = 0, binding = 0, r8ui) uniform readonly uimage3D worldVolume;
layout(std430, set = 0, binding = 1) readonly buffer OctreeCounts { uint octreeCounts[]; };
layout(std140, set = 0, binding = 2) uniform Info { OctreeInfo worldOctree; };
layout(std430, set = 0, binding = 3) readonly buffer Rays { PickRay rays[]; };
layout(std430, set = 0, binding = 4) writeonly buffer Hits { PickHit hits[]; };

layout(push_constant) uniform Push {
    uint rayCount;
    uint useOctree;
} pc;

#define OCTREE worldOctree
OctreeInfo octreeInfo() { return worldOctree; }

#include "traversal.glsl"

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.rayCount) return;
    PickRay ray = rays[i];
    vec3 d = normalize(ray.direction.xyz);
    float tMax = ray.direction.w > 0.0 ? ray.direction.w : kHuge;
    TraceResult r = traceVolume(ray.origin.xyz, d, 0.0, tMax, false, ivec3(0), pc.useOctree != 0u, -1);
    PickHit hit;
    hit.voxel = ivec4(r.voxel, r.hit ? 1 : 0);
    hit.normal = ivec4(r.hit ? ivec3(faceNormal(r, d)) : ivec3(0), int(r.material));
    hit.distance = vec4(r.hit ? r.t : 1.0 / 0.0, 0.0, 0.0, 0.0);
    hits[i] = hit;
}
