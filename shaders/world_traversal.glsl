// The raycaster's walk through the world: an exact DDA over the occupancy pyramid (a 64-tree of bits,
// see voxel_types.h), then over voxels inside occupied 4^3 cells. Expects traversal.glsl (TraceResult,
// solidHit, WORLD_VOXEL), a buffer `occupancyWords` (uvec2[]) and a macro OCCUPANCY naming the
// OccupancyInfo in a uniform block; OCCUPANCY_LEVEL(k) may point the level table elsewhere.
//
// Each level is two octree levels, and a 64-bit word holds a whole 4x4x4 group of a level's cells,
// so a ray stepping through cells of one group reads nothing: the word stays in registers and a step
// costs a bit test. The ray keeps its cell in the current level's units and, per axis, the distance
// to that cell's exit face (tMax), each computed from the integer face and the fixed origin, never
// accumulated. A step moves one cell on the axis of the nearest face and recomputes that axis alone;
// only a descent rounds the ray's point, to pick the child that holds it. So consecutive cells share
// a face and float error can only choose between cells the ray touches within ulps of an edge, the
// argument of traversal_body.glsl. (That function's exit-point form, which rounds at every step on
// the coarse levels, measured slower over this pyramid on GPUs.)

// The loop comes in two forms that visit the same cells and compute the same distances bit for bit
// (PREDICATED_WORLD_WALK, a specialization constant of the includer, picks one per device):
//  - indexed: the step updates `cell[axis]` and `tMax[axis]` and the word is re-read when the ray's
//    group changes. Fewest operations; what lavapipe runs fastest.
//  - predicated (GPUs): profiled on a CUDA port, the indexed loop is bound by the integer/logic pipe:
//    dynamic indexing becomes chains of selects and predicated constant loads, and the group-key
//    compare runs on every step. Here each axis is updated under its own predicate, the exit faces
//    are kept as floats (integers, exact) so the distances are FP32 work, the bounds test is one
//    unsigned compare per axis against the level's last cell, and the word is read again only when
//    the level changes (a step that leaves the group always climbs). Faster on GPUs, slower on
//    lavapipe.
//
// Lazy climbs (predicated form, GPUs, large images; the render policy's choice): near surfaces a step
// out of a group nearly always climbs one level only to find the parent cell occupied and descend
// again, two iterations that move nothing. The step stays at its level instead when the word says the
// next cell is worth it (see the step). Faster for large images, slower for small ones.
//
// Tried and not kept: descending up to three levels in one iteration, the words of all of them read
// together (fewer iterations, but the lanes of a warp that step pay for the larger descent of those
// that descend); keeping only the exit faces and the shift between iterations (fewer registers,
// slower primary rays); the descent reading its voxel in the same iteration; group climbs at level 0
// only; exit distances as one fma. The figures of all of these are in docs/benchmark-history.md.

#include "occupancy.glsl"

#ifndef PREDICATED_WORLD_WALK
#define PREDICATED_WORLD_WALK 0
#endif

// Whether the predicated form takes lazy climbs (below); the includer's choice per device and image.
#ifndef LAZY_CLIMBS
#define LAZY_CLIMBS 0
#endif

#ifndef OCCUPANCY_LEVEL
#define OCCUPANCY_LEVEL(level) OCCUPANCY.levels[level]
#endif

