// Entity volumes in the shared pools, the BVH over them, and traceScene: the closest (or any) hit
// among the world and all entities. Expects traversal.glsl and the bindings `entities`
// (EntityRecord[]), `bvhNodes` (BvhNode[]), `bvhEntities` (int[]), `entityVoxels` (uint[]),
// `entityCounts` (uint[]) and `tileEntities` (int[]), and the entity/node counts as ENTITY_COUNT and
// BVH_NODE_COUNT, and ENTITIES_FIRST (0 or 1, see traceScene).
//
// Each ray enters an entity in that entity's local space (rotation is orthonormal, so distances
// along the ray are the same in both spaces) and runs the exact DDA there: rotated entities are as
// exact as the axis-aligned world.

// The DDA's view of one entity comes in as parameters, loaded from its record once per entity, all
// but the count levels' offsets: those are read from the record where a level is tested. Eight
// offsets held through the walk cost more registers than the reads cost (H100, 1,000 entities at 4K,
// shadows: 1.94 against 2.03 ms; with a reflection 3.69 against 3.78).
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

// Whether the world walk may jump (traceScene); the includer's compile-time choice, so variants that
// never do (no surface splat, the mirror pass) carry none of its code.
#ifndef WORLD_JUMPS
#define WORLD_JUMPS false
#endif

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

