/* Structs and constants shared by C++ and GLSL. Included by engine/render and engine/edit on the C++
 * side (namespace voxel::gpu, glm types) and by every shader. Layouts are std140 for uniform blocks and
 * std430 for storage buffers; only 16-byte vectors are used so both languages agree without padding
 * rules. tests/gpu_layout_test.cpp checks sizes and offsets against the shader's view.
 *
 * Count octree memory layout (one storage buffer of uint32, identical to engine/voxel/count_octree.h):
 *
 *   level 0  cells of edge B = 1 << leafShift      dims d0 = ceil(size / B)      at offset 0
 *   level 1  cells of edge 2B                       dims d1 = ceil(size / 2B)     at offset |d0|
 *   ...                                             ...
 *   level L-1 (top) dims (1,1,1)
 *
 *   counts[offset_l + x + d_l.x * (y + d_l.y * z)] = number of solid voxels in cell (x,y,z) of level l
 *
 * The world volume itself is an r8ui 3D image (x fastest), one material byte per voxel, 0 = empty.
 */
#ifndef VOXEL_TYPES_H
#define VOXEL_TYPES_H

#define VOXEL_MAX_LEVELS 16

#define RENDER_FLAG_OCTREE 1
#define RENDER_FLAG_SHADOWS 2
#define RENDER_FLAG_HEATMAP 4

#define ENTITY_MAX_LEVELS 8
#define BVH_STACK_SIZE 32
#define BVH_LEAF_SIZE 4

#define RAYCAST_GROUP_X 8
#define RAYCAST_GROUP_Y 8
#define OCTREE_BUILD_GROUP 8

#include "shared_prelude.h"
VOXEL_SHARED_BEGIN

struct OctreeInfo {
    ivec4 volume;                       /* xyz: volume size in voxels, w: level count */
    ivec4 leaf;                         /* x: leafShift (B = 1 << leafShift), y: total counts, z: start level of rays */
    ivec4 levels[VOXEL_MAX_LEVELS];     /* xyz: dims of level l, w: offset of level l in counts[] */
};

/* One entity volume in the shared pools. Its voxels are bytes (x fastest) packed four to a uint
 * from entityVoxels[data.x / 4]; its count octree is the same pyramid as the world's, starting at
 * entityCounts[data.y], level l at data.y + levelOffsets[l], dims ceil(size / (B << l)).
 * Entity position = where the local AABB centre lands; rotation turns about it:
 *   local = R^T (world - position) + size / 2,   world = R (local - size / 2) + position.
 */
struct EntityRecord {
    vec4 worldToLocal[3];               /* rows of R^T in xyz, translation in w: local = M * world + w */
    vec4 localToWorld[3];               /* rows of R (normals back to world) */
    ivec4 size;                         /* xyz: local size in voxels, w: octree level count */
    ivec4 data;                         /* x: first voxel byte in the pool (multiple of 4), y: first count, z: leaf shift */
    ivec4 levelOffsets[2];              /* level l's offset from data.y at [l / 4][l % 4] */
};

/* Bounding volume hierarchy over the entities' world AABBs, rebuilt on the CPU each frame.
 * Inner node: children at index `first` and `first + 1`; leaf: entities first .. first+count-1 of
 * the BVH-ordered entity index list. Integers travel in w as float bits. */
struct BvhNode {
    vec4 boundsMin;                     /* xyz; w: intBitsToFloat(first) */
    vec4 boundsMax;                     /* xyz; w: intBitsToFloat(count, 0 = inner node) */
};

struct RenderParams {
    vec4 cameraPosition;                /* xyz; w unused */
    vec4 cameraForward;                 /* unit forward */
    vec4 cameraRight;                   /* right * tan(fov/2) * width/height */
    vec4 cameraUp;                      /* up * tan(fov/2) */
    vec4 sunDirection;                  /* unit vector towards the sun */
    vec4 skyColor;                      /* rgb zenith colour; w: ambient term */
    ivec4 image;                        /* x: width, y: height, z: RENDER_FLAG_*, w: reflection bounces */
    ivec4 entities;                     /* x: entity count, y: BVH node count */
    OctreeInfo octree;
};

VOXEL_SHARED_END
#endif