// Traces from o along unit d for t in [tStart, tEnd] like traversal_body.glsl's functions (same
// TraceResult, same `start` rule for rays that leave a surface). startLevel < 0: the pyramid's start
// level, or the voxel level for rays that start inside (they leave a surface, so every cell above
// them is occupied and would only be descended through).
TraceResult traceWorld(vec3 o, vec3 d, float tStart, float tEnd, bool startInside, ivec3 start, int startLevel)
{
    const bool predicated = PREDICATED_WORLD_WALK != 0;
    ivec3 size = OCTREE.volume.xyz;
    TraceResult r = noHit();
    vec3 invD = safeInverse(d);
    ivec3 stepDir = ivec3(d.x < 0.0 ? -1 : 1, d.y < 0.0 ? -1 : 1, d.z < 0.0 ? -1 : 1);
    ivec3 ahead = ivec3(greaterThan(stepDir, ivec3(0))); // 1 where the exit face is the cell's upper one
    int topLevel = OCCUPANCY.counts.x - 1;

    float t = tStart;
    ivec3 voxel;
    int axis;
    if (!beginTrace(o, d, invD, size, startInside, start, t, tEnd, voxel, axis)) return r;
    int level = startLevel >= 0 ? min(startLevel, topLevel) : (startInside ? -1 : min(topLevel, OCCUPANCY.counts.z));
    int shift = level < 0 ? 0 : 2 + 2 * level;
    ivec3 cell = voxel >> shift;
    uint maxSteps = uint(4 * (size.x + size.y + size.z) + 64);
    // The cell's exit faces as floats (integers times a power of two: exact) and the level's last cell.
    // Both forms recompute them on a level change; the predicated step keeps `face` current, the
    // indexed step updates `tMax[axis]` alone.
    float edge = float(1 << shift);
    vec3 face = vec3(cell + ahead) * edge;
    uvec3 lastCell = uvec3((size - 1) >> shift);
    vec3 tMax = (face - o) * invD;
    ivec4 wordKey = ivec4(-1); // indexed form: group and level of the word in `word`
    const bool lazy = predicated && LAZY_CLIMBS != 0;
    // Lazy rays that start at the voxels hold their level-0 group's word from the start.
    uvec2 word = predicated && (level >= 0 || lazy) ? occupancyWords[occupancyWordIndex(OCCUPANCY_LEVEL(max(level, 0)), voxel >> (4 + 2 * max(level, 0)))]
                                                    : uvec2(0u);

    for (;;) {
        if (++r.steps > maxSteps) return r;
        bool descend = false;
        if (level >= 0) {
            if (!predicated) {
                ivec4 key = ivec4(cell >> 2, level);
                if (any(notEqual(key, wordKey))) {
                    word = occupancyWords[occupancyWordIndex(OCCUPANCY_LEVEL(level), key.xyz)];
                    wordKey = key;
                }
            }
            descend = occupancyBit(word, cell);
        } else {
            uint material = WORLD_VOXEL(cell);
            if (material != 0u) return solidHit(r, t, cell, axis, stepDir, material);
        }
        int climb = -1; // levels the walk moves up; -1: a descent
        if (!descend) {
            if (predicated) {
                bool stepX = tMax.x <= tMax.y && tMax.x <= tMax.z;
                bool stepY = !stepX && tMax.y <= tMax.z;
                bool stepZ = !stepX && !stepY;
                axis = stepX ? 0 : (stepY ? 1 : 2);
                t = max(t, stepX ? tMax.x : (stepY ? tMax.y : tMax.z));
                if (t > tEnd) return r;
                ivec3 before = cell;
                if (stepX) cell.x += stepDir.x;
                if (stepY) cell.y += stepDir.y;
                if (stepZ) cell.z += stepDir.z;
                if (any(greaterThan(uvec3(cell), lastCell))) return r;
                ivec3 changed = before ^ cell;
                climb = min(findMSB(changed.x | changed.y | changed.z) >> 1, topLevel - level);
                // Lazy climbs: a step that leaves its group, but not the group's parent cell, would climb
                // one level only to test that parent and descend again where it holds something, which
                // near surfaces it nearly always does. At the voxels, the level-0 word in registers (read
                // at the descent, or at the start) answers for the next 4^3 cell; at a level, the new
                // group's word is nonzero exactly when its parent cell holds something. Where they say
                // so the ray stays at its level and steps on into the face neighbour; a clear bit or an
                // empty word takes the usual climb. The walk stays exact (consecutive cells share a
                // face), but where a descent would have rounded the ray's point into the cell, on a ray
                // exactly along a voxel face it may take the other of two touching cells.
                if (lazy && climb == 1 && level < 0 && occupancyBit(word, cell >> 2)) climb = 0;
                if (lazy && climb == 1 && level >= 0) {
                    uvec2 next = occupancyWords[occupancyWordIndex(OCCUPANCY_LEVEL(level), cell >> 2)];
                    if ((next.x | next.y) != 0u) {
                        word = next;
                        climb = 0;
                    }
                }
                if (climb <= 0) {
                    if (stepX) face.x += float(stepDir.x) * edge;
                    if (stepY) face.y += float(stepDir.y) * edge;
                    if (stepZ) face.z += float(stepDir.z) * edge;
                    tMax = (face - o) * invD;
                    continue;
                }
            } else {
                axis = tMax.x <= tMax.y ? (tMax.x <= tMax.z ? 0 : 2) : (tMax.y <= tMax.z ? 1 : 2);
                t = max(t, tMax[axis]);
                if (t > tEnd) return r;
                int before = cell[axis];
                int after = before + stepDir[axis];
                cell[axis] = after;
                if (after < 0 || (after << shift) >= size[axis]) return r;
                climb = min(findMSB(before ^ after) >> 1, topLevel - level);
                if (climb <= 0) {
                    tMax[axis] = (float((after + ahead[axis]) << shift) - o[axis]) * invD[axis];
                    continue;
                }
            }
        }

        // A level change. A descent goes into the child holding the ray's point at t, without moving
        // along the ray (and within the volume: the point may round just outside a partial cell at
        // its edge). A climb goes to the coarsest level whose cell changed (a level-k cell changes
        // with bit 2k of the level's coordinate): it may be empty as a whole; the climbed-to cell is
        // in the group the ray descended from, but the word in registers is a finer level's. Both
        // share this one copy of the new cell's faces and distances, so lanes of a warp (or of
        // lavapipe's SIMD vector, which runs every branch) that descend and climb in the same
        // iteration run it once (faster on GPUs at small sizes, fewer instructions on lavapipe:
        // docs/benchmark-history.md).
        ivec3 from = cell;
        level += climb;
        shift += 2 * climb;
        lastCell = uvec3((size - 1) >> shift);
        cell = climb < 0 ? clamp(ivec3(floor(o + d * t)) >> shift, from << 2, min((from << 2) + 3, ivec3(lastCell)))
                         : from >> max(2 * climb, 0);
        edge = float(1 << shift);
        face = vec3(cell + ahead) * edge;
        tMax = (face - o) * invD;
        if (predicated && level >= 0) word = occupancyWords[occupancyWordIndex(OCCUPANCY_LEVEL(level), cell >> 2)];
    }
}
