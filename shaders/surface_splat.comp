// Surface splat: where each warp tile's primary rays may first meet the world, splatted forward from
// the world's surface cells onto the image instead of walked per tile (the beam pass).
//
// Occupied level-0 cells of the occupancy pyramid (4^3 voxels) whose boxes come nearer the camera than
// nearDistance (below) are near cells. They write no bound, only how far their boxes reach (the near
// end, voxel_types.h), and the raycast walks each primary ray from the camera to there before it
// jumps to the ray's bound. A surface cell is any other occupied cell with a face neighbour that is
// empty, near or outside the volume. A ray's first hit past the near end lies in a cell that is not
// near. Going back from it along the walk, which moves between face neighbours, its run of occupied
// cells that are not near starts at a surface cell, and the ray enters that cell's box before the hit.
// Each surface cell writes its box's distance from the camera (atomicMin) into every tile of the tile
// pyramid (voxel_types.h) that its projection may cover, at the finest level where that is at most
// SPLAT_LEVEL_SPAN tiles a side. No ray of a tile meets a solid voxel past the
// near end and nearer than the smallest value its tiles at all levels hold; +inf: it meets none there.
// (Writing the near cells' distances into every tile instead, as this pass first did, gave nothing
// for a camera a few voxels above the ground: its cell's box holds the camera. With the near end,
// lavapipe's count for ground cameras on a terrain: 12-18% fewer iterations; the bench's camera 1.5
// voxels above the thesis scene's valley floor, an H100 at 4K: 0.92 against 1.33 ms.)
//
// Why it is conservative: the box is the cell's grown by kMargin, more than the walk's rounding, so a
// cell the walk enters where the exact ray only grazes it still counts. The pixel centre of a ray
// that meets the box lies in the convex hull of the box's projection, so in its bounding rectangle,
// grown here by a pixel for the projection's rounding. Boxes crossing the plane z = kNear in front of
// the camera are clipped there: a pixel ray's point at depth z < kNear lies within kNear times the
// corner rays' slope of the camera (nearDistance), so a surface cell's box, farther than that, has
// no such point on any pixel ray.
//
// One workgroup per level-0 word (a group of 4x4x4 cells), one invocation per cell, in three forms
// (kMode): listing the words that hold a surface cell of their own (an occupied cell with an empty
// face neighbour or one outside the volume; after the voxels change), and splatting the listed words
// (an indirect dispatch) and the words near the camera (near cells, and cells next to them, can lie
// in words with no surface cell of their own). A word in both writes twice: atomicMin and atomicMax
// give the same result. (Before the list, every frame ran a workgroup for each word of the world.)
#version 450
#extension GL_GOOGLE_include_directive : require
#include "voxel_types.h"

layout(local_size_x = 64) in;

layout(constant_id = 0) const int kMode = 0; // 0: list the words, 1: splat the listed words, 2: splat the words near the camera

layout(std140, set = 0, binding = 0) uniform Params { RenderParams params; };
layout(std430, set = 0, binding = 1) readonly buffer OccupancyWords { uvec2 occupancyWords[]; };
layout(std430, set = 0, binding = 2) buffer TileStarts { uint tileStarts[]; };
layout(std430, set = 0, binding = 3) buffer SplatWords { uint splatWords[]; }; // voxel_types.h
layout(push_constant) uniform NearWords { ivec4 nearWordsFirst; }; // kMode 2: the first word near the camera

#include "camera_ray.glsl"
#include "occupancy.glsl"

const float kMargin = SPLAT_MARGIN;
const float kNear = SPLAT_NEAR_DEPTH;

// The group's word, then its face neighbours' (-x, +x, -y, +y, -z, +z; 0 outside the volume).
shared uvec2 words[7];
shared uint listed; // kMode 0: nonzero when the word holds a surface cell of its own

