// Beam pre-pass: per beam tile (params.beam.x x params.beam.x raycast workgroups of RAYCAST_GROUP_X x
// RAYCAST_GROUP_Y pixels; the renderer picks the edge by resolution) a few invocations together
// prove a distance before which no primary ray of the tile can hit the world, so those rays start
// there instead of each walking the empty cells above the ground on its own.
//
// Why it is conservative: every pixel-centre ray of the tile lies in the cone around the tile's
// centre ray c(t) = o + t d with half-angle theta, bounded by the four corner pixels (the cone meets
// the image plane in a convex ellipse, so holding the corners holds the whole tile). A point p of the
// cone whose projection on the axis is tau lies within r = tau tan(theta) of c(tau). A cell's bit in
// the dilated pyramid (BeamPyramid) is clear only when no solid voxel lies in it or in any cell of
// its level next to it, i.e. within one cell edge of it. So while r is smaller than the level's cell
// edge (less a margin for the walk's rounding), the cone has no solid point whose axis point lies in
// a clear cell, and the walk of c(t), with the raycaster's exit-face DDA, passes every clear cell.
// It descends into set cells while the cone is narrower than the finer cells, climbs where it grows
// wider than the current ones, and at a set cell of level 0 (4^3 voxels) proves the axis stretch
// through the cell directly: the cone's points over it lie in the stretch's box grown by the radius,
// so when no solid cell of the occupancy pyramid overlaps that box the walk goes on. It stops at the
// first set cell it cannot prove. After it, the tile's invocations may prove further stretches of the
// axis at once with the same box test (kStretchRounds). Every solid point p the tile's rays can reach
// then has |p - o| >= tau(p) >= the distance it stopped at.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "voxel_types.h"

layout(local_size_x = 64) in;
layout(constant_id = 0) const int kCollectEntities = 0;
// Invocations per tile (1, 2, 4, 8, ... up to 64), each walking one stretch of the tile's axis.
layout(constant_id = 1) const int kSegments = 8;
const float kMargin = 0.1; // voxels, for the walk's rounding
// Level-0 cells the walk may prove with exact box tests where their dilated bit is set. Per device:
// on a GPU the pass lasts as long as its longest walk and stopping at once measured faster (0),
// lavapipe pays for the pixel iterations the tighter start saves (16).
layout(constant_id = 2) const int kRefineCells = 16;
// Rounds of the parallel proof after the walk: in each, every one of a tile's kSegments invocations
// tests one stretch of kStretch voxels of the axis beyond the walk's stop, so a GPU proves eight
// stretches for the latency of one box test (the walk's own proofs are one after another). Per
// device and size (Renderer's constructor); 0: none.
layout(constant_id = 3) const int kStretchRounds = 0;
const float kStretch = 4.0;
// Whether the pass fills the tile queue (voxel_types.h) for the raycast and sky passes.
layout(constant_id = 4) const int kTileQueue = 0;

layout(std140, set = 0, binding = 0) uniform Params { RenderParams params; };
layout(std140, set = 0, binding = 1) uniform Pyramid { BeamPyramid pyramid; };
layout(std430, set = 0, binding = 2) readonly buffer Bits { uint beamBits[]; };
layout(std430, set = 0, binding = 3) writeonly buffer Beams { BeamStart beams[]; };
layout(std430, set = 0, binding = 4) readonly buffer BvhNodes { BvhNode bvhNodes[]; };
layout(std430, set = 0, binding = 5) readonly buffer BvhEntities { int bvhEntities[]; };
layout(std430, set = 0, binding = 6) writeonly buffer TileEntities { int tileEntities[]; };
layout(std430, set = 0, binding = 7) readonly buffer OccupancyWords { uvec2 occupancyWords[]; };
layout(std430, set = 0, binding = 8) readonly buffer EntityRecords { EntityRecord entities[]; };
layout(std430, set = 0, binding = 9) buffer TileQueue { uint tileQueue[]; };

