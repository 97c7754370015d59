// The BVH over the entity volumes and traceScene: the closest (or any) hit among the world and all
// entities. Expects traversal.glsl and the bindings `entities` (EntityRecord[]), `bvhNodes`
// (BvhNode[]), `bvhEntities` (int[]), `entityVoxels` (uint[]), `entityCounts` (uint[]) and
// `tileEntities` (int[]), and the entity/node counts as ENTITY_COUNT and BVH_NODE_COUNT, and
// ENTITIES_FIRST (0 or 1, see traceScene). One entity's walk is entity_trace.glsl's.

#include "entity_trace.glsl"

// Whether the world walk may jump (traceScene); the includer's compile-time choice, so variants that
// never do (no surface splat, the mirror pass) carry none of its code.
#ifndef WORLD_JUMPS
#define WORLD_JUMPS false
#endif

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
    // (measured: docs/benchmark-history.md).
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
            // walk's step costs every step of every ray, a second inlined walk doubles its code.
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