// Closest hit (or, with anyHit, the first found) from o along unit d. A secondary ray that leaves a
// surface passes where it came from: startEntity (-1 world) and the empty cell `start` in that
// volume's space, so it never re-hits its own voxel. The world is searched from worldStart on (the
// beam pass proves it empty before) up to worldEnd (the sun height map proves it empty after; < 0:
// not at all), starting at occupancy level worldLevel (-1: the default); a walk that passes
// worldJump.x without a hit goes on from worldJump.y at level 0 (the caller knows the stretch between
// holds nothing; worldJump.y > worldEnd: it ends there; vec2(kHuge): no jump);
// entities from 0, from a list of candidates when tileList >= 0 (in `tileEntities`, voxel_types.h:
// for closest-hit rays a beam tile's, the entities its cone meets nearest first with a lower bound of
// their hit distances; for shadow rays their sun grid cell's, tested before the world) and through the
// BVH otherwise.
SceneHit traceScene(vec3 o, vec3 d, float worldStart, float worldEnd, int worldLevel, vec2 worldJump, int tileList, bool secondary, int startEntity, ivec3 start,
                    bool useOctree, bool anyHit)
{
    SceneHit best;
    best.r = noHit();
    best.entity = -1;
    best.steps = 0u;
    best.normal = vec3(0.0);
    best.normalCode = 0;
    float tBest = kHuge;
    int listed = tileList >= 0 && ENTITY_COUNT > 0 ? tileEntities[tileList] : -1;
    bool fromList = listed >= 0 && listed <= (anyHit ? SUN_LIST_CAPACITY : TILE_LIST_CAPACITY);
    // A tile list's entity whose entry bound lies at or beyond the closest hit so far cannot be hit
    // closer, and neither can any after it.
    int entryBounds = tileList + 1 + TILE_LIST_CAPACITY;
    // Closest-hit rays with a list (primary rays) may take its entities first (ENTITIES_FIRST): then
    // the world walk ends at the nearest entity hit, and pixels an entity covers skip the ground
    // behind it. The world wins ties either way, so both orders give the same hit.
    bool entitiesFirst = ENTITIES_FIRST != 0 && fromList && !anyHit;
    if (entitiesFirst) {
        for (int i = 0; i < listed && intBitsToFloat(tileEntities[entryBounds + i]) < tBest; ++i)
            traceOneEntity(tileEntities[tileList + 1 + i], o, d, secondary, startEntity, start, false, best, tBest);
        worldEnd = min(worldEnd, tBest);
    }
    // Shadow rays: any entity hit ends the ray, so their cell's entities go before the world walk
    // (H100, 1,000 entities at 4K with shadows: 1.57 against 1.60 ms).
    bool shadowList = fromList && anyHit;
    if (shadowList) {
        for (int i = 0; i < listed; ++i)
            if (traceOneEntity(tileEntities[tileList + 1 + i], o, d, secondary, startEntity, start, true, best, tBest)) return best;
    }
    bool inWorld = secondary && startEntity < 0;
    // The world through its occupancy pyramid; plain mode (no acceleration) by the voxel DDA alone.
    TraceResult world = noHit();
    if (worldEnd >= 0.0 && worldEnd >= worldStart) {
        if (useOctree) {
            // A jump is a second walk from worldJump.y at level 0, where the first from the camera
            // passed worldJump.x without a hit. Both are one call site in a loop: a check inside the
            // walk's step cost an H100 12% of its 4K primary pass, a second inlined walk its code size.
            float from = worldStart, end = WORLD_JUMPS ? min(worldEnd, worldJump.x) : worldEnd;
            int level = worldLevel;
            for (;;) {
                uint steps = world.steps;
                world = traceWorld(o, d, from, end, inWorld, start, level);
                world.steps += steps;
                if (!WORLD_JUMPS || world.hit || end >= worldEnd || worldJump.y > worldEnd) break;
                from = worldJump.y;
                end = worldEnd;
                level = 0;
            }
        } else {
            world = traceVolume(o, d, worldStart, worldEnd, inWorld, start, false, -1);
        }
    }
    best.steps += world.steps;
    if (world.hit && world.t <= tBest) {
        best.r = world;
        best.entity = -1;
        best.normalCode = faceNormalCode(world, d);
        best.normal = codeNormal(best.normalCode);
        tBest = world.t;
    }
    if (entitiesFirst || shadowList || (anyHit && best.r.hit) || ENTITY_COUNT == 0) return best;
    if (fromList) {
        for (int i = 0; i < listed && intBitsToFloat(tileEntities[entryBounds + i]) < tBest; ++i)
            traceOneEntity(tileEntities[tileList + 1 + i], o, d, secondary, startEntity, start, false, best, tBest);
        return best;
    }

    // Ordered walk: of two hit children the nearer is entered now and the farther pushed with its
    // entry distance, so subtrees behind the closest hit so far are skipped without a fetch.
    vec3 invD = safeInverse(d);
    int stackLink[BVH_STACK_SIZE];
    float stackEntry[BVH_STACK_SIZE];
    int top = 0;
    int link = 0; // the root
    for (;;) {
        if (link >= 0) {
            BvhNode node = bvhNodes[link];
            best.steps++;
            float t0 = boxEntry(o, invD, node.min0.xyz, node.max0.xyz);
            float t1 = boxEntry(o, invD, node.min1.xyz, node.max1.xyz);
            int link0 = floatBitsToInt(node.min0.w), link1 = floatBitsToInt(node.min1.w);
            bool hit0 = t0 < tBest, hit1 = t1 < tBest;
            if (hit0 && hit1) {
                bool swap = t1 < t0;
                // The build bounds the depth by the stack size, so this guard never drops a child.
                if (top < BVH_STACK_SIZE) {
                    stackLink[top] = swap ? link0 : link1;
                    stackEntry[top] = max(t0, t1);
                    top++;
                }
                link = swap ? link1 : link0;
                continue;
            }
            if (hit0 || hit1) {
                link = hit0 ? link0 : link1;
                continue;
            }
        } else {
            int packed = ~link;
            int first = packed >> BVH_LEAF_COUNT_BITS;
            int count = packed & ((1 << BVH_LEAF_COUNT_BITS) - 1);
            for (int i = 0; i < count; ++i)
                if (traceOneEntity(bvhEntities[first + i], o, d, secondary, startEntity, start, anyHit, best, tBest)) return best;
        }
        // Next: the nearest pending subtree that may still hold a closer hit.
        for (;;) {
            if (top == 0) return best;
            --top;
            if (stackEntry[top] < tBest) break;
        }
        link = stackLink[top];
    }
    return best;
}
