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
// the coarse levels, measured 20-30% slower over this pyramid on an H100.)

#include "occupancy.glsl"

#ifndef OCCUPANCY_LEVEL
#define OCCUPANCY_LEVEL(level) OCCUPANCY.levels[level]
#endif

// Traces from o along unit d for t in [tStart, tEnd] like traversal_body.glsl's functions (same
// TraceResult, same `start` rule for rays that leave a surface). startLevel < 0: the pyramid's start
// level, or the voxel level for rays that start inside (they leave a surface, so every cell above
// them is occupied and would only be descended through).
TraceResult traceWorld(vec3 o, vec3 d, float tStart, float tEnd, bool startInside, ivec3 start, int startLevel)
{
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
    vec3 tMax = (vec3((cell + ahead) << shift) - o) * invD;
    uint maxSteps = uint(4 * (size.x + size.y + size.z) + 64);
    ivec4 wordKey = ivec4(-1); // group and level of the word in `word`
    uvec2 word = uvec2(0u);

    for (uint i = 0u; i < maxSteps; ++i) {
        r.steps++;
        if (level >= 0) {
            ivec4 key = ivec4(cell >> 2, level);
            if (any(notEqual(key, wordKey))) {
                word = occupancyWords[occupancyWordIndex(OCCUPANCY_LEVEL(level), key.xyz)];
                wordKey = key;
            }
            if (occupancyBit(word, cell)) {
                // Descend into the child holding the ray's point at t, without moving along the ray.
                level--;
                shift -= 2;
                cell = clamp(ivec3(floor(o + d * t)) >> shift, cell << 2, (cell << 2) + 3);
                tMax = (vec3((cell + ahead) << shift) - o) * invD;
                continue;
            }
        } else {
            uint material = WORLD_VOXEL(cell);
            if (material != 0u) return solidHit(r, t, cell, axis, stepDir, material);
        }
        axis = tMax.x <= tMax.y ? (tMax.x <= tMax.z ? 0 : 2) : (tMax.y <= tMax.z ? 1 : 2);
        t = max(t, tMax[axis]);
        if (t > tEnd) return r;
        int before = cell[axis];
        int after = before + stepDir[axis];
        cell[axis] = after;
        if (after < 0 || (after << shift) >= size[axis]) return r;
        // Climb to the coarsest level whose cell changed (a level-k cell changes with bit 2k of the
        // level's coordinate): it may be empty as a whole.
        int climb = min(findMSB(before ^ after) >> 1, topLevel - level);
        if (climb > 0) {
            level += climb;
            shift += 2 * climb;
            cell >>= 2 * climb;
            tMax = (vec3((cell + ahead) << shift) - o) * invD;
        } else {
            tMax[axis] = (float((after + ahead[axis]) << shift) - o[axis]) * invD[axis];
        }
    }
    return r;
}
