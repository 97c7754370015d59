// Per frame: the entities each cell of the sun grid may hold, for shadow rays. The sun grid lies in
// the sun height map's plane (voxel_types.h), SUN_CELL_TEXELS map texels to a cell, so a shadow ray
// p + t s stays in one cell, and an entity can block it only where the projection of its box covers
// that cell. One invocation per entity adds it to every cell its projected box (a hexagon) overlaps,
// with SUN_LIST_INTS ints per cell (voxel_types.h): the count, then the entities. A count above
// SUN_LIST_CAPACITY means too many: those rays walk the BVH. The counts are cleared before.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "voxel_types.h"

layout(local_size_x = 64) in;

layout(std140, set = 0, binding = 0) uniform Params { RenderParams params; };
layout(std430, set = 0, binding = 1) readonly buffer EntityRecords { EntityRecord entities[]; };
layout(std430, set = 0, binding = 2) readonly buffer BvhEntities { int bvhEntities[]; };
layout(std430, set = 0, binding = 3) buffer SceneLists { int sceneLists[]; };

// Where a point of the entity's local space lands on the sun grid's plane, in texels:
// world = R (local - t), local = R^T world + t, with R's rows in localToWorld.
vec2 sunPlanePoint(int entity, vec3 translation, vec3 local)
{
    vec3 p = local - translation;
    vec3 world = vec3(dot(entities[entity].localToWorld[0].xyz, p), dot(entities[entity].localToWorld[1].xyz, p),
                      dot(entities[entity].localToWorld[2].xyz, p));
    return vec2(dot(world, params.sunAxisU.xyz) + params.sunAxisU.w, dot(world, params.sunAxisV.xyz) + params.sunAxisV.w);
}

void main()
{
    if (gl_GlobalInvocationID.x >= uint(params.entities.x)) return;
    int entity = bvhEntities[gl_GlobalInvocationID.x];
    // The bounding sphere of its solid voxels (EntityRecord::bounds); none: it casts no shadow.
    vec4 sphere = entities[entity].bounds;
    if (sphere.w < 0.0) return;
    vec3 size = vec3(entities[entity].size.xyz);
    vec3 translation = vec3(entities[entity].worldToLocal[0].w, entities[entity].worldToLocal[1].w, entities[entity].worldToLocal[2].w);
    // The box's corners on the sun grid's plane: corner c at corners[c], bit k of c set where it lies at
    // the box's far side on local axis k.
    vec2 corners[8];
    vec2 lo = vec2(1e30), hi = vec2(-1e30);
    for (int corner = 0; corner < 8; ++corner) {
        vec3 local = vec3((corner & 1) != 0 ? size.x : 0.0, (corner & 2) != 0 ? size.y : 0.0, (corner & 4) != 0 ? size.z : 0.0);
        corners[corner] = sunPlanePoint(entity, translation, local);
        lo = min(lo, corners[corner]);
        hi = max(hi, corners[corner]);
    }
    // The projected box is a hexagon whose edges run along the three projected box edges, so beyond
    // the bounding rectangle's axes, a cell it misses is apart from it along one of those edges'
    // normals (separating axes of two convex polygons); fewer cells list an entity than with the
    // rectangle alone, which measured faster (docs/benchmark-history.md). A hundredth of a texel covers the rounding of the
    // corners and of the rays' projections.
    const float margin = 0.01;
    const float halfCell = 0.5 * float(SUN_CELL_TEXELS);
    // Per normal: the hexagon's extent along it, grown by the margin and by the reach of a cell (also
    // grown by the margin) from its centre, so a cell is apart when its centre lies outside.
    vec2 normals[3];
    vec2 extents[3];
    for (int k = 0; k < 3; ++k) {
        vec2 edge = corners[1 << k] - corners[0];
        vec2 n = vec2(-edge.y, edge.x);
        float a = 1e30, b = -1e30;
        for (int corner = 0; corner < 8; ++corner) {
            float x = dot(n, corners[corner]);
            a = min(a, x);
            b = max(b, x);
        }
        float reach = (halfCell + margin) * (abs(n.x) + abs(n.y));
        normals[k] = n;
        extents[k] = vec2(a - margin * length(n) - reach, b + margin * length(n) + reach);
    }
    // The bounding sphere casts a disc: a cell farther from the disc's centre than its radius is apart
    // too. It bounds the rectangle as well.
    vec2 disc = sunPlanePoint(entity, translation, sphere.xyz);
    float discRadius = sphere.w * length(params.sunAxisU.xyz) + margin;
    lo = max(lo, disc - discRadius);
    hi = min(hi, disc + discRadius);
    ivec2 cells = params.sunMap.zw;
    ivec2 a = max(ivec2(floor((lo - margin) / float(SUN_CELL_TEXELS))), ivec2(0));
    ivec2 b = min(ivec2(floor((hi + margin) / float(SUN_CELL_TEXELS))), cells - 1);
    int base = params.entities.z;
    for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) {
            vec2 centre = (vec2(x, y) + 0.5) * float(SUN_CELL_TEXELS);
            bool apart = false;
            for (int k = 0; k < 3; ++k) {
                float c = dot(normals[k], centre);
                apart = apart || c < extents[k].x || c > extents[k].y;
            }
            vec2 outside = max(abs(centre - disc) - halfCell, vec2(0.0));
            if (apart || dot(outside, outside) > discRadius * discRadius) continue;
            int list = base + (y * cells.x + x) * SUN_LIST_INTS;
            int slot = atomicAdd(sceneLists[list], 1);
            if (slot < SUN_LIST_CAPACITY) sceneLists[list + 1 + slot] = entity;
        }
}
