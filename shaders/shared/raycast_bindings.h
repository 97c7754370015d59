/* The descriptor bindings of the raycast shader (raycast.comp), named once for both sides: the
 * shader's layout(binding = ...) and the renderer's descriptor types and bind calls (renderer.cpp). */
#ifndef RAYCAST_BINDINGS_H
#define RAYCAST_BINDINGS_H

#define RAYCAST_BINDING_VOLUME 0          /* the world's current volume, sampled (utexture3D) */
#define RAYCAST_BINDING_OCTREE_COUNTS 1   /* the world's count octree */
#define RAYCAST_BINDING_PARAMS 2          /* RenderParams, a uniform block */
#define RAYCAST_BINDING_PALETTE 3
#define RAYCAST_BINDING_COLOR 4           /* the colour image (rgba8 storage image) */
#define RAYCAST_BINDING_DEPTH 5           /* ray distance per pixel */
#define RAYCAST_BINDING_HEAT 6            /* traversal iterations per pixel */
#define RAYCAST_BINDING_ENTITY_RECORDS 7  /* the entity pool (voxel_types.h), or a stand-in without entities */
#define RAYCAST_BINDING_BVH_NODES 8
#define RAYCAST_BINDING_BVH_ENTITIES 9
#define RAYCAST_BINDING_ENTITY_VOXELS 10
#define RAYCAST_BINDING_ENTITY_COUNTS 11
#define RAYCAST_BINDING_BEAMS 12          /* the beam pass's BeamStart per beam tile */
#define RAYCAST_BINDING_VOLUME_STORAGE 13 /* the same volume as a storage image (lavapipe reads it so) */
#define RAYCAST_BINDING_TILE_ENTITIES 14  /* entity lists: the beam tiles', then the sun grid's */
#define RAYCAST_BINDING_OCCUPANCY 15      /* the occupancy pyramid's words */
#define RAYCAST_BINDING_SUN_HEIGHTS 16    /* the sun height map */
#define RAYCAST_BINDING_MIRROR_RECORDS 17 /* deferred mirror rays' records, or a stand-in */
#define RAYCAST_BINDING_TILE_QUEUE 18
#define RAYCAST_BINDING_TILE_STARTS 19    /* the surface splat's tile pyramid and near end */
#define RAYCAST_BINDING_COUNT 20

#endif