#define OCTREE params.octree
#include "camera_ray.glsl"
#include "occupancy.glsl"
#include "ray_math.glsl"

const int kPad = 4; // the level-0 cell edge: the walk covers the volume grown by one level-0 cell

// Cell -1 .. dims of a level; anything further out is empty.
bool nearSolid(int level, ivec3 cell)
{
    BeamLevel L = pyramid.levels[level];
    ivec3 q = cell + 1;
    if (any(lessThan(q, ivec3(0))) || any(greaterThanEqual(q, L.dims.xyz))) return false;
    uint word = beamBits[L.dims.w + (q.z * L.dims.y + q.y) * L.rowWords.x + (q.x >> 5)];
    return ((word >> (q.x & 31)) & 1u) != 0u;
}

// Bits of the cells [a, b] (0..3 on each axis) of one 4x4x4 group, as the word's two halves (z 0, 1
// and z 2, 3). Without loops: each nibble of `rows` is the x range, repeated for the y range.
uvec2 groupMask(ivec3 a, ivec3 b)
{
    uint row = ((2u << b.x) - (1u << a.x)) & 15u;
    uint rows = row * (((1u << (4 * b.y + 4)) - (1u << (4 * a.y))) / 15u);
    uvec4 layers = uvec4(lessThanEqual(a.zzzz, ivec4(0, 1, 2, 3))) & uvec4(greaterThanEqual(b.zzzz, ivec4(0, 1, 2, 3)));
    return uvec2(rows * (layers.x | (layers.y << 16)), rows * (layers.z | (layers.w << 16)));
}

// Whether a cell of the occupancy pyramid overlapping the voxel-space box [lo, hi] holds a solid
// voxel (cells outside the volume are empty). Tested a word (4^3 cells) at a time, at the finest level
// where the box spans at most kBoxWords words on every axis: a coarser cell's bit is set wherever one
// of its voxels is solid, so the coarser test holds too, and a box test costs a few words at most.
//
// That bound matters on lavapipe: its compiler (gallivm) ends every loop of a shader invocation once
// all loops of the function have run 65,535 iterations between them (a guard against endless loops),
// and the pass then continues as if they had finished. At level 0 alone the sky test of one tile in a
// 1024-wide world ran past it, and a box cut short was taken for empty. A test that did not visit
// all its words answers "may be solid", so no limit of any driver can make it prove a box empty.
const int kBoxWords = 4;
bool anySolidCell(vec3 lo, vec3 hi)
{
    // Clamped before the conversion to integers (the distances may be huge); a box beyond the far
    // faces clamps past the last cell, so it tests none.
    vec3 limit = vec3(OCTREE.volume.xyz) + 4.0;
    ivec3 a = max(ivec3(floor(clamp(lo, vec3(-1.0), limit))) >> 2, ivec3(0));
    ivec3 b = min(ivec3(floor(clamp(hi, vec3(-1.0), limit))) >> 2, ((OCTREE.volume.xyz + 3) >> 2) - 1);
    if (any(greaterThan(a, b))) return false;
    int level = 0;
    int topLevel = params.occupancy.counts.x - 1;
    while (level < topLevel && any(greaterThan((b >> (2 * level + 2)) - (a >> (2 * level + 2)), ivec3(kBoxWords - 1)))) level++;
    a >>= 2 * level;
    b >>= 2 * level;
    ivec4 L = params.occupancy.levels[level];
    ivec3 ga = a >> 2, gb = b >> 2;
    bool solid = false;
    int visited = 0;
    for (int gz = ga.z; gz <= gb.z; ++gz)
        for (int gy = ga.y; gy <= gb.y; ++gy)
            for (int gx = ga.x; gx <= gb.x; ++gx) {
                ivec3 g = ivec3(gx, gy, gz);
                uvec2 word = occupancyWords[occupancyWordIndex(L, g)];
                uvec2 mask = groupMask(max(a - g * 4, ivec3(0)), min(b - g * 4, ivec3(3)));
                solid = solid || ((word.x & mask.x) | (word.y & mask.y)) != 0u;
                visited++;
            }
    ivec3 span = gb - ga + 1;
    return solid || visited != span.x * span.y * span.z;
}

