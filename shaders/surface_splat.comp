// Surface splat: where each warp tile's primary rays may first meet the world, splatted forward from
// the world's surface cells onto the image instead of walked per tile (the beam pass).
//
// Occupied level-0 cells of the occupancy pyramid (4^3 voxels) whose boxes come nearer the camera than
// nearDistance (below) are near cells. They write no bound, only how far their boxes reach (the near
// end, voxel_types.h), and the raycast walks each primary ray from the camera to there before it
// jumps to the ray's bound. A surface voxel is a solid voxel with a face neighbour that is empty or
// outside the volume; each cell's surface box is the bounding box of its surface voxels (the word
// list below holds them). A ray's first hit past the near end is a surface voxel (the voxel the walk
// came from is empty) of a cell that is not near, so the ray meets that cell's surface box before or
// at the hit. Each cell with a surface box that is not near writes the box's distance from the
// camera (atomicMin) into every tile of the tile pyramid (voxel_types.h) that its projection may
// cover, at the finest level where that is at most SPLAT_LEVEL_SPAN tiles a side. No ray of a tile
// meets a solid voxel past the near end and nearer than the smallest value its tiles at all levels
// hold; +inf: it meets none there.
// (The near end exists for cameras a few voxels above the ground, whose own cell's box holds the
// camera: writing the near cells' distances into every tile, as this pass first did, bounded nothing
// there. Surface boxes instead of whole cells took the rays' starts closer to their hits. The
// measurements are in docs/benchmark-history.md.)
//
// Why it is conservative: the box is the surface box grown by kMargin, more than the walk's rounding,
// so a box the walk enters where the exact ray only grazes it still counts. The pixel centre of a ray
// that meets the box lies in the convex hull of the box's projection, so in its bounding rectangle,
// moved out here by kRectangleSlack for the projection's rounding. (The hull's own edges, kept per
// cell in shared memory, cut the iterations further but cost the pass more than they saved the
// raycast: docs/benchmark-history.md.) Boxes crossing the plane z = kNear in front of the camera are
// clipped there: a pixel ray's point at depth z < kNear lies within kNear times the corner rays'
// slope of the camera (nearDistance), so a surface cell's box, farther than that, has no such point
// on any pixel ray.
//
// One workgroup per level-0 word (a group of 4x4x4 cells), one invocation per cell, in three forms
// (kMode): listing the words that hold a surface voxel with their cells' surface boxes (after the
// voxels change), splatting the listed words (an indirect dispatch), and the near end from the words
// around the camera (near cells need not hold a surface voxel). (Before the list, every frame ran a
// workgroup for each word of the world.)
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require
#include "voxel_types.h"

layout(local_size_x = 64) in;

layout(constant_id = 0) const int kMode = 0; // 0: list the words, 1: splat the listed words, 2: the near end around the camera

layout(std140, set = 0, binding = 0) uniform Params { RenderParams params; };
layout(std430, set = 0, binding = 1) readonly buffer OccupancyWords { uvec2 occupancyWords[]; };
layout(std430, set = 0, binding = 2) buffer TileStarts { uint tileStarts[]; };
layout(std430, set = 0, binding = 3) buffer SplatWords { uint splatWords[]; }; // voxel_types.h
layout(set = 0, binding = 4) uniform utexture3D worldVolume; // kMode 0
layout(std430, set = 0, binding = 5) readonly buffer OctreeCounts { uint octreeCounts[]; }; // kMode 0: the world's count octree
layout(push_constant) uniform NearWords { ivec4 nearWordsFirst; }; // kMode 2: the first word near the camera

#include "camera_ray.glsl"
#include "occupancy.glsl"

const float kMargin = SPLAT_MARGIN;
const float kNear = SPLAT_NEAR_DEPTH;