bool occupiedCell(ivec3 cell, ivec3 group, ivec3 cells)
{
    if (any(lessThan(cell, ivec3(0))) || any(greaterThanEqual(cell, cells))) return false;
    ivec3 offset = (cell >> 2) - group; // zero, or one unit vector
    int side = offset.x != 0 ? (offset.x < 0 ? 1 : 2) : offset.y != 0 ? (offset.y < 0 ? 3 : 4) : offset.z != 0 ? (offset.z < 0 ? 5 : 6) : 0;
    return occupancyBit(words[side], cell);
}

// Whether one of the cell's six face neighbours is empty or outside the volume.
bool hasFreeFaceNeighbour(ivec3 cell, ivec3 group, ivec3 cells)
{
    for (int axis = 0; axis < 3; ++axis)
        for (int side = -1; side <= 1; side += 2) {
            ivec3 next = cell;
            next[axis] += side;
            if (!occupiedCell(next, group, cells)) return true;
        }
    return false;
}

// Grows the rectangle [lo, hi] of image-plane coordinates (u, v, as in pixelDirection) by a point.
void include(vec2 uv, inout vec2 lo, inout vec2 hi)
{
    lo = min(lo, uv);
    hi = max(hi, uv);
}

// Writes the box's distance into the tiles of `level` that hold pixels of [pixelLo, pixelHi]. (Where
// each tile's cone of rays could first meet the box, coneEntry per tile, saved 5-7% of the primary
// rays' iterations at the thesis camera and 1% at ground cameras, but made the pass twice as long: an
// H200's frame took 3.6-4.5% longer at 4K, 6.6% at 1920x1088, the per-level half-angle included.)
void writeTiles(int level, ivec2 pixelLo, ivec2 pixelHi, float distance)
{
    ivec4 L = params.splatLevels[level];
    ivec2 shift = splatTileShift(level);
    ivec2 a = pixelLo >> shift, b = min(pixelHi >> shift, L.xy - 1);
    for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) atomicMin(tileStarts[L.z + y * L.x + x], floatBitsToUint(distance));
}

