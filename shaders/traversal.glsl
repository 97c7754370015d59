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

#include "ray_math.glsl"

TraceResult noHit()
{
    TraceResult r;
    r.hit = false;
    r.t = kHuge;
    r.voxel = ivec3(0);
    r.previous = ivec3(-1);
    r.axis = -1;
    r.material = 0u;
    r.steps = 0u;
    return r;
}

// Where a trace of a volume [0, size) begins: in `start` for rays that start inside (callers pass the
// empty cell next to a hit face), otherwise where the ray enters the volume at or after t, the voxel
// forced onto the entry face (axis: its axis, -1 if the ray starts inside the volume). Clips tEnd to
// the exit. False when the ray misses.
bool beginTrace(vec3 o, vec3 d, vec3 invD, ivec3 size, bool startInside, ivec3 start, inout float t, inout float tEnd, out ivec3 voxel,
                out int axis)
{
    axis = -1;
    if (startInside) {
        voxel = start;
        return all(greaterThanEqual(voxel, ivec3(0))) && all(lessThan(voxel, size));
    }
    vec3 t0 = (vec3(0.0) - o) * invD;
    vec3 t1 = (vec3(size) - o) * invD;
    vec3 tNear = min(t0, t1), tFar = max(t0, t1);
    float tEnter = max(max(tNear.x, tNear.y), tNear.z);
    float tExit = min(min(tFar.x, tFar.y), tFar.z);
    if (tEnter > tExit || tExit < t) return false;
    if (tEnter > t) {
        t = tEnter;
        axis = tEnter == tNear.x ? 0 : (tEnter == tNear.y ? 1 : 2);
    }
    tEnd = min(tEnd, tExit);
    voxel = clamp(ivec3(floor(o + d * t)), ivec3(0), size - 1);
    if (axis >= 0) voxel[axis] = d[axis] < 0.0 ? size[axis] - 1 : 0;
    return true;
}

// The hit on entering solid `voxel` across `axis` (-1: the ray started in it); `previous` is the
// empty cell it came from.
TraceResult solidHit(TraceResult r, float t, ivec3 voxel, int axis, ivec3 stepDir, uint material)
{
    r.hit = true;
    r.t = t;
    r.voxel = voxel;
    r.previous = voxel;
    if (axis >= 0) r.previous[axis] -= stepDir[axis];
    r.axis = axis;
    r.material = material;
    return r;
}

// Where the level table is read from. Rays of one warp sit at different levels, and a divergent
// index into a uniform block serialises on the constant cache, so an includer may point
// OCTREE_LEVEL at a copy in shared memory (the raycaster does so for the occupancy table, whose
// walk is in world_traversal.glsl).
#ifndef OCTREE_LEVEL
#define OCTREE_LEVEL(level) OCTREE.levels[level]
#endif

uint octreeCount(int level, ivec3 voxel)
{
    ivec4 L = OCTREE_LEVEL(level);
    ivec3 c = voxel >> (OCTREE.leaf.x + level);
    return octreeCounts[L.w + c.x + L.x * (c.y + L.y * c.z)];
}

#define TRACE_FUNCTION traceVolume
#define TRACE_EXTRA_PARAMS
#define TRACE_SIZE OCTREE.volume.xyz
#define TRACE_LEVELS OCTREE.volume.w
#define TRACE_LEAF_SHIFT OCTREE.leaf.x
#define TRACE_START_LEVEL OCTREE.leaf.z
#define TRACE_COUNT(level, voxel) octreeCount(level, voxel)
// The raycaster reads the world through the texture path (sampled image); edit and pick passes
// through a storage image.
#ifndef WORLD_VOXEL
#define WORLD_VOXEL(voxel) imageLoad(worldVolume, voxel).r
#endif
#define TRACE_VOXEL(voxel) WORLD_VOXEL(voxel)
#include "traversal_body.glsl"

// The hit face's normal as a code (2 * axis, + 1 where it points along +axis): the entry face, or
// for a ray that started inside its voxel the face its dominant axis faces.
int faceNormalCode(TraceResult r, vec3 d)
{
    vec3 a = abs(d);
    int k = r.axis >= 0 ? r.axis : (a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2));
    return 2 * k + (d[k] < 0.0 ? 1 : 0);
}

vec3 codeNormal(int code)
{
    vec3 n = vec3(0.0);
    n[code >> 1] = (code & 1) != 0 ? 1.0 : -1.0;
    return n;
}

vec3 faceNormal(TraceResult r, vec3 d) { return codeNormal(faceNormalCode(r, d)); }