// The surface box of cell `cell` (0..63) of the listed word in list slot `slot`, packed as in
// voxel_types.h: stored for the first splat.z words; past them the cell whole where `occupied` says
// it holds a solid voxel.
uint splatBox(uint slot, uint cell, bool occupied)
{
    if (slot >= uint(params.splat.z)) return occupied ? SPLAT_BOX_PRESENT | (63u << 6) : 0u;
    ivec4 L = params.occupancy.levels[0];
    uint boxesFirst = uint(SPLAT_WORDS_FIRST + L.x * L.y * L.z);
    return (splatWords[boxesFirst + slot * 32u + (cell >> 1)] >> (16u * (cell & 1u))) & 0xffffu;
}

// The corners of a packed box within its cell, in voxels: [lo, hi + 1) of the cell's 0..4.
void unpackSplatBox(uint box, out ivec3 lo, out ivec3 hi)
{
    lo = ivec3(box & 3u, (box >> 2) & 3u, (box >> 4) & 3u);
    hi = ivec3((box >> 6) & 3u, (box >> 8) & 3u, (box >> 10) & 3u);
}

// Whether an occupied cell is near the camera: its box (clipped to the volume), grown by kMargin and
// a quarter pixel at its farthest point, comes within the clip distance of the camera (the distance
// of the corners of the plane kNear in front of it), widened a little relatively and absolutely; and
// that grown box. More growth only makes more cells near, which moves the near end out and stays
// exact. The quarter pixel came from a per-pixel form of the splat, removed since (docs/
// architecture.md, "Per-pixel bounds"), and stays so that the splat's frames are the ones measured.
bool nearCell(ivec3 cell, out vec3 nearLo, out vec3 nearHi)
{
    vec3 o = params.cameraPosition.xyz, right = params.cameraRight.xyz, up = params.cameraUp.xyz;
    vec3 cellLo = vec3(cell * 4), cellHi = vec3(min(cell * 4 + 4, params.octree.volume.xyz));
    float far = length(max(abs(cellLo - o), abs(cellHi - o)));
    float pixel = 2.0 * max(length(right) / float(params.image.x), length(up) / float(params.image.y));
    float grow = kMargin + 0.25 * pixel * far;
    nearLo = cellLo - grow;
    nearHi = cellHi + grow;
    const float kSlack = 2e-4;
    float nearDistance = kNear * sqrt(1.0 + dot(right, right) + dot(up, up));
    return length(max(max(cellLo - grow - o, o - cellHi - grow), vec3(0.0))) < nearDistance * (1.0 + kSlack) + kSlack;
}

// The group's word, then its face neighbours' (-x, +x, -y, +y, -z, +z; 0 outside the volume).
shared uvec2 words[7];
// kMode 0: the solid voxels of the word's 16^3 and of the face layers around it, a bit each (18^3
// bits, x fastest, from the voxel at the word's corner minus one); its cells' surface boxes; where
// the list put the word.
//
// Each form sizes only its own shared arrays (the others get one element), since a driver allocates
// every array a shader declares, and 4.6 KB more of them for kMode 1 made the list pass much slower
// (docs/benchmark-history.md).
const int kListCells = kMode == 0 ? 64 : 1;  // kMode 0's arrays
const int kSplatCells = kMode == 1 ? 64 : 1; // kMode 1's arrays
const int kSpan = 18;
shared uint solid[kMode == 0 ? (kSpan * kSpan * kSpan + 31) / 32 : 1];
shared uint boxes[kListCells];
shared uint slot;
shared uint blockOpen; // kMode 0: nonzero unless the block lies in full leaves of the count octree

// kMode 0: whether the block of word `group` (its voxels and the layer around them) lies in leaves of
// the count octree that are full, inside the volume: then it holds no surface voxel and need not be
// read. Invocation `index` tests one of the leaves the block meets (with the thesis scene's
// default 32^3 leaves, at most 8); more leaves than invocations count as open.
void testBlockLeaves(ivec3 group, uint index)
{
    ivec3 size = params.octree.volume.xyz;
    int shift = params.octree.leaf.x;
    ivec3 blockLo = group * 16 - 1, blockHi = group * 16 + 16;
    ivec3 leafLo = blockLo >> shift, leaves = (blockHi >> shift) - leafLo + 1;
    uint count = uint(leaves.x * leaves.y * leaves.z);
    // Outside the volume counts as empty (surfaceBox), so a block that leaves it is open.
    bool open = any(lessThan(blockLo, ivec3(0))) || any(greaterThanEqual(blockHi, size)) || count > 64u;
    if (!open && index < count) {
        ivec3 leaf = leafLo + ivec3(int(index) % leaves.x, (int(index) / leaves.x) % leaves.y, int(index) / (leaves.x * leaves.y));
        ivec4 L = params.octree.levels[0];
        ivec3 extent = min((leaf + 1) << shift, size) - (leaf << shift);
        open = octreeCounts[L.w + leaf.x + L.x * (leaf.y + L.y * leaf.z)] != uint(extent.x * extent.y * extent.z);
    }
    if (open) atomicOr(blockOpen, 1u);
}

