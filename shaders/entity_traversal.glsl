// Entity volumes in the shared pools, the BVH over them, and traceScene: the closest (or any) hit
// among the world and all entities. Expects traversal.glsl and the bindings `entities`
// (EntityRecord[]), `bvhNodes` (BvhNode[]), `bvhEntities` (int[]), `entityVoxels` (uint[]) and
// `entityCounts` (uint[]), and the entity/node counts as ENTITY_COUNT and BVH_NODE_COUNT.
//
// Each ray enters an entity in that entity's local space (rotation is orthonormal, so distances
// along the ray are the same in both spaces) and runs the exact DDA there: rotated entities are as
// exact as the axis-aligned world.

uint entityCount(int entity, int level, ivec3 voxel)
{
    EntityRecord e = entities[entity];
    int shift = e.data.z + level;
    ivec3 dims = (e.size.xyz + ((1 << shift) - 1)) >> shift;
    ivec3 c = voxel >> shift;
    int offset = e.levelOffsets[level >> 2][level & 3];
    return entityCounts[e.data.y + offset + c.x + dims.x * (c.y + dims.y * c.z)];
}

uint entityVoxel(int entity, ivec3 voxel)
{
    EntityRecord e = entities[entity];
    int index = e.data.x + voxel.x + e.size.x * (voxel.y + e.size.y * voxel.z);
    return (entityVoxels[index >> 2] >> ((index & 3) * 8)) & 0xffu;
}

#define TRACE_FUNCTION traceEntity
#define TRACE_EXTRA_PARAMS , int entity
#define TRACE_SIZE entities[entity].size.xyz
#define TRACE_LEVELS entities[entity].size.w
#define TRACE_LEAF_SHIFT entities[entity].data.z
#define TRACE_START_LEVEL 99
#define TRACE_COUNT(level, voxel) entityCount(entity, level, voxel)
#define TRACE_VOXEL(voxel) entityVoxel(entity, voxel)
#include "traversal_body.glsl"

struct SceneHit {
    TraceResult r;       // in the hit volume's space (world or entity local)
    int entity;          // -1: the world
    vec3 normal;         // world-space face normal
    uint steps;          // all traversal iterations, world and entities
};

vec3 entityToLocalPoint(int entity, vec3 p)
{
    EntityRecord e = entities[entity];
    return vec3(dot(e.worldToLocal[0].xyz, p), dot(e.worldToLocal[1].xyz, p), dot(e.worldToLocal[2].xyz, p)) +
           vec3(e.worldToLocal[0].w, e.worldToLocal[1].w, e.worldToLocal[2].w);
}

vec3 entityToLocalDirection(int entity, vec3 d)
{
    EntityRecord e = entities[entity];
    return vec3(dot(e.worldToLocal[0].xyz, d), dot(e.worldToLocal[1].xyz, d), dot(e.worldToLocal[2].xyz, d));
}

vec3 entityToWorldDirection(int entity, vec3 d)
{
    EntityRecord e = entities[entity];
    return vec3(dot(e.localToWorld[0].xyz, d), dot(e.localToWorld[1].xyz, d), dot(e.localToWorld[2].xyz, d));
}

bool hitsBox(vec3 o, vec3 invD, vec3 lo, vec3 hi, float tBest)
{
    vec3 t0 = (lo - o) * invD, t1 = (hi - o) * invD;
    vec3 tn = min(t0, t1), tf = max(t0, t1);
    float a = max(max(tn.x, tn.y), max(tn.z, 0.0));
    float b = min(min(tf.x, tf.y), tf.z);
    return a <= b && a < tBest;
}

// Closest hit (or, with anyHit, the first found) from o along unit d. A secondary ray that leaves a
// surface passes where it came from: startEntity (-1 world) and the empty cell `start` in that
// volume's space, so it never re-hits its own voxel.
SceneHit traceScene(vec3 o, vec3 d, bool secondary, int startEntity, ivec3 start, bool useOctree, bool anyHit)
{
    SceneHit best;
    best.r = traceVolume(o, d, 0.0, kHuge, secondary && startEntity < 0, start, useOctree);
    best.entity = -1;
    best.steps = best.r.steps;
    best.normal = best.r.hit ? faceNormal(best.r, d) : vec3(0.0);
    float tBest = best.r.hit ? best.r.t : kHuge;
    if ((anyHit && best.r.hit) || ENTITY_COUNT == 0) return best;

    vec3 invD = safeInverse(d);
    int stack[BVH_STACK_SIZE];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        BvhNode node = bvhNodes[stack[--top]];
        best.steps++;
        if (!hitsBox(o, invD, node.boundsMin.xyz, node.boundsMax.xyz, tBest)) continue;
        int first = floatBitsToInt(node.boundsMin.w);
        int count = floatBitsToInt(node.boundsMax.w);
        if (count == 0) {
            if (top + 2 <= BVH_STACK_SIZE) {
                stack[top++] = first + 1;
                stack[top++] = first;
            }
            continue;
        }
        for (int i = 0; i < count; ++i) {
            int entity = bvhEntities[first + i];
            vec3 localO = entityToLocalPoint(entity, o);
            vec3 localD = entityToLocalDirection(entity, d);
            bool fromHere = secondary && entity == startEntity;
            TraceResult r = traceEntity(localO, localD, 0.0, tBest, fromHere, start, true, entity);
            best.steps += r.steps;
            if (r.hit && r.t < tBest) {
                tBest = r.t;
                best.r = r;
                best.entity = entity;
                best.normal = entityToWorldDirection(entity, faceNormal(r, localD));
                if (anyHit) return best;
            }
        }
    }
    return best;
}
