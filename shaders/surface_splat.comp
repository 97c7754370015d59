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
// hold; +inf: it meets none there. With bins (opt-in, Renderer::setSplatBins) a box goes into each
// level-0 tile's bin instead, which keeps the tile's nearest boxes (voxel_types.h); only those past
// its capacity write the tile, and the raycast bounds each ray by its exact entry into the boxes of
// its bin besides. (Session 18, thesis camera at 4K, the GPUs' walk: 2.97 iterations per pixel with
// 8 boxes a bin, 3.12 with 4, 4.93 with none; the first boxes to come instead of the nearest: 3.58
// with 8. But an H200's frame: 0.571 ms with 8, 0.468 with 4, 0.423 with none; the bins' insertions
// made this pass 0.21 ms against 0.04. Session 19's batched insertions still lose: H100, 4K, 0.474
// ms with 2 boxes against 0.446 with none.)
// (Writing the near cells' distances into every tile instead, as this pass first did, gave nothing
// for a camera a few voxels above the ground: its cell's box holds the camera. With the near end,
// lavapipe's count for ground cameras on a terrain: 12-18% fewer iterations; the bench's camera 1.5
// voxels above the thesis scene's valley floor, an H100 at 4K: 0.92 against 1.33 ms. Surface boxes
// instead of whole cells, with the GPU's walk: 4.93 against 6.00 iterations per pixel, thesis camera
// at 4K.)
//
// Why it is conservative: the box is the surface box grown by kMargin, more than the walk's rounding,
// so a box the walk enters where the exact ray only grazes it still counts. The pixel centre of a ray
// that meets the box lies in the convex hull of the box's projection, so in its bounding rectangle,
// moved out here by kRectangleSlack for the projection's rounding. (The hull's own edges, kept per
// cell in shared memory, cut the iterations further, 4.22 per pixel against 4.62 at 4K, but cost
// more than they saved: H200, 4K, the pass 0.082 against 0.058 ms and the frame 0.419 against 0.416
// in builds that differ only in them; see docs/benchmarks.md, session 19.) Boxes crossing the plane
// z = kNear in front of the camera are clipped there: a pixel ray's point at depth z < kNear lies
// within kNear times the corner rays' slope of the camera (nearDistance), so a surface cell's box,
// farther than that, has no such point on any pixel ray.
//
// One workgroup per level-0 word (a group of 4x4x4 cells), one invocation per cell, in three forms
// (kMode): listing the words that hold a surface voxel with their cells' surface boxes (after the
// voxels change), splatting the listed words (an indirect dispatch), and the near end from the words
// around the camera (near cells need not hold a surface voxel). (Before the list, every frame ran a
// workgroup for each word of the world.)
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#extension GL_EXT_control_flow_attributes : require
#include "voxel_types.h"

layout(local_size_x = 64) in;

layout(constant_id = 0) const int kMode = 0; // 0: list the words, 1: splat the listed words, 2: the near end around the camera

layout(std140, set = 0, binding = 0) uniform Params { RenderParams params; };
layout(std430, set = 0, binding = 1) readonly buffer OccupancyWords { uvec2 occupancyWords[]; };
layout(std430, set = 0, binding = 2) buffer TileStarts { uint tileStarts[]; };
layout(std430, set = 0, binding = 2) buffer TileBins { uint64_t tileBins[]; }; // the same buffer, for the bins
layout(std430, set = 0, binding = 3) buffer SplatWords { uint splatWords[]; }; // voxel_types.h
layout(set = 0, binding = 4) uniform utexture3D worldVolume; // kMode 0
layout(std430, set = 0, binding = 5) readonly buffer OctreeCounts { uint octreeCounts[]; }; // kMode 0: the world's count octree
layout(push_constant) uniform NearWords { ivec4 nearWordsFirst; }; // kMode 2: the first word near the camera

#include "camera_ray.glsl"
#include "occupancy.glsl"
#include "splat_boxes.glsl"

const float kMargin = SPLAT_MARGIN;
const float kNear = SPLAT_NEAR_DEPTH;

