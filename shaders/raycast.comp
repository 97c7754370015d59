// The frame's main pass: one invocation per pixel traces the primary ray through the count octree and
// the voxel image, then sun shadow rays and mirror bounces. Writes colour, depth (ray distance to the
// first solid voxel, +inf on a miss) and the iteration count (heat map).
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_EXT_control_flow_attributes : require
#include "voxel_types.h"
#include "raycast_bindings.h"

layout(local_size_x = RAYCAST_GROUP_X, local_size_y = RAYCAST_GROUP_Y) in;

// Pipeline variants: the frame's flags, bounce count and whether entities exist are compile-time
// constants of the pipeline, so a primary-only frame carries no shadow, mirror or BVH code (fewer
// registers, more warps in flight). The renderer builds each variant on first use; the constants
// from 3 on are its RenderPolicy's (renderer.h says why each device takes which).
layout(constant_id = 0) const int kFlags = RENDER_FLAG_OCTREE | RENDER_FLAG_SHADOWS;
layout(constant_id = 1) const int kBounces = 1;
layout(constant_id = 2) const int kHasEntities = 1;
// Where the level table lives (shared memory, else the uniform block) and how voxels are read (as a
// storage image, else through the texture path).
layout(constant_id = 3) const int kSharedLevelTable = 1;
layout(constant_id = 4) const int kStorageVoxelReads = 0;
// The world walk's predicated form, else the indexed one (world_traversal.glsl).
layout(constant_id = 5) const int kPredicatedWorldWalk = 1;
// Frames with entities and mirror bounces trace every ray (primary, shadow, mirror) through one call
// of traceScene: the BVH walk and the entity DDA are inlined once instead of four times, and lanes of a
// warp that are at different rays of their pixel run that one copy together instead of each copy in
// turn. It takes more registers, so without entities and with shadows alone the unrolled loop wins
// (docs/benchmark-history.md).
layout(constant_id = 6) const int kSingleTraceSite = 0;
// Primary rays with a tile list trace its entities before the world (entity_traversal.glsl).
layout(constant_id = 7) const int kEntitiesFirst = 0;
// Deferred mirror rays (frames with bounces): the main pass (kDeferMirrors) traces primary and
// shadow rays only, with the registers of a frame without mirrors, and leaves each pixel whose hit
// reflects a MirrorRecord; then the mirror pass (kMirrorPass), over the same pixels, rebuilds that
// hit's light from the record and traces the bounces. The image is the same as in one pass.
layout(constant_id = 8) const int kDeferMirrors = 0;
layout(constant_id = 9) const int kMirrorPass = 0;
// The predicated world walk's lazy climbs (world_traversal.glsl).
layout(constant_id = 10) const int kLazyClimbs = 0;
// lavapipe runs eight invocations of consecutive index as one SIMD vector; in rows of the tile those
// are 8x1 pixels, and a vector lasts as long as its longest walk. 2x4 blocks keep a vector's rays
// closer together, so the vector's walks are more alike. A GPU's 32-lane warp covers the same 8x4
// pixels either way.
layout(constant_id = 11) const int kLaneBlocks = 0;
// Frames with a tile queue (voxel_types.h; lavapipe, which runs every branch of a shader under lane
// masks, so a tile of sky costs it the whole shader): 1, this pass traces the queue's trace tiles;
// 2, it is the sky pass over the queue's sky tiles, which writes what a miss writes and nothing else.
// Without a queue (0; GPUs) the workgroups of the tiles the beam pass proved empty exit early the same
// way (measured faster than tracing them: docs/benchmark-history.md).
layout(constant_id = 12) const int kTileQueue = 0;
#if RAYCAST_GROUP_X % 2 != 0 || RAYCAST_GROUP_Y % 4 != 0
#error "kLaneBlocks tiles the workgroup with 2x4 blocks"
#endif