// Whether the cone may hold a solid point whose axis point lies in [ta, tb]: such points lie within
// tb tan(theta) of the axis stretch, so in its box grown by that much (and a margin for rounding).
bool coneStretchMayBeSolid(vec3 o, vec3 d, float tanTheta, float ta, float tb)
{
    vec3 a = o + d * ta, b = o + d * tb;
    float grow = tb * tanTheta + 0.05;
    return anySolidCell(min(a, b) - grow, max(a, b) + grow);
}

// The entities whose boxes the tile's cone meets, so its primary rays test those alone instead of
// each walking the BVH, nearest first (rays that take the entities before the world find their
// closest hit early and skip the rest cheaply; each entity's entry distance goes with it, below which
// none of the tile's rays can hit it, so a ray stops at the first one beyond its hit). The BVH walk
// finds the leaves whose boxes the cone meets; each entity of such a leaf is then tested with its
// own rotated box, in its local space (the rotation keeps distances, so the same grown-box argument
// holds there). More than fit: -1, and the rays walk the BVH. Returns the list's count.
int collectTileEntities(uint tileIndex, vec3 o, vec3 d, float tanTheta)
{
    int base = int(tileIndex) * TILE_LIST_INTS;
    int found = 0;
    int ids[TILE_LIST_CAPACITY];
    float keys[TILE_LIST_CAPACITY];
    if (params.entities.x > 0) {
        vec3 invD = safeInverse(d);
        float cosTheta = inversesqrt(1.0 + tanTheta * tanTheta);
        int stack[BVH_STACK_SIZE];
        int top = 0;
        int link = 0;
        for (;;) {
            if (link >= 0) {
                BvhNode node = bvhNodes[link];
                float t0 = coneEntry(o, invD, tanTheta, node.min0.xyz, node.max0.xyz);
                float t1 = coneEntry(o, invD, tanTheta, node.min1.xyz, node.max1.xyz);
                int link0 = floatBitsToInt(node.min0.w), link1 = floatBitsToInt(node.min1.w);
                bool hit0 = t0 < kHuge, hit1 = t1 < kHuge;
                if (hit0 && hit1 && top < BVH_STACK_SIZE) stack[top++] = link1;
                if (hit0 || hit1) {
                    link = hit0 ? link0 : link1;
                    continue;
                }
            } else {
                int packed = ~link;
                int first = packed >> BVH_LEAF_COUNT_BITS;
                int count = packed & ((1 << BVH_LEAF_COUNT_BITS) - 1);
                for (int i = 0; i < count; ++i) {
                    int entity = bvhEntities[first + i];
                    vec3 localO, localD;
                    rayToEntity(entities[entity].worldToLocal[0], entities[entity].worldToLocal[1], entities[entity].worldToLocal[2], o, d,
                                localO, localD);
                    float key = coneEntry(localO, safeInverse(localD), tanTheta, vec3(0.0), vec3(entities[entity].size.xyz));
                    if (key >= kHuge) continue;
                    // The bounding sphere of its solid voxels (EntityRecord::bounds): the cone misses
                    // it when its centre lies farther than the radius outside the cone's tangent
                    // plane (the cone is convex, so the plane's distance bounds the cone's), and a
                    // ray's hit lies no nearer than the centre's distance less the radius.
                    vec4 sphere = entities[entity].bounds;
                    vec3 oc = sphere.xyz - localO;
                    float along = dot(oc, localD), across = length(oc - along * localD);
                    float margin = 0.01 + 1e-5 * abs(along);
                    if (sphere.w < 0.0 || (across - along * tanTheta) * cosTheta > sphere.w + margin) continue;
                    key = max(key, length(oc) - sphere.w - margin);
                    if (found == TILE_LIST_CAPACITY) {
                        found = -1;
                        break;
                    }
                    // Insertion by entry: equal keys keep the BVH's order.
                    int at = found;
                    while (at > 0 && keys[at - 1] > key) {
                        ids[at] = ids[at - 1];
                        keys[at] = keys[at - 1];
                        at--;
                    }
                    ids[at] = entity;
                    keys[at] = key;
                    found++;
                }
                if (found < 0) break;
            }
            if (top == 0) break;
            link = stack[--top];
        }
    }
    for (int i = 0; i < found; ++i) {
        tileEntities[base + 1 + i] = ids[i];
        tileEntities[base + 1 + TILE_LIST_CAPACITY + i] = floatBitsToInt(keys[i]);
    }
    tileEntities[base] = found;
    return found;
}

