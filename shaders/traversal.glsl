// Exact hierarchical DDA over the count octree and the voxel image, shared by the raycaster and the
// pick pass. Expects before inclusion: `worldVolume` (r8ui uimage3D), `octreeCounts` (uint[]) and a
// macro OCTREE naming the OctreeInfo in a uniform block (e.g. `#define OCTREE params.octree`). It is
// read in place: copying the struct into a local would put its dynamically indexed level array in
// slow local memory.
//
// Why it is exact: every step computes the exit distance of the current cell from the cell's integer
// faces and the fixed ray origin (t = (face - o) / d), never by accumulating floats, and the next
// cell is chosen by integers: across the exit face on the exit axis, and on the other axes the cell
// that holds the exit point, clamped into the face just left. So consecutive cells always share a
// face, no cell is skipped, and float error can only choose between cells that touch the ray within
// a few ulps of an edge.

struct TraceResult {
    bool hit;
    float t;          // distance along the (unit) direction to the entry of the hit voxel
    ivec3 voxel;      // hit voxel
    ivec3 previous;   // the empty cell the ray came from (outside the volume if it entered there)
    int axis;         // entry axis, -1 if the ray started inside the hit voxel
    uint material;
    uint steps;       // loop iterations (the heat map)
};

const float kHuge = 1e30;

vec3 safeInverse(vec3 d)
{
    // A zero component becomes a huge finite slope: (face - o) * 1e30 then never wins the min and
    // never produces NaN from 0 * inf.
    return vec3(d.x != 0.0 ? 1.0 / d.x : kHuge, d.y != 0.0 ? 1.0 / d.y : kHuge, d.z != 0.0 ? 1.0 / d.z : kHuge);
}

uint octreeCount(int level, ivec3 voxel)
{
    ivec4 L = OCTREE.levels[level];
    ivec3 c = voxel >> (OCTREE.leaf.x + level);
    return octreeCounts[L.w + c.x + L.x * (c.y + L.y * c.z)];
}

// Traces from origin o along unit direction d for t in [tStart, tEnd]. If startInside, `start` is the
// cell the ray begins in (callers pass the empty neighbour of a hit face so secondary rays never
// re-hit their own voxel); otherwise the ray is clipped against the volume.
TraceResult traceVolume(vec3 o, vec3 d, float tStart, float tEnd, bool startInside, ivec3 start, bool useOctree)
{
    ivec3 size = OCTREE.volume.xyz;
    TraceResult r;
    r.hit = false;
    r.t = kHuge;
    r.voxel = ivec3(0);
    r.previous = ivec3(-1);
    r.axis = -1;
    r.material = 0u;
    r.steps = 0u;

    vec3 invD = safeInverse(d);
    ivec3 stepDir = ivec3(d.x < 0.0 ? -1 : 1, d.y < 0.0 ? -1 : 1, d.z < 0.0 ? -1 : 1);
    bvec3 positive = greaterThan(stepDir, ivec3(0));

    float t = tStart;
    ivec3 voxel;
    int axis = -1;
    if (startInside) {
        voxel = start;
        if (any(lessThan(voxel, ivec3(0))) || any(greaterThanEqual(voxel, size))) return r;
    } else {
        vec3 t0 = (vec3(0.0) - o) * invD;
        vec3 t1 = (vec3(size) - o) * invD;
        vec3 tNear = min(t0, t1), tFar = max(t0, t1);
        float tEnter = max(max(tNear.x, tNear.y), tNear.z);
        float tExit = min(min(tFar.x, tFar.y), tFar.z);
        if (tEnter > tExit || tExit < tStart) return r;
        if (tEnter > tStart) {
            t = tEnter;
            axis = tEnter == tNear.x ? 0 : (tEnter == tNear.y ? 1 : 2);
        }
        tEnd = min(tEnd, tExit);
        voxel = clamp(ivec3(floor(o + d * t)), ivec3(0), size - 1);
        if (axis >= 0) voxel[axis] = positive[axis] ? 0 : size[axis] - 1;
    }
    ivec3 previous = voxel;
    if (axis >= 0) previous[axis] -= stepDir[axis];

    int topLevel = OCTREE.volume.w - 1;
    // Rays start at a middle level (a setting): testing the few top cells, which hold nearly
    // everything, on every ray costs more than the climb rule spends regaining them in open space.
    int level = useOctree ? min(topLevel, OCTREE.leaf.z) : -1;
    int leafShift = OCTREE.leaf.x;
    uint maxSteps = uint(4 * (size.x + size.y + size.z) + 64);

    for (uint i = 0u; i < maxSteps; ++i) {
        r.steps++;
        bool empty;
        uint material = 0u;
        if (level >= 0) {
            empty = octreeCount(level, voxel) == 0u;
        } else {
            material = imageLoad(worldVolume, voxel).r;
            empty = material == 0u;
        }
        if (!empty) {
            if (level >= 0) {
                // Descend one level without moving along the ray. (Jumping straight to the leaf was
                // measured: more iterations, since the climb rule then re-tests the levels above.)
                level--;
                continue;
            }
            r.hit = true;
            r.t = t;
            r.voxel = voxel;
            r.previous = previous;
            r.axis = axis;
            r.material = material;
            return r;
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
        ivec3 next = clamp(ivec3(floor(o + d * t)), cellMin, cellMax);
        next[axis] = positive[axis] ? cellMax[axis] + 1 : cellMin[axis] - 1;
        if (next[axis] < 0 || next[axis] >= size[axis]) return r;
        if (useOctree) {
            // Climb to the coarsest level whose cell changed: it may be empty as a whole.
            ivec3 changed = voxel ^ next;
            int msb = findMSB(changed.x | changed.y | changed.z);
            level = min(max(level, msb - leafShift), topLevel);
        }
        // Cells left at coarse levels are empty, so the voxel before `next` on the exit axis is empty.
        previous = next;
        previous[axis] -= stepDir[axis];
        voxel = next;
    }
    return r;
}

vec3 faceNormal(TraceResult r, vec3 d)
{
    if (r.axis >= 0) {
        vec3 n = vec3(0.0);
        n[r.axis] = d[r.axis] < 0.0 ? 1.0 : -1.0;
        return n;
    }
    vec3 a = abs(d);
    int k = a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
    vec3 n = vec3(0.0);
    n[k] = d[k] < 0.0 ? 1.0 : -1.0;
    return n;
}