layout(set = 0, binding = RAYCAST_BINDING_VOLUME) uniform utexture3D worldVolume;
layout(set = 0, binding = RAYCAST_BINDING_VOLUME_STORAGE, r8ui) uniform readonly uimage3D worldStorage; // the same image
layout(std430, set = 0, binding = RAYCAST_BINDING_TILE_ENTITIES) readonly buffer TileEntities { int tileEntities[]; };
layout(std430, set = 0, binding = RAYCAST_BINDING_OCTREE_COUNTS) readonly buffer OctreeCounts { uint octreeCounts[]; };
layout(std140, set = 0, binding = RAYCAST_BINDING_PARAMS) uniform Params { RenderParams params; };
layout(std430, set = 0, binding = RAYCAST_BINDING_PALETTE) readonly buffer PaletteBuffer { vec4 palette[256]; }; // rgb, reflectivity
layout(set = 0, binding = RAYCAST_BINDING_COLOR, rgba8) uniform writeonly image2D colorImage;
layout(std430, set = 0, binding = RAYCAST_BINDING_DEPTH) buffer DepthBuffer { float depth[]; };
layout(std430, set = 0, binding = RAYCAST_BINDING_HEAT) buffer HeatBuffer { uint heat[]; };
layout(std430, set = 0, binding = RAYCAST_BINDING_ENTITY_RECORDS) readonly buffer EntityRecords { EntityRecord entities[]; };
layout(std430, set = 0, binding = RAYCAST_BINDING_BVH_NODES) readonly buffer BvhNodes { BvhNode bvhNodes[]; };
layout(std430, set = 0, binding = RAYCAST_BINDING_BVH_ENTITIES) readonly buffer BvhEntities { int bvhEntities[]; };
layout(std430, set = 0, binding = RAYCAST_BINDING_ENTITY_VOXELS) readonly buffer EntityVoxels { uint entityVoxels[]; };
layout(std430, set = 0, binding = RAYCAST_BINDING_ENTITY_COUNTS) readonly buffer EntityCounts { uint entityCounts[]; };
layout(std430, set = 0, binding = RAYCAST_BINDING_BEAMS) readonly buffer Beams { BeamStart beams[]; };
layout(std430, set = 0, binding = RAYCAST_BINDING_OCCUPANCY) readonly buffer OccupancyWords { uvec2 occupancyWords[]; };
layout(std430, set = 0, binding = RAYCAST_BINDING_SUN_HEIGHTS) readonly buffer SunHeights { uint sunHeights[]; };
layout(std430, set = 0, binding = RAYCAST_BINDING_MIRROR_RECORDS) buffer MirrorRecords { uvec4 mirrorRecords[]; }; // per pixel, voxel_types.h
layout(std430, set = 0, binding = RAYCAST_BINDING_TILE_QUEUE) readonly buffer TileQueue { uint tileQueue[]; };
layout(std430, set = 0, binding = RAYCAST_BINDING_TILE_STARTS) readonly buffer TileStarts { uint tileStarts[]; }; // surface splat (voxel_types.h)

#define OCTREE params.octree
#define OCCUPANCY params.occupancy
#define WORLD_VOXEL(voxel) (kStorageVoxelReads != 0 ? imageLoad(worldStorage, voxel).r : texelFetch(worldVolume, voxel, 0).r)
shared ivec4 levelTable[OCCUPANCY_MAX_LEVELS];
#define OCCUPANCY_LEVEL(level) (kSharedLevelTable != 0 ? levelTable[level] : params.occupancy.levels[level])
#define ENTITY_COUNT (kHasEntities != 0 ? params.entities.x : 0)
#define PREDICATED_WORLD_WALK kPredicatedWorldWalk
#define LAZY_CLIMBS kLazyClimbs
#define WORLD_JUMPS ((kFlags & RENDER_FLAG_SPLAT) != 0 && kMirrorPass == 0)
#define BVH_NODE_COUNT params.entities.y
#define ENTITIES_FIRST kEntitiesFirst