void main()
{
    ivec4 L = params.occupancy.levels[0];
    ivec3 group = ivec3(gl_WorkGroupID);
    if (kMode == 1) {
        uint packed = splatWords[SPLAT_WORDS_FIRST + gl_WorkGroupID.x];
        group = ivec3(packed & 1023u, (packed >> 10) & 1023u, packed >> 20);
    }
    if (kMode == 2) group += nearWordsFirst.xyz;
    uint index = gl_LocalInvocationIndex;
    if (index < 7u) {
        ivec3 g = group;
        if (index > 0u) g[int(index - 1u) >> 1] += (index & 1u) != 0u ? -1 : 1;
        bool inside = all(greaterThanEqual(g, ivec3(0))) && all(lessThan(g, L.xyz));
        words[index] = inside ? occupancyWords[occupancyWordIndex(L, g)] : uvec2(0u);
    }
    barrier();
    if ((words[0].x | words[0].y) == 0u) return;

    ivec3 size = params.octree.volume.xyz;
    ivec3 cells = (size + 3) >> 2;
    ivec3 cell = group * 4 + ivec3(index & 3u, (index >> 2) & 3u, index >> 4);
    bool occupied = occupancyBit(words[0], cell);
    if (kMode == 0) {
        // A surface cell of its own: occupied, with an empty face neighbour or one outside.
        if (index == 0u) listed = 0u;
        barrier();
        if (occupied && hasFreeFaceNeighbour(cell, group, cells)) atomicOr(listed, 1u); // an atomic: plain stores of many lanes would race
        barrier();
        if (index == 0u && listed != 0u) {
            uint slot = atomicAdd(splatWords[0], 1u);
            splatWords[SPLAT_WORDS_FIRST + slot] = uint(group.x) | uint(group.y) << 10 | uint(group.z) << 20;
        }
        return;
    }
    if (!occupied) return;

    vec3 o = params.cameraPosition.xyz;
    vec3 lo = vec3(cell * 4) - kMargin, hi = vec3(min(cell * 4 + 4, size)) + kMargin;
    float distance = length(max(max(lo - o, o - hi), vec3(0.0)));
    int levels = params.splat.x;
    ivec2 image = params.image.xy;
    vec3 forward = params.cameraForward.xyz, right = params.cameraRight.xyz, up = params.cameraUp.xyz;
    float nearDistance = kNear * sqrt(1.0 + dot(right, right) + dot(up, up));
    // Occupied cells this near the camera, surface cells or not, write no bound: the ray walks from
    // the camera past the farthest point of their boxes (the near end), then jumps to its bound.
    if (distance < nearDistance) {
        atomicMax(tileStarts[params.splat.y], floatBitsToUint(length(max(o - lo, hi - o))));
        return;
    }
    // Past the near end a ray's first hit lies in a cell that is not near. Going back along the walk
    // from it, the first cell of its run of occupied cells that are not near follows an empty cell, a
    // near one or the outside: such cells are the ones that write.
    bool surface = hasFreeFaceNeighbour(cell, group, cells);
    if (!surface && distance < nearDistance + 4.0 + 2.0 * kMargin)
        for (int axis = 0; axis < 3; ++axis)
            for (int side = -1; side <= 1; side += 2) {
                ivec3 next = cell;
                next[axis] += side;
                vec3 nextLo = vec3(next * 4) - kMargin, nextHi = vec3(min(next * 4 + 4, size)) + kMargin;
                surface = surface || length(max(max(nextLo - o, o - nextHi), vec3(0.0))) < nearDistance;
            }
    if (!surface) return;

    // Corners in camera space: (u, v) scaled by depth, and depth; u, v as in pixelDirection.
    vec3 corner[8];
    vec3 rightScale = right / dot(right, right), upScale = up / dot(up, up);
    for (int k = 0; k < 8; ++k) {
        vec3 q = vec3((k & 1) != 0 ? hi.x : lo.x, (k & 2) != 0 ? hi.y : lo.y, (k & 4) != 0 ? hi.z : lo.z) - o;
        corner[k] = vec3(dot(q, rightScale), dot(q, upScale), dot(q, forward));
    }
    vec2 uvLo = vec2(1e30), uvHi = vec2(-1e30);
    for (int k = 0; k < 8; ++k)
        if (corner[k].z >= kNear) include(corner[k].xy / corner[k].z, uvLo, uvHi);
    // Where edges cross the clip plane (the box's part in front of it is the convex hull of its
    // corners there and these points).
    for (int k = 0; k < 8; ++k)
        for (int bit = 1; bit < 8; bit <<= 1) {
            int j = k | bit;
            if (j == k) continue;
            float za = corner[k].z, zb = corner[j].z;
            if ((za < kNear) == (zb < kNear)) continue;
            vec3 p = mix(corner[k], corner[j], (kNear - za) / (zb - za));
            include(p.xy / kNear, uvLo, uvHi);
        }
    if (uvLo.x > uvHi.x) return; // all behind the clip plane

    // Pixel centres: u = (x + 0.5) / W * 2 - 1, v = 1 - (y + 0.5) / H * 2; one pixel more each side.
    vec2 limit = vec2(image) + 2.0;
    vec2 xRange = clamp((vec2(uvLo.x, uvHi.x) + 1.0) * 0.5 * float(image.x) - 0.5, vec2(-2.0), vec2(limit.x));
    vec2 yRange = clamp((1.0 - vec2(uvHi.y, uvLo.y)) * 0.5 * float(image.y) - 0.5, vec2(-2.0), vec2(limit.y));
    ivec2 pixelLo = ivec2(floor(vec2(xRange.x, yRange.x))) - 1, pixelHi = ivec2(ceil(vec2(xRange.y, yRange.y))) + 1;
    if (any(lessThan(pixelHi, ivec2(0))) || any(greaterThanEqual(pixelLo, image))) return;
    pixelLo = max(pixelLo, ivec2(0));
    pixelHi = min(pixelHi, image - 1);

    int level = 0;
    for (; level + 1 < levels; ++level) {
        ivec2 shift = splatTileShift(level);
        ivec2 span = (pixelHi >> shift) - (pixelLo >> shift);
        if (all(lessThan(span, ivec2(SPLAT_LEVEL_SPAN)))) break;
    }
    writeTiles(level, pixelLo, pixelHi, distance);
}
