// One entity volume of the shared pools: its exact DDA in its own local space and the closest-hit
// bookkeeping (SceneHit) that traceScene and the GPU pick share. Expects traversal.glsl and the
// bindings `entities` (EntityRecord[]), `entityVoxels` (uint[]) and `entityCounts` (uint[]).
//
// Each ray enters an entity in that entity's local space (rotation is orthonormal, so distances
// along the ray are the same in both spaces) and runs the exact DDA there: rotated entities are as
// exact as the axis-aligned world.

// The DDA's view of one entity comes in as parameters, loaded from its record once per entity, all
// but the count levels' offsets: those are read from the record where a level is tested. Eight
// offsets held through the walk cost more registers than the reads cost (measured with 1,000
// entities: docs/benchmark-history.md).
uint entityCount(ivec3 size, int leafShift, int levelBase, int level, ivec3 voxel)
{
    int shift = leafShift + level;
    ivec3 dims = (size + ((1 << shift) - 1)) >> shift;
    ivec3 c = voxel >> shift;
    return entityCounts[levelBase + c.x + dims.x * (c.y + dims.y * c.z)];
}

uint entityVoxel(ivec3 size, int firstByte, ivec3 voxel)
{
    int index = firstByte + voxel.x + size.x * (voxel.y + size.y * voxel.z);
    return (entityVoxels[index >> 2] >> ((index & 3) * 8)) & 0xffu;
}

#define TRACE_FUNCTION traceEntity
#define TRACE_EXTRA_PARAMS , ivec4 entitySize, ivec4 entityData, int entityIndex
#define TRACE_SIZE entitySize.xyz
#define TRACE_LEVELS entitySize.w
#define TRACE_LEAF_SHIFT entityData.z
#define TRACE_START_LEVEL entityData.w // below the levels where every cell is occupied (gpu_entities.cpp)
#define TRACE_COUNT(level, voxel) \
    entityCount(entitySize.xyz, entityData.z, entities[entityIndex].levelOffsets[(level) >> 2][(level) & 3] + entityData.y, level, voxel)
#define TRACE_VOXEL(voxel) entityVoxel(entitySize.xyz, entityData.x, voxel)
#include "traversal_body.glsl"

struct SceneHit {
    TraceResult r;       // in the hit volume's space (world or entity local)
    int entity;          // -1: the world
    vec3 normal;         // world-space face normal
    int normalCode;      // the normal in the hit volume's space (faceNormalCode)
    uint steps;          // all traversal iterations, world and entities
};

vec3 entityToWorldDirection(int entity, vec3 d)
{
    return vec3(dot(entities[entity].localToWorld[0].xyz, d), dot(entities[entity].localToWorld[1].xyz, d),
                dot(entities[entity].localToWorld[2].xyz, d));
}

// Whether the DDA can find a hit closer than tBest in the local box [0, size]. The same clip, in the
// same float operations, as the DDA's own (traversal_body.glsl), so rejecting here changes no
// result; it only saves fetching the rest of the record for rays that pass the world box but miss
// the rotated one.
bool entersEntity(vec3 o, vec3 d, vec3 size, float tBest)
{
    vec3 invD = safeInverse(d);
    vec3 t0 = (vec3(0.0) - o) * invD;
    vec3 t1 = (size - o) * invD;
    vec3 tNear = min(t0, t1), tFar = max(t0, t1);
    float tEnter = max(max(max(tNear.x, tNear.y), tNear.z), 0.0);
    float tExit = min(min(tFar.x, tFar.y), tFar.z);
    return tEnter <= tExit && tEnter < tBest;
}

// Traces one entity and keeps its hit in best when closer than tBest. Returns whether an any-hit ray
// is done.
bool traceOneEntity(int entity, vec3 o, vec3 d, bool secondary, int startEntity, ivec3 start, bool anyHit, inout SceneHit best,
                    inout float tBest)
{
    vec3 localO, localD;
    rayToEntity(entities[entity].worldToLocal[0], entities[entity].worldToLocal[1], entities[entity].worldToLocal[2], o, d, localO, localD);
    bool fromHere = secondary && entity == startEntity;
    ivec4 size = entities[entity].size;
    if (!fromHere && !entersEntity(localO, localD, vec3(size.xyz), tBest)) return false;
    // Every solid voxel lies in the entity's bounding sphere, so a ray that misses it cannot hit the
    // entity, and one that meets it walks only from a little before its entry to a little after its
    // exit. The start point then lies outside the sphere, in an empty voxel, as after the beam pass.
    // The perpendicular form keeps the miss distance accurate far from the centre; the margin
    // covers the distances' rounding.
    float tFrom = 0.0, tTo = tBest;
    if (!fromHere) {
        vec4 sphere = entities[entity].bounds;
        vec3 oc = localO - sphere.xyz;
        float along = dot(oc, localD);
        vec3 across = oc - along * localD;
        float h = sphere.w * sphere.w - dot(across, across);
        if (sphere.w < 0.0 || h < 0.0) return false;
        float chord = sqrt(h), margin = 0.05 + 1e-5 * abs(along);
        tFrom = max(0.0, -along - chord - margin);
        tTo = min(tBest, -along + chord + margin);
        if (tFrom > tTo) return false;
    }
    ivec4 data = entities[entity].data;
    TraceResult r = traceEntity(localO, localD, tFrom, tTo, fromHere, start, true, -1, size, data, entity);
    best.steps += r.steps;
    if (r.hit && r.t < tBest) {
        tBest = r.t;
        best.r = r;
        best.entity = entity;
        best.normalCode = faceNormalCode(r, localD);
        best.normal = entityToWorldDirection(entity, codeNormal(best.normalCode));
        return anyHit;
    }
    return false;
}