#include "traversal.glsl"
#include "world_traversal.glsl"
#include "camera_ray.glsl"
#include "entity_traversal.glsl"

// The surface splat's bound for the pixel's ray: the smallest start of its tiles at the levels the
// splat wrote (voxel_types.h); most frames write few of the pyramid's levels, so the rest go unread.
float splatStart(ivec2 pixel)
{
    uint bound = floatBitsToUint(1.0 / 0.0);
    for (uint levels = tileStarts[params.splat.y + 1]; levels != 0u; levels &= levels - 1u) {
        int level = findLSB(levels);
        ivec4 L = params.splatLevels[level];
        ivec2 tile = pixel >> splatTileShift(level);
        bound = min(bound, tileStarts[L.z + tile.y * L.x + tile.x]);
    }
    return uintBitsToFloat(bound);
}

// The colour image's encoding of a pixel's light (gamma 2.2): every pixel, traced or filled as sky,
// goes through it, so a sky pixel is the same whichever pass wrote it.
vec4 displayColor(vec3 radiance) { return vec4(pow(clamp(radiance, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0); }

vec3 skyColor(vec3 d)
{
    float h = clamp(d.y * 0.5 + 0.5, 0.0, 1.0);
    return mix(vec3(0.85, 0.88, 0.92), params.skyColor.rgb, h);
}

// Where p falls in the sun height map, in texels (voxel_types.h).
vec2 sunMapCoordinates(vec3 p) { return vec2(dot(p, params.sunAxisU.xyz) + params.sunAxisU.w, dot(p, params.sunAxisV.xyz) + params.sunAxisV.w); }

// How far a shadow ray from p (at `at` in the sun height map) may meet the world: beyond the highest
// solid point in its texel it is above everything. kHuge without a map; < 0 where nothing solid lies
// on its line. The margin covers the rounding of p and of the walk's distances.
float shadowWorldEnd(vec3 p, vec2 at)
{
    if (params.sunMap.x == 0) return kHuge;
    ivec2 texel = ivec2(floor(at));
    if (any(lessThan(texel, ivec2(0))) || any(greaterThanEqual(texel, params.sunMap.xy))) return -1.0;
    float height = uintBitsToFloat(sunHeights[texel.y * params.sunMap.x + texel.x]);
    return height - (dot(p, params.sunDirection.xyz) - params.sunDirection.w) + 0.05;
}

// The sun grid list of the entities a shadow ray from `at` in the sun height map may meet
// (voxel_types.h); -1: walk the BVH (no grid this frame, or outside it).
int shadowEntityList(vec2 at)
{
    if (params.entities.z < 0) return -1;
    ivec2 cell = ivec2(floor(at / float(SUN_CELL_TEXELS)));
    if (any(lessThan(cell, ivec2(0))) || any(greaterThanEqual(cell, params.sunMap.zw))) return -1;
    return params.entities.z + (cell.y * params.sunMap.z + cell.x) * SUN_LIST_INTS;
}

// Adds a hit's light (sky light from above keeps faces in shadow readable; the sun where `lit`) to
// the pixel and moves the throughput on to its mirror image. Returns whether a mirror ray follows.
bool shadeHit(vec4 material, vec3 n, float diffuse, bool lit, int bounce, int bounces, inout vec3 radiance, inout vec3 throughput)
{
    float ambient = params.skyColor.w;
    float skyLight = ambient * (0.75 + 0.25 * n.y);
    vec3 local = material.rgb * (skyLight + (1.0 - ambient) * diffuse * (lit ? 1.0 : 0.0));
    float reflectivity = bounce < bounces ? material.a : 0.0;
    radiance += throughput * (1.0 - reflectivity) * local;
    throughput *= reflectivity;
    return reflectivity > 0.0;
}

void main()
{
    if (kSharedLevelTable != 0) {
        if (gl_LocalInvocationIndex < OCCUPANCY_MAX_LEVELS) levelTable[gl_LocalInvocationIndex] = params.occupancy.levels[gl_LocalInvocationIndex];
        barrier();
    }
    // Octree mode takes the workgroups from the image's bottom row up: a GPU starts workgroups in the
    // order of their index, the ground (the long walks) usually fills the bottom of a picture and the
    // sky (no walk at all) the top, so the long ones start first and short ones fill the end of the
    // frame. Plain mode walks longest through the sky and keeps the top-down order (both measured:
    // docs/benchmark-history.md). The image is the same either way.
    bool bottomUp = (kFlags & RENDER_FLAG_OCTREE) != 0;
    uvec2 group = uvec2(gl_WorkGroupID.x, bottomUp ? gl_NumWorkGroups.y - 1u - gl_WorkGroupID.y : gl_WorkGroupID.y);
    if (kTileQueue != 0) {
        // The beam pass queues its tiles about in row order from the top, so the trace pass takes its
        // queue from the back: bottom-up again. (Sky tiles are queued from the back already.)
        ivec2 groups = raycastTiles();
        uint back = kTileQueue == 1 ? gl_NumWorkGroups.x - 1u - gl_WorkGroupID.x : uint(groups.x * groups.y) - 1u - gl_WorkGroupID.x;
        uint entry = tileQueue[TILE_QUEUE_FIRST + back];
        group = uvec2(entry & 0xffffu, entry >> 16);
    }
    uvec2 local = gl_LocalInvocationID.xy;
    if (kLaneBlocks != 0) {
        uint vector = gl_LocalInvocationIndex >> 3, lane = gl_LocalInvocationIndex & 7u;
        local = uvec2((vector % (RAYCAST_GROUP_X / 2)) * 2u + (lane & 1u), (vector / (RAYCAST_GROUP_X / 2)) * 4u + (lane >> 1));
    }
    ivec2 pixel = ivec2(group * uvec2(RAYCAST_GROUP_X, RAYCAST_GROUP_Y) + local);
    ivec2 imageSize = params.image.xy;
    if (pixel.x >= imageSize.x || pixel.y >= imageSize.y) return;
    uint index = uint(pixel.y * imageSize.x + pixel.x);

    int flags = kFlags;
    bool useOctree = (flags & RENDER_FLAG_OCTREE) != 0;
    bool shadows = (flags & RENDER_FLAG_SHADOWS) != 0;
    bool beam = useOctree && (flags & RENDER_FLAG_BEAM) != 0 && kMirrorPass == 0;
    int bounces = kBounces;

    vec3 o = params.cameraPosition.xyz;
    vec3 d = pixelDirection(pixel);
    vec3 sun = params.sunDirection.xyz;

    vec3 radiance = vec3(0.0);
    vec3 throughput = vec3(1.0);
    uint steps = 0u;
    float primaryDepth = 1.0 / 0.0;
    bool secondary = false;
    int fromEntity = -1;
    ivec3 start = ivec3(0);
    // The tile is this workgroup. The small margin keeps the first voxel, found by rounding the start
    // point, on the empty side.
    float worldStart = 0.0;
    int worldLevel = -1;
    int tileList = -1;
    bool deferred = false; // the main pass left this pixel's mirror rays to the mirror pass
    bool skyTile = false;  // no primary ray of the tile meets the world (an entity may still be listed)
    if (beam) {
        uint tile = (group.y / uint(params.beam.x)) * uint(params.beam.y) + group.x / uint(params.beam.x);
        tileList = ENTITY_COUNT > 0 ? int(tile) * TILE_LIST_INTS : -1;
        BeamStart b = beams[tile];
        worldStart = max(0.0, b.t - 0.01 - 1e-5 * b.t);
        worldLevel = b.level;
        steps += (b.steps + uint(RAYCAST_GROUP_X * RAYCAST_GROUP_Y) - 1u) / uint(RAYCAST_GROUP_X * RAYCAST_GROUP_Y);
        skyTile = kTileQueue == 0 && b.t >= kHuge;
    }
    vec2 worldJump = vec2(kHuge);
    if (useOctree && (flags & RENDER_FLAG_SPLAT) != 0 && kMirrorPass == 0) {
        // Where the splat's bound lies beyond the beam's start the ray starts there, at level 0: it
        // is next to a surface cell. An infinite bound leaves the world out of the ray altogether.
        // Occupied cells next to the camera are left out of the bound (surface_splat.comp): then the
        // ray walks from the camera until it is past them all and jumps to the bound from there.
        float bound = splatStart(pixel);
        float start = bound * (1.0 - 1e-5) - 0.01;
        float nearEnd = uintBitsToFloat(tileStarts[params.splat.y]);
        if (nearEnd > 0.0) {
            if (start > nearEnd) worldJump = vec2(nearEnd, isinf(bound) ? kHuge : start);
        } else {
            if (start > worldStart) {
                worldStart = start;
                worldLevel = 0;
            }
            skyTile = skyTile || isinf(bound);
        }
    }
    // Without entities, or with the tile's list empty, such a pixel sees only sky (no list: the BVH
    // walk may find one).
    skyTile = skyTile && (ENTITY_COUNT == 0 || (tileList >= 0 && tileEntities[tileList] == 0));
    if (kTileQueue == 2 || skyTile) {
        // The pixel of a traced ray that meets nothing, bit for bit.
        imageStore(colorImage, pixel, displayColor(skyColor(d)));
        depth[index] = 1.0 / 0.0;
        heat[index] = steps;
        if (kDeferMirrors != 0) mirrorRecords[index].x = 0u;
        return;
    }

    if (kSingleTraceSite != 0) {
        // One ray per pass: a shading ray (primary or mirror), then the shadow ray of its hit if the
        // sun faces it. `d` stays the shading direction the mirror reflects. What a ray starts from
        // follows from the last hit (its point, volume and empty cell) or, before one, the camera, so
        // only the hit is carried between passes: fewer live registers in this largest variant.
        bool shadowRay = false;
        vec3 n = vec3(0.0);
        vec3 p = vec3(0.0);
        uint materialIndex = 0u;
        int hitEntity = -1;
        ivec3 hitPrevious = ivec3(0);
        int bounce = 0;
        // The bound comes from the uniform block so that the compiler keeps the loop (one call site).
        int rays = 2 * (params.image.w + 1);
        for (int k = 0; k < rays; ++k) {
            bool first = bounce == 0 && !shadowRay;
            vec3 rayO = first ? params.cameraPosition.xyz : p;
            vec3 rayD = shadowRay ? sun : d;
            vec2 sunAt = sunMapCoordinates(rayO); // used by shadow rays only
            SceneHit hit = traceScene(rayO, rayD, first ? worldStart : 0.0, shadowRay ? shadowWorldEnd(rayO, sunAt) : kHuge, first ? worldLevel : -1,
                                      first ? worldJump : vec2(kHuge),
                                      shadowRay ? shadowEntityList(sunAt) : (first ? tileList : -1), !first, hitEntity, hitPrevious,
                                      useOctree, shadowRay);
            steps += hit.steps;
            bool lit;
            if (!shadowRay) {
                if (!hit.r.hit) {
                    radiance += throughput * skyColor(rayD);
                    break;
                }
                if (bounce == 0) primaryDepth = hit.r.t;
                n = hit.normal;
                p = fma(rayD, vec3(hit.r.t), rayO);
                materialIndex = hit.r.material;
                hitEntity = hit.entity;
                hitPrevious = hit.r.previous;
                if (shadows && dot(n, sun) > 0.0) {
                    shadowRay = true;
                    continue;
                }
                lit = dot(n, sun) > 0.0;
            } else {
                lit = !hit.r.hit;
                shadowRay = false;
            }
            if (!shadeHit(palette[materialIndex], n, max(dot(n, sun), 0.0), lit, bounce, bounces, radiance, throughput)) break;
            d = reflect(d, n);
            bounce++;
        }
    } else {
        // Primary and mirror rays here, shadow rays inside, the loop unrolled by the compiler.
        int firstBounce = 0;
        if (kMirrorPass != 0) {
            // The main pass's hit from its record and the depth: the same operands, so the same light
            // and the same mirror ray as tracing on from it there.
            uvec4 record = mirrorRecords[index];
            if (record.x == 0u) return;
            int entity = int(record.x) - 2;
            vec3 n = codeNormal(int(bitfieldExtract(record.z, 25, 3)));
            if (entity >= 0) n = entityToWorldDirection(entity, n);
            // fma: one rounding, so both passes find the same point (a multiply-add left to the
            // compiler may be fused in one pipeline and not in the other).
            vec3 p = fma(d, vec3(depth[index]), o);
            bool lit = bitfieldExtract(record.z, 24, 1) != 0u;
            shadeHit(palette[bitfieldExtract(record.z, 16, 8)], n, max(dot(n, sun), 0.0), lit, 0, bounces, radiance, throughput);
            o = p;
            d = reflect(d, n);
            secondary = true;
            fromEntity = entity;
            start = ivec3(bitfieldExtract(int(record.y), 0, 16), bitfieldExtract(int(record.y), 16, 16), bitfieldExtract(int(record.z), 0, 16));
            firstBounce = 1;
        }
        for (int bounce = firstBounce; bounce <= bounces; ++bounce) {
            SceneHit hit = traceScene(o, d, bounce == 0 ? worldStart : 0.0, kHuge, bounce == 0 ? worldLevel : -1, bounce == 0 ? worldJump : vec2(kHuge),
                                      bounce == 0 ? tileList : -1,
                                      secondary, fromEntity, start, useOctree, false);
            steps += hit.steps;
            if (!hit.r.hit) {
                radiance += throughput * skyColor(d);
                break;
            }
            if (bounce == 0) primaryDepth = hit.r.t;
            vec3 n = hit.normal;
            vec3 p = fma(d, vec3(hit.r.t), o);
            vec4 material = palette[hit.r.material];
            float diffuse = max(dot(n, sun), 0.0);
            bool lit = diffuse > 0.0;
            if (shadows && lit) {
                vec2 sunAt = sunMapCoordinates(p);
                SceneHit blocker = traceScene(p, sun, 0.0, shadowWorldEnd(p, sunAt), -1, vec2(kHuge), shadowEntityList(sunAt), true, hit.entity, hit.r.previous,
                                              useOctree, true);
                steps += blocker.steps;
                lit = !blocker.r.hit;
            }
            if (!shadeHit(material, n, diffuse, lit, bounce, bounces, radiance, throughput)) break;
            if (kDeferMirrors != 0) {
                ivec3 q = hit.r.previous & 0xffff;
                mirrorRecords[index] = uvec4(uint(hit.entity + 2), uint(q.x | (q.y << 16)),
                                             uint(q.z) | (hit.r.material << 16) | (lit ? 1u << 24 : 0u) | (uint(hit.normalCode) << 25), 0u);
                deferred = true;
                break;
            }
            o = p;
            d = reflect(d, n);
            secondary = true;
            fromEntity = hit.entity;
            start = hit.r.previous;
        }
        if (kDeferMirrors != 0 && !deferred) mirrorRecords[index].x = 0u;
    }

    // A deferred pixel gets its colour from the mirror pass, which adds its steps to the main pass's.
    if (!deferred) imageStore(colorImage, pixel, displayColor(radiance));
    if (kMirrorPass != 0) {
        heat[index] += steps;
    } else {
        depth[index] = primaryDepth;
        heat[index] = steps;
    }
}
