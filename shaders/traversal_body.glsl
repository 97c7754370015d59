// The hierarchical DDA itself, written once and instantiated per volume kind (the world's image,
// entity volumes in the shared pool) by macros, since GLSL has neither templates nor function
// pointers. The includer defines:
//   TRACE_FUNCTION            name of the generated function
//   TRACE_EXTRA_PARAMS        extra parameters, starting with a comma (or empty)
//   TRACE_SIZE                ivec3 volume size
//   TRACE_LEVELS              count-octree level count
//   TRACE_LEAF_SHIFT          log2 of the leaf edge
//   TRACE_START_LEVEL         level rays start at unless the caller names one
//   TRACE_COUNT(level, voxel) solid count of the level-`level` cell holding voxel
//   TRACE_VOXEL(voxel)        material of a voxel
// and gets TRACE_FUNCTION(o, d, tStart, tEnd, startInside, start, useOctree, startLevel TRACE_EXTRA_PARAMS).

// Traces from origin o along unit direction d for t in [tStart, tEnd]. If startInside, `start` is the
// cell the ray begins in (callers pass the empty neighbour of a hit face so secondary rays never
// re-hit their own voxel); otherwise the ray is clipped against the volume. startLevel < 0 starts at
// TRACE_START_LEVEL; rays that begin next to surfaces (after the beam pass) do better lower.
TraceResult TRACE_FUNCTION(vec3 o, vec3 d, float tStart, float tEnd, bool startInside, ivec3 start, bool useOctree, int startLevel TRACE_EXTRA_PARAMS)
{
    ivec3 size = TRACE_SIZE;
    TraceResult r = noHit();
    vec3 invD = safeInverse(d);
    ivec3 stepDir = ivec3(d.x < 0.0 ? -1 : 1, d.y < 0.0 ? -1 : 1, d.z < 0.0 ? -1 : 1);
    bvec3 positive = greaterThan(stepDir, ivec3(0));

    float t = tStart;
    ivec3 voxel;
    int axis;
    if (!beginTrace(o, d, invD, size, startInside, start, t, tEnd, voxel, axis)) return r;
    int topLevel = TRACE_LEVELS - 1;
    // Rays start at a middle level (a setting): testing the few top cells, which hold nearly
    // everything, on every ray costs more than the climb rule spends regaining them in open space.
    int level = useOctree ? min(topLevel, startLevel >= 0 ? startLevel : TRACE_START_LEVEL) : -1;
    int leafShift = TRACE_LEAF_SHIFT;
    uint maxSteps = uint(4 * (size.x + size.y + size.z) + 64);

    for (uint i = 0u; i < maxSteps; ++i) {
        r.steps++;
        if (level >= 0) {
            if (TRACE_COUNT(level, voxel) != 0u) {
                // Descend one level without moving along the ray. (Jumping straight to the leaf was
                // measured: more iterations, since the climb rule then re-tests the levels above.)
                level--;
                continue;
            }
        } else {
            uint material = TRACE_VOXEL(voxel);
            if (material != 0u) return solidHit(r, t, voxel, axis, stepDir, material);
        }
        // Leave the empty cell of this level.
        int shift = level < 0 ? 0 : leafShift + level;
        ivec3 cellMin = (voxel >> shift) << shift;
        ivec3 cellMax = cellMin + ((1 << shift) - 1);
        vec3 face = vec3(mix(cellMin, cellMax + 1, positive));
        vec3 tFace = (face - o) * invD;
        axis = tFace.x <= tFace.y ? (tFace.x <= tFace.z ? 0 : 2) : (tFace.y <= tFace.z ? 1 : 2);
        t = max(t, tFace[axis]);
        if (t > tEnd) return r;
        // The voxel of the exit point, clamped into the face just left, then across it (a voxel's
        // neighbour is known without the exit point).
        ivec3 next = level < 0 ? voxel : clamp(ivec3(floor(o + d * t)), cellMin, cellMax);
        next[axis] = positive[axis] ? cellMax[axis] + 1 : cellMin[axis] - 1;
        if (next[axis] < 0 || next[axis] >= size[axis]) return r;
        if (useOctree) {
            // Climb to the coarsest level whose cell changed: it may be empty as a whole.
            ivec3 changed = voxel ^ next;
            int msb = findMSB(changed.x | changed.y | changed.z);
            level = min(max(level, msb - leafShift), topLevel);
        }
        voxel = next;
    }
    return r;
}

#undef TRACE_FUNCTION
#undef TRACE_EXTRA_PARAMS
#undef TRACE_SIZE
#undef TRACE_LEVELS
#undef TRACE_LEAF_SHIFT
#undef TRACE_START_LEVEL
#undef TRACE_COUNT
#undef TRACE_VOXEL
