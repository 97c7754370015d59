// Builds the sun height map (voxel_types.h) from the world, in two passes over the 4^3 cells of the
// occupancy pyramid's level 0, one workgroup per 64-bit word as in occupancy_build.comp (the pass is
// a specialization constant):
//   0: full bits, set where the cell lies inside the volume and all 64 of its voxels are solid;
//   1: heights: in every cell that can hold a sunward surface voxel (occupied, and not full itself or
//      next to a cell towards the sun that is not full or lies outside), each solid voxel (of a full
//      cell, those on its faces towards the sun) raises the texels its projection may cover to the
//      sun depth of its highest corner. The map is cleared to 0 before.
// A sunward surface voxel is a solid one with an empty or outside voxel among its up to seven
// neighbours towards the sun, offsets in {0, sign s.x} x {0, sign s.y} x {0, sign s.z}.
//
// Why that is enough: along a shadow ray's line p + t s let q be the solid point with the largest t,
// in voxel w. Just beyond q, at q + e s, the line is in an empty voxel or outside the volume; that
// voxel touches q, so on every axis it lies at w's coordinate or one step towards the sun (on an axis
// the sun is perpendicular to, the line stays in w's slab). So w is a sunward surface voxel, its cell
// is visited, its highest corner is at least as high as q, and its projection covers q's, which is
// p's: the texel of p holds at least dot(q, s). The interiors of hills and their faces turned away
// from the sun are never read.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "voxel_types.h"
#include "occupancy.glsl"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
layout(constant_id = 0) const int kPass = 0;

// Through the storage-image path, which lavapipe reads faster than texels (this build at 128^3: 13
// against 15 ms).
layout(set = 0, binding = 0, r8ui) uniform readonly uimage3D worldVolume;
layout(std140, set = 0, binding = 1) uniform Params { RenderParams params; };
layout(std430, set = 0, binding = 2) readonly buffer OccupancyWords { uvec2 occupancyWords[]; };
layout(std430, set = 0, binding = 3) buffer FullWords { uvec2 fullWords[]; }; // level 0's layout
layout(std430, set = 0, binding = 4) buffer SunHeights { uint sunHeights[]; };

shared uint groupBits[2];

// Margins for float rounding: a hundredth of a texel on the projections, of a voxel on the heights.
const float kTexelMargin = 0.01;
const float kHeightMargin = 0.01;

bool cellFull(ivec3 cell, ivec3 cells)
{
    if (any(lessThan(cell, ivec3(0))) || any(greaterThanEqual(cell, cells))) return false;
    ivec4 L = params.occupancy.levels[0];
    return occupancyBit(fullWords[occupancyWordIndex(L, cell >> 2) - L.w], cell);
}

void main()
{
    ivec3 size = params.octree.volume.xyz;
    ivec3 cells = (size + 3) >> 2;
    ivec3 cell = ivec3(gl_GlobalInvocationID);
    ivec3 lo = cell * 4, hi = min(lo + 4, size);
    ivec4 L = params.occupancy.levels[0];
    bool inside = all(lessThan(cell, cells));
    bool occupied = inside && occupancyBit(occupancyWords[occupancyWordIndex(L, cell >> 2)], cell);

    if (kPass == 0) {
        uint lane = gl_LocalInvocationIndex;
        if (lane < 2u) groupBits[lane] = 0u;
        barrier();
        bool full = occupied && all(equal(hi - lo, ivec3(4)));
        for (int z = lo.z; z < hi.z && full; ++z)
            for (int y = lo.y; y < hi.y && full; ++y)
                for (int x = lo.x; x < hi.x; ++x)
                    if (imageLoad(worldVolume, ivec3(x, y, z)).r == 0u) {
                        full = false;
                        break;
                    }
        // Lane i is cell (i & 3, (i >> 2) & 3, i >> 4) of the group, the bit order of occupancyBit.
        if (full) atomicOr(groupBits[lane >> 5], 1u << (lane & 31u));
        barrier();
        if (lane == 0u) fullWords[occupancyWordIndex(L, ivec3(gl_WorkGroupID)) - L.w] = uvec2(groupBits[0], groupBits[1]);
        return;
    }

    if (!occupied) return;
    vec3 s = params.sunDirection.xyz;
    ivec3 toSun = ivec3(sign(s));
    // Offsets 1..7 of {0, toSun.x} x {0, toSun.y} x {0, toSun.z} (repeats where the sun lies in a plane).
    bool full = cellFull(cell, cells);
    bool visit = !full;
    for (int k = 1; k < 8 && !visit; ++k)
        visit = !cellFull(cell + toSun * ivec3(k & 1, (k >> 1) & 1, k >> 2), cells);
    if (!visit) return;

    vec4 U = params.sunAxisU, V = params.sunAxisV;
    // A voxel's projection lies within these half-extents of its centre's; its highest corner is
    // this far above the centre.
    vec2 reach = 0.5 * vec2(dot(abs(U.xyz), vec3(1.0)), dot(abs(V.xyz), vec3(1.0))) + kTexelMargin;
    float rise = 0.5 * dot(abs(s), vec3(1.0)) + kHeightMargin;
    ivec2 last = params.sunMap.xy - 1;
    // In a full cell only the voxels on its faces towards the sun can be sunward surface voxels (the
    // others have solid neighbours towards the sun inside it), and they are solid without a read.
    ivec3 sunwardFace = lo + mix(ivec3(-1), ivec3(greaterThan(toSun, ivec3(0))) * 3, notEqual(toSun, ivec3(0)));
    for (int z = lo.z; z < hi.z; ++z)
        for (int y = lo.y; y < hi.y; ++y)
            for (int x = lo.x; x < hi.x; ++x) {
                ivec3 voxel = ivec3(x, y, z);
                if (full ? !any(equal(voxel, sunwardFace)) : imageLoad(worldVolume, voxel).r == 0u) continue;
                vec3 centre = vec3(voxel) + 0.5;
                vec2 at = vec2(dot(centre, U.xyz) + U.w, dot(centre, V.xyz) + V.w);
                ivec2 a = clamp(ivec2(floor(at - reach)), ivec2(0), last), b = clamp(ivec2(floor(at + reach)), ivec2(0), last);
                // Heights are positive (the origin lies below the volume), so their bits order like them.
                uint height = floatBitsToUint(dot(centre, s) + rise - params.sunDirection.w);
                for (int ty = a.y; ty <= b.y; ++ty)
                    for (int tx = a.x; tx <= b.x; ++tx) atomicMax(sunHeights[ty * params.sunMap.x + tx], height);
            }
}