bool occupiedCell(ivec3 cell, ivec3 group, ivec3 cells)
{
    if (any(lessThan(cell, ivec3(0))) || any(greaterThanEqual(cell, cells))) return false;
    ivec3 offset = (cell >> 2) - group; // zero, or one unit vector
    int side = offset.x != 0 ? (offset.x < 0 ? 1 : 2) : offset.y != 0 ? (offset.y < 0 ? 3 : 4) : offset.z != 0 ? (offset.z < 0 ? 5 : 6) : 0;
    return occupancyBit(words[side], cell);
}

// kMode 0: whether the voxel at `at` (in the shared block, 0..17 a side) is solid.
bool solidAt(ivec3 at)
{
    int bit = at.x + kSpan * (at.y + kSpan * at.z);
    return ((solid[bit >> 5] >> (bit & 31)) & 1u) != 0u;
}

// kMode 0: the cell's surface box packed as in voxel_types.h (0: no surface voxel), from the shared block.
uint surfaceBox(ivec3 cellInWord)
{
    ivec3 lo = ivec3(4), hi = ivec3(-1);
    for (int k = 0; k < 64; ++k) {
        ivec3 v = ivec3(k & 3, (k >> 2) & 3, k >> 4);
        ivec3 at = cellInWord * 4 + v + 1;
        if (!solidAt(at)) continue;
        // Outside the volume counts as empty: the block holds no voxel there.
        bool free = false;
        for (int axis = 0; axis < 3; ++axis)
            for (int side = -1; side <= 1; side += 2) {
                ivec3 next = at;
                next[axis] += side;
                free = free || !solidAt(next);
            }
        if (free) {
            lo = min(lo, v);
            hi = max(hi, v);
        }
    }
    return hi.x < 0 ? 0u : SPLAT_BOX_PRESENT | uint(lo.x | lo.y << 2 | lo.z << 4) | uint(hi.x | hi.y << 2 | hi.z << 4) << 6;
}

// Grows the rectangle [lo, hi] of image-plane coordinates (u, v, as in pixelDirection) by a point.
void include(vec2 uv, inout vec2 lo, inout vec2 hi)
{
    lo = min(lo, uv);
    hi = max(hi, uv);
}

