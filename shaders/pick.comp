// GPU ray picks for tools and the game: one invocation per ray, the renderer's exact hierarchical
// DDA (traversal.glsl) over the world's current volume and over every entity of the pool in its own
// local space (entity_trace.glsl); returns the first solid voxel of any of them, which volume it is
// in, the face normal it was entered through (in that volume's space) and the distance along the
// unit direction. A pick is a handful of rays, so entities are tested one by one, without the BVH.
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
layout(std430, set = 0, binding = 5) readonly buffer EntityRecords { EntityRecord entities[]; };
layout(std430, set = 0, binding = 6) readonly buffer EntityVoxels { uint entityVoxels[]; };
layout(std430, set = 0, binding = 7) readonly buffer EntityCounts { uint entityCounts[]; };

layout(push_constant) uniform Push {
    uint rayCount;
    uint useOctree;
    uint entitySlots; // records to test; a slot of size 0 is unused
} pc;

#define OCTREE worldOctree
OctreeInfo octreeInfo() { return worldOctree; }

#include "traversal.glsl"
#include "entity_trace.glsl"

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.rayCount) return;
    PickRay ray = rays[i];
    vec3 d = normalize(ray.direction.xyz);
    float tMax = ray.direction.w > 0.0 ? ray.direction.w : kHuge;
    TraceResult r = traceVolume(ray.origin.xyz, d, 0.0, tMax, false, ivec3(0), pc.useOctree != 0u, -1);
    SceneHit best;
    best.r = r;
    best.entity = -1;
    best.normalCode = r.hit ? faceNormalCode(r, d) : 0;
    best.steps = r.steps;
    float tBest = r.hit ? r.t : tMax;
    for (uint e = 0u; e < pc.entitySlots; ++e)
        if (entities[e].size.x > 0) traceOneEntity(int(e), ray.origin.xyz, d, false, -1, ivec3(0), false, best, tBest);
    PickHit hit;
    hit.voxel = ivec4(best.r.voxel, best.r.hit ? 1 : 0);
    hit.normal = ivec4(best.r.hit ? ivec3(codeNormal(best.normalCode)) : ivec3(0), int(best.r.material));
    hit.distance = vec4(best.r.hit ? best.r.t : 1.0 / 0.0, 0.0, 0.0, 0.0);
    hit.volume = ivec4(best.entity, 0, 0, 0);
    hits[i] = hit;
}