// The group's word, then its face neighbours' (-x, +x, -y, +y, -z, +z; 0 outside the volume).
shared uvec2 words[7];
// kMode 0: the solid voxels of the word's 16^3 and of the face layers around it, a bit each (18^3
// bits, x fastest, from the voxel at the word's corner minus one); its cells' surface boxes; where
// the list put the word.
//
// Each form sizes only its own shared arrays (the others get one element), since a driver allocates
// every array a shader declares: 4.6 KB more of them for kMode 1 took the list pass from 0.88 to
// 1.55 ms (H100, 512^3).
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
// the writes over all its invocations (a near box spans many tiles, most cells of a word none; an
// H200's 4K pass: 0.040 against 0.050 ms with each cell writing its own).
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
    // The test takes a little more slack than surface_raster.vert's, so that every cell the raster
    // leaves out is near here.
    vec3 cellLo, cellHi;
    splatCellBox(cell, cellLo, cellHi);
    float grow = splatGrowth(cellLo, cellHi);
    if (splatNearCell(cellLo, cellHi, grow, 2e-4)) {
        vec3 nearLo = cellLo - grow, nearHi = cellHi + grow;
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

    // The pixel centres in the rectangle, its edges moved out by kRectangleSlack. (Session 18 took
    // the pixels around it besides, a pixel more each side: with 8x4-pixel tiles many more tiles,
    // none of whose rays meet the box. Thesis camera at 4K, the GPUs' walk: 4.62 iterations per
    // pixel against 4.93; H100, 0.397 against 0.424 ms.)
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
            if (found != 0u) atomicAdd(splatWords[5], 1u); // the raster's instance count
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
    // the cell's box's distance into one tile. At level 0 with bins (voxel_types.h) the box (its
    // list slot and cell) goes into the tile's bin instead, where the raycast takes each ray's exact
    // entry into it: an insertion through the bin's slots, nearest first, each slot keeping the
    // smaller of what it holds and what comes and the larger going on, so that the slots end up
    // holding the bin's nearest boxes in order whatever order the boxes come in; what passes the
    // last slot writes its distance into the tile. An invocation takes its items kBatch at a time
    // and runs their insertions side by side, slot by slot, so that the round trips of their atomics
    // overlap. (Where each tile's cone of rays could first meet the box, coneEntry per tile, saved
    // 5-7% of the primary rays' iterations at the thesis camera and 1% at ground cameras, but made
    // the pass twice as long: an H200's frame took 3.6-4.5% longer at 4K, 6.6% at 1920x1088.)
    const uint kBatch = 4u;
    uint total = tilesThrough[kSplatCells - 1];
    uint capacity = uint(params.splat.w);
    for (uint base = index; base < total; base += 64u * kBatch) {
        uint tileIndex[kBatch], binFirst[kBatch], slots[kBatch];
        uint64_t key[kBatch];
        bool writesTile[kBatch];
        [[unroll]] for (uint j = 0u; j < kBatch; ++j) {
            uint item = base + 64u * j;
            writesTile[j] = false;
            slots[j] = 0u;
            tileIndex[j] = 0u;
            binFirst[j] = 0u;
            key[j] = 0ul;
            if (item >= total) continue;
            uint owner = 0u;
            for (uint step = 32u; step > 0u; step >>= 1)
                if (tilesThrough[owner + step - 1u] <= item) owner += step;
            uint k = item - (owner > 0u ? tilesThrough[owner - 1u] : 0u);
            ivec4 r = cellRect[owner];
            int width = r.z - r.x + 1, level = cellLevel[owner];
            ivec2 tile = r.xy + ivec2(int(k) % width, int(k) / width);
            ivec4 L = params.splatLevels[level];
            uint inLevel = uint(tile.y * L.x + tile.x);
            writesTile[j] = true;
            tileIndex[j] = uint(L.z) + inLevel;
            key[j] = packUint2x32(uvec2(gl_WorkGroupID.x << 6 | owner, floatBitsToUint(cellDistance[owner])));
            // (A key holds 26 bits of the box's list slot; a word listed later than that writes its
            // tiles.) The slots are in ascending order at every moment and only ever decrease, so a
            // key above the last slot's value, however old the read, would pass every slot: it goes
            // to the tile at once.
            if (level == 0 && capacity > 0u && gl_WorkGroupID.x < (1u << 26)) {
                binFirst[j] = splatBinsFirst() + inLevel * capacity;
                if (key[j] <= tileBins[binFirst[j] + capacity - 1u]) slots[j] = capacity;
            }
        }
        for (uint k = 0u; k < capacity; ++k) {
            [[unroll]] for (uint j = 0u; j < kBatch; ++j) {
                if (k >= slots[j]) continue;
                uint64_t held = atomicMin(tileBins[binFirst[j] + k], key[j]);
                if (held == ~0ul) {
                    writesTile[j] = false; // the slot was empty
                    slots[j] = 0u;
                } else {
                    key[j] = max(key[j], held);
                }
            }
        }
        [[unroll]] for (uint j = 0u; j < kBatch; ++j)
            if (writesTile[j]) atomicMin(tileStarts[tileIndex[j]], unpackUint2x32(key[j]).y);
    }
}