// kMode 1: the tiles each cell of the group writes, a rectangle [rect.xy, rect.zw] of its level's
// tiles, and the running sum of their counts over the cells (inclusive), so that the group spreads
// the writes over all its invocations: a near box spans many tiles, most cells of a word none
// (measured faster than each cell writing its own: docs/benchmark-history.md).
const float kRectangleSlack = 0.1; // pixels a cell's rectangle reaches past its box's projection: far above the rounding (~1e-3)
shared ivec4 cellRect[kSplatCells];
shared int cellLevel[kSplatCells];
shared float cellDistance[kSplatCells];
shared uint tilesThrough[kSplatCells];
shared uint groupLevels; // the levels the group's cells write into (tileStarts[splat.y + 1] gathers them)
// An occupied cell's part of the splat: a near cell's reach into the near end (then false); else the
// level, the rectangle of its tiles and the distance its surface box writes there (false: none).
bool cellTiles(ivec3 cell, uint index, out int level, out ivec4 rect, out float distance)
{
    level = 0;
    rect = ivec4(0, 0, -1, -1);
    distance = 0.0;
    vec3 o = params.cameraPosition.xyz;
    int levels = params.splat.x;
    ivec2 image = params.image.xy;
    vec3 forward = params.cameraForward.xyz, right = params.cameraRight.xyz, up = params.cameraUp.xyz;
    // Occupied cells this near the camera, with a surface voxel or not, write no bound: the ray walks
    // from the camera past the farthest point of their boxes (the near end), then jumps to its bound.
    vec3 nearLo, nearHi;
    if (nearCell(cell, nearLo, nearHi)) {
        atomicMax(tileStarts[params.splat.y], floatBitsToUint(length(max(o - nearLo, nearHi - o))));
        return false;
    }
    if (kMode == 2) return false; // its listed word writes its bound
    // The rest write their surface box's distance into the tiles. (A box inside the cell's is no
    // nearer than the near distance either, so the clip argument below holds for it.)
    uint box = splatBox(gl_WorkGroupID.x, index, true);
    if (box == 0u) return false;
    ivec3 boxLo, boxHi;
    unpackSplatBox(box, boxLo, boxHi);
    vec3 lo = vec3(cell * 4 + boxLo) - kMargin, hi = vec3(cell * 4 + boxHi + 1) + kMargin;
    distance = length(max(max(lo - o, o - hi), vec3(0.0)));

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
    if (uvLo.x > uvHi.x) return false; // all behind the clip plane

    // The pixel centres in the rectangle, its edges moved out by kRectangleSlack. (Taking the pixels
    // around it besides, a pixel more each side, let in many 8x4-pixel tiles none of whose rays meet
    // the box, and the rays walked more: docs/benchmark-history.md.)
    vec2 limit = vec2(image) + 2.0;
    vec2 xRange = clamp((vec2(uvLo.x, uvHi.x) + 1.0) * 0.5 * float(image.x) - 0.5, vec2(-2.0), vec2(limit.x));
    vec2 yRange = clamp((1.0 - vec2(uvHi.y, uvLo.y)) * 0.5 * float(image.y) - 0.5, vec2(-2.0), vec2(limit.y));
    ivec2 pixelLo = ivec2(ceil(vec2(xRange.x, yRange.x) - kRectangleSlack)), pixelHi = ivec2(floor(vec2(xRange.y, yRange.y) + kRectangleSlack));
    if (any(lessThan(pixelHi, pixelLo))) return false;
    if (any(lessThan(pixelHi, ivec2(0))) || any(greaterThanEqual(pixelLo, image))) return false;
    pixelLo = max(pixelLo, ivec2(0));
    pixelHi = min(pixelHi, image - 1);

    level = 0;
    for (; level + 1 < levels; ++level) {
        ivec2 shift = splatTileShift(level);
        ivec2 span = (pixelHi >> shift) - (pixelLo >> shift);
        if (all(lessThan(span, ivec2(SPLAT_LEVEL_SPAN)))) break;
    }
    ivec2 shift = splatTileShift(level);
    rect = ivec4(pixelLo >> shift, min(pixelHi >> shift, params.splatLevels[level].xy - 1));
    return true;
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
    if (kMode == 0) {
        if (index == 0u) blockOpen = 0u;
        barrier();
        testBlockLeaves(group, index);
    }
    if (index == 0u) groupLevels = 0u;
    if (index < 7u) {
        ivec3 g = group;
        if (index > 0u) g[int(index - 1u) >> 1] += (index & 1u) != 0u ? -1 : 1;
        bool inside = all(greaterThanEqual(g, ivec3(0))) && all(lessThan(g, L.xyz));
        words[index] = inside ? occupancyWords[occupancyWordIndex(L, g)] : uvec2(0u);
    }
    barrier();
    if ((words[0].x | words[0].y) == 0u) return;
    // Full leaves all round: solid voxels with solid face neighbours only, no surface box.
    if (kMode == 0 && blockOpen == 0u) return;

    ivec3 size = params.octree.volume.xyz;
    ivec3 cells = (size + 3) >> 2;
    ivec3 cell = group * 4 + ivec3(index & 3u, (index >> 2) & 3u, index >> 4);
    bool occupied = occupancyBit(words[0], cell);
    uint boxesFirst = uint(SPLAT_WORDS_FIRST + L.x * L.y * L.z);
    if (kMode == 0) {
        // The block's solid voxels: only those in occupied cells are read (a clear bit means all
        // empty), only the word's and its face layers (edges and corners of the block are no voxel's
        // face neighbours), none outside the volume.
        const int kBits = kSpan * kSpan * kSpan;
        for (int k = int(index); k < (kBits + 31) / 32; k += 64) solid[k] = 0u;
        barrier();
        ivec3 blockOrigin = group * 16 - 1;
        for (int k = int(index); k < kBits; k += 64) {
            ivec3 at = ivec3(k % kSpan, (k / kSpan) % kSpan, k / (kSpan * kSpan));
            ivec3 outside = ivec3(lessThan(at, ivec3(1))) + ivec3(greaterThan(at, ivec3(16)));
            if (outside.x + outside.y + outside.z > 1) continue;
            ivec3 v = blockOrigin + at;
            if (!occupiedCell(v >> 2, group, cells) || any(greaterThanEqual(v, size))) continue;
            if (texelFetch(worldVolume, v, 0).r != 0u) atomicOr(solid[k >> 5], 1u << (k & 31));
        }
        barrier();
        boxes[index] = occupied ? surfaceBox(ivec3(index & 3u, (index >> 2) & 3u, index >> 4)) : 0u;
        barrier();
        if (index == 0u) {
            uint found = 0u;
            for (int k = 0; k < 64; ++k) found |= boxes[k];
            slot = found != 0u ? atomicAdd(splatWords[0], 1u) : ~0u;
            if (found != 0u) splatWords[SPLAT_WORDS_FIRST + slot] = uint(group.x) | uint(group.y) << 10 | uint(group.z) << 20;
        }
        barrier();
        if (slot < uint(params.splat.z) && index < 32u) splatWords[boxesFirst + slot * 32u + index] = boxes[2u * index] | boxes[2u * index + 1u] << 16;
        return;
    }
    if (kMode == 2) {
        int level;
        ivec4 rect;
        float distance;
        if (occupied) cellTiles(cell, index, level, rect, distance);
        return;
    }
    int level = 0;
    ivec4 rect = ivec4(0);
    float distance = 0.0;
    bool writes = occupied && cellTiles(cell, index, level, rect, distance);
    cellRect[index] = rect;
    cellLevel[index] = level;
    cellDistance[index] = distance;
    tilesThrough[index] = writes ? uint((rect.z - rect.x + 1) * (rect.w - rect.y + 1)) : 0u;
    if (writes) atomicOr(groupLevels, 1u << level);
    barrier();
    if (index == 0u && groupLevels != 0u) atomicOr(tileStarts[params.splat.y + 1], groupLevels);
    for (uint offset = 1u; offset < 64u; offset <<= 1) {
        uint before = index >= offset ? tilesThrough[index - offset] : 0u;
        barrier();
        tilesThrough[index] += before;
        barrier();
    }
    // Item k of the group's writes belongs to the first cell whose running sum passes k; it writes
    // the cell's box's distance into one tile. (Where each tile's cone of rays could first meet the
    // box, coneEntry per tile, saved a few percent of the iterations but made the pass twice as long:
    // docs/benchmark-history.md.)
    uint total = tilesThrough[kSplatCells - 1];
    for (uint item = index; item < total; item += 64u) {
        uint owner = 0u;
        for (uint step = 32u; step > 0u; step >>= 1)
            if (tilesThrough[owner + step - 1u] <= item) owner += step;
        uint k = item - (owner > 0u ? tilesThrough[owner - 1u] : 0u);
        ivec4 r = cellRect[owner];
        int width = r.z - r.x + 1;
        ivec2 tile = r.xy + ivec2(int(k) % width, int(k) / width);
        ivec4 L = params.splatLevels[cellLevel[owner]];
        atomicMin(tileStarts[L.z + tile.y * L.x + tile.x], floatBitsToUint(cellDistance[owner]));
    }
}