// Queues the raycast tiles of beam tile `tile` for the trace pass, or for the sky pass where no
// primary ray of theirs meets anything (one atomic per beam tile).
void queueRaycastTiles(ivec2 tile, bool sky)
{
    ivec2 groups = raycastTiles();
    ivec2 first = tile * params.beam.x;
    ivec2 last = min(first + params.beam.x, groups) - 1;
    uint slot = atomicAdd(tileQueue[sky ? 3 : 0], uint((last.x - first.x + 1) * (last.y - first.y + 1)));
    uint back = uint(TILE_QUEUE_FIRST + groups.x * groups.y) - 1u;
    for (int y = first.y; y <= last.y; ++y)
        for (int x = first.x; x <= last.x; ++x) {
            tileQueue[sky ? back - slot : uint(TILE_QUEUE_FIRST) + slot] = uint(x) | (uint(y) << 16);
            slot++;
        }
}

// Walks the axis through the pyramid from tFrom (starting in `voxel`) to tTo. Returns where it had to
// stop, or kHuge when it proved the whole segment (or left the grown volume).
float walkSegment(vec3 o, vec3 d, vec3 invD, float tanTheta, float tFrom, float tTo, ivec3 voxel, inout uint steps)
{
    ivec3 size = OCTREE.volume.xyz;
    ivec3 lo = ivec3(-kPad), hi = size + kPad;
    ivec3 stepDir = ivec3(d.x < 0.0 ? -1 : 1, d.y < 0.0 ? -1 : 1, d.z < 0.0 ? -1 : 1);
    bvec3 positive = greaterThan(stepDir, ivec3(0));
    float t = tFrom;
    int topLevel = pyramid.totals.z - 1;
    int level = min(topLevel, params.occupancy.counts.z);
    uint maxSteps = uint(4 * (size.x + size.y + size.z) + 256);
    int refined = 0;
    for (uint i = 0u; i < maxSteps; ++i) {
        steps++;
        if (t >= tTo) return kHuge; // the segment is proven
        int shift = 2 + 2 * level;
        ivec3 cell = voxel >> shift; // arithmetic shift: cell -1 for the padding below 0
        ivec3 cellMin = cell << shift;
        ivec3 cellMax = cellMin + ((1 << shift) - 1);
        vec3 face = vec3(mix(cellMin, cellMax + 1, positive));
        vec3 tFace = (face - o) * invD;
        int axis = tFace.x <= tFace.y ? (tFace.x <= tFace.z ? 0 : 2) : (tFace.y <= tFace.z ? 1 : 2);
        float tOut = max(t, tFace[axis]);
        // A level's bits answer for the cone only while it is narrower than that level's cells, up
        // to this cell's far end; further away the walk goes on at coarser levels.
        float radius = tOut * tanTheta;
        if (radius >= float(1 << shift) - kMargin) {
            if (level == topLevel) break;
            level++;
            continue;
        }
        if (nearSolid(level, cell)) {
            if (level > 0 && radius < float(1 << (shift - 2)) - kMargin) {
                level--;
                continue;
            }
            // Level 0: something solid is within one cell edge, but the cone is usually much narrower.
            // The walk goes on where the cone's stretch through this cell, grown by its radius,
            // overlaps no solid cell.
            if (level > 0 || refined >= kRefineCells) return t;
            if (coneStretchMayBeSolid(o, d, tanTheta, t, tOut)) return t;
            refined++;
        }
        t = tOut;
        ivec3 next = clamp(ivec3(floor(o + d * t)), cellMin, cellMax);
        next[axis] = positive[axis] ? cellMax[axis] + 1 : cellMin[axis] - 1;
        if (next[axis] < lo[axis] || next[axis] >= hi[axis]) return kHuge; // left the grown volume: proven
        // Climb one level at a time: near surfaces the coarse cells' bits are set (their dilation is a
        // whole coarse cell), and climbing there only to descend again lengthens the walk, whose
        // longest tile sets the pass's time.
        uvec3 changed = uvec3(voxel ^ next);
        int msb = findMSB(changed.x | changed.y | changed.z);
        level = min(max(level, min(level + 1, (msb - 2) >> 1)), topLevel);
        voxel = next;
    }
    return t; // out of steps or past the top level's reach: what was walked holds
}

shared uint tileStop[64];
shared uint tileSteps[64];
shared uint tileFirstFail[64];

void main()
{
    // kSegments invocations share a tile, each walking one stretch of its axis: the pass's time is its
    // longest chain of dependent fetches, so shorter walks finish sooner.
    uint lane = gl_LocalInvocationIndex;
    uint segment = lane % uint(kSegments), slot = lane / uint(kSegments);
    ivec2 tileSize = ivec2(RAYCAST_GROUP_X, RAYCAST_GROUP_Y) * params.beam.x;
    ivec2 tiles = params.beam.yz;
    uint index = gl_WorkGroupID.x * (64u / uint(kSegments)) + slot;
    bool valid = index < uint(tiles.x * tiles.y);
    ivec2 tile = ivec2(int(index) % tiles.x, int(index) / tiles.x);
    if (segment == 0u) {
        tileStop[slot] = floatBitsToUint(kHuge);
        tileSteps[slot] = 0u;
    }
    barrier();

    ivec2 p0 = tile * tileSize;
    ivec2 p1 = min(p0 + tileSize - 1, params.image.xy - 1);
    vec3 d00 = pixelDirection(p0), d10 = pixelDirection(ivec2(p1.x, p0.y));
    vec3 d01 = pixelDirection(ivec2(p0.x, p1.y)), d11 = pixelDirection(p1);
    vec3 d = normalize(d00 + d10 + d01 + d11);
    float cosTheta = min(min(dot(d, d00), dot(d, d10)), min(dot(d, d01), dot(d, d11)));
    // Inflated a little so the per-pixel directions' own rounding stays inside the cone.
    float tanTheta = sqrt(max(1.0 - cosTheta * cosTheta, 0.0)) / cosTheta * 1.01 + 1e-6;

    vec3 o = params.cameraPosition.xyz;
    int tileEntityCount = 0;
    if (valid && kCollectEntities != 0 && segment == 0u) tileEntityCount = collectTileEntities(index, o, d, tanTheta);
    ivec3 size = OCTREE.volume.xyz;
    // Up to tLeaf the cone is narrower than a level-0 cell; there the padded cells cover every point
    // near the axis, outside the grown volume too.
    float tLeaf = (float(kPad) - kMargin) / tanTheta;
    float farthest = length(max(abs(o), abs(o - vec3(size))));
    float proven = tLeaf >= farthest ? kHuge : tLeaf; // what holds where the walk proves nothing more

    // Walk the centre ray over the volume grown by one level-0 cell.
    vec3 invD = safeInverse(d);
    ivec3 lo = ivec3(-kPad), hi = size + kPad;
    vec3 t0 = (vec3(lo) - o) * invD, t1 = (vec3(hi) - o) * invD;
    vec3 tNear = min(t0, t1), tFar = max(t0, t1);
    float tEnter = max(max(tNear.x, tNear.y), tNear.z);
    float tExit = min(min(tFar.x, tFar.y), tFar.z);
    bool walks = valid && !(tEnter > tExit || tExit < 0.0 || tEnter >= tLeaf);
    uint steps = 0u;
    if (walks) {
        float tBegin = max(tEnter, 0.0);
        float stretch = (tExit - tBegin) / float(kSegments);
        float tFrom = tBegin + stretch * float(segment);
        float tTo = segment + 1u == uint(kSegments) ? tExit : tBegin + stretch * float(segment + 1u);
        ivec3 voxel = clamp(ivec3(floor(o + d * tFrom)), lo, hi - 1);
        if (segment == 0u && tEnter > 0.0) {
            int axis = tEnter == tNear.x ? 0 : (tEnter == tNear.y ? 1 : 2);
            voxel[axis] = d[axis] >= 0.0 ? lo[axis] : hi[axis] - 1;
        }
        float stop = walkSegment(o, d, invD, tanTheta, tFrom, tTo, voxel, steps);
        // Distances are non-negative, so their bits order like the floats.
        if (stop < kHuge) atomicMin(tileStop[slot], floatBitsToUint(stop));
        atomicAdd(tileSteps[slot], steps);
    }
    barrier();
    // The walk stopped at a level-0 cell near something solid, but the cone is usually much narrower
    // than the dilation: stretch k of the axis beyond the stop holds no solid point of the cone when
    // its box grown by the cone's radius at its far end overlaps no solid 4^3 cell. Each invocation
    // proves one stretch; the tile starts at the first it could not prove.
    float walkStop = uintBitsToFloat(tileStop[slot]);
    float refinedStop = walkStop;
    bool proving = valid && walkStop < kHuge; // the same for the tile's invocations
    for (int round = 0; round < kStretchRounds; ++round) { // every invocation takes every barrier
        if (segment == 0u) tileFirstFail[slot] = 0xffffffffu;
        barrier();
        uint k = uint(round * kSegments) + segment;
        if (proving) {
            float ta = walkStop + kStretch * float(k);
            if (coneStretchMayBeSolid(o, d, tanTheta, ta, ta + kStretch)) atomicMin(tileFirstFail[slot], k);
        }
        barrier();
        uint first = tileFirstFail[slot];
        if (proving) {
            refinedStop = walkStop + kStretch * float(min(first, uint((round + 1) * kSegments)));
            proving = first == 0xffffffffu;
        }
        if (round + 1 < kStretchRounds) barrier(); // the next round resets tileFirstFail (uniform: a constant bound)
    }
    if (!valid || segment != 0u) return;
    BeamStart result;
    result.steps = tileSteps[slot];
    // A stop in one stretch is preceded only by proven stretches, so the smallest stop (and the
    // stretches proven beyond it) holds. Without one: proven through the grown volume, and beyond
    // while the cone is narrower than a cell.
    float stop = refinedStop;
    result.t = stop < kHuge ? stop : (!walks || tExit >= farthest ? (walks ? kHuge : proven) : max(tExit, proven));
    // For the queue, a tile is sky only where nothing solid lies in its cone at all. Beyond what the
    // walk proved, solid points have their axis points up to `farthest` (|p - o| bounds it), so box
    // tests of that stretch settle it, in four pieces so that the boxes stay near a diagonal axis
    // (the start stays as proven: the tile's rays miss either way).
    bool sky = result.t >= kHuge;
    if (kTileQueue != 0 && !sky && stop >= kHuge) {
        float piece = (farthest - result.t) * 0.25;
        sky = true;
        int tested = 0; // all four, or the loop was cut short (anySolidCell)
        for (int k = 0; k < 4 && sky; ++k, ++tested) sky = !coneStretchMayBeSolid(o, d, tanTheta, result.t + piece * float(k), k == 3 ? farthest : result.t + piece * float(k + 1));
        sky = sky && tested == 4;
    }
    result.level = stop < kHuge ? 0 : -1;
    beams[index] = result;
    if (kTileQueue != 0) queueRaycastTiles(tile, sky && tileEntityCount == 0);
}
