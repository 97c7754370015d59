/* Structs and constants of the editing service shared by C++ (engine/edit) and its shaders
 * (edit_apply.comp, falling_*.comp, pick.comp). std430 layouts built from 16-byte vectors only, as
 * in voxel_types.h. Float inputs of edits travel as their IEEE bit patterns (uint) so no load can
 * flush a denormal before the exact coverage test widens it. */
#ifndef EDIT_TYPES_H
#define EDIT_TYPES_H

/* Edits and moving voxels work on bricks of 8^3 voxels: one workgroup per brick. */
#define EDIT_BRICK_SHIFT 3
#define EDIT_BRICK 8

/* Op codes: the values of voxel::EditOp, plus region uploads (materials from a byte buffer). */
#define EDIT_OP_SET 0
#define EDIT_OP_FILL_SPHERE 1
#define EDIT_OP_CARVE_SPHERE 2
#define EDIT_OP_FILL_BOX 3
#define EDIT_OP_CARVE_BOX 4
#define EDIT_OP_FILL_CAPSULE 5
#define EDIT_OP_CARVE_CAPSULE 6
#define EDIT_OP_PAINT 7
#define EDIT_OP_REGION 8

/* Edit pass flags (push constant). */
#define EDIT_FLAG_WRITE_NEXT 1   /* the world is double buffered: write the `new` image too */
#define EDIT_FLAG_MARK_ACTIVE 2  /* set activity bits of bricks around changed voxels (moving voxels) */
#define EDIT_FLAG_FORCE_EXACT 4  /* tests: skip the float pre-test, decide every voxel in exact double */

/* Edit pass statistics (uint words of the stats buffer). */
#define EDIT_STAT_CHANGED 0      /* voxels whose material changed */
#define EDIT_STAT_FILLED 1       /* voxels that went empty -> solid */
#define EDIT_STAT_EMPTIED 2      /* voxels that went solid -> empty */
#define EDIT_STAT_WORDS 4

/* Moving-voxel tick statistics. */
#define FALLING_STAT_MOVED 0     /* voxels that moved one cell */
#define FALLING_STAT_CHANGED_BRICKS 1
#define FALLING_STAT_BLOCKED 2   /* moves deferred because a brick was not scheduled (liveness net) */
#define FALLING_STAT_WORDS 4

/* Indirect dispatch words written by falling_compact.comp. */
#define FALLING_ARG_GROUPS 0        /* x of the tick's vkCmdDispatchIndirect (y, z stay 1): a group per brick */
#define FALLING_ARG_COUNT 3         /* bricks in the active list */
#define FALLING_ARG_FINISH_GROUPS 4 /* x of falling_finish.comp's dispatch (words 5, 6 stay 1): EDIT_FINISH_GROUP bricks a group */
#define FALLING_ARG_WORDS 8

#define EDIT_FINISH_GROUP 64     /* bricks per workgroup of edit_finish.comp and falling_finish.comp */
#define FALLING_COMPACT_GROUP 64
#define FALLING_MAX_GROUPS 65535 /* the guaranteed maxComputeWorkGroupCount[0]; shaders loop past it */

#define PICK_GROUP 64

#include "shared_prelude.h"
VOXEL_SHARED_BEGIN

struct GpuEdit {
    ivec4 op;        /* x: EDIT_OP_*, y: material, z: region: byte offset of its voxels, w: unused */
    ivec4 boxMin;    /* set: at; boxes: min (inclusive); region: clipped min */
    ivec4 boxMax;    /* set: at + 1; boxes: max (exclusive); region: clipped max */
    uvec4 sphere;    /* float bits: sphere/paint centre xyz; w: radius (spheres, paint, capsules) */
    uvec4 from;      /* float bits: capsule start xyz */
    uvec4 to;        /* float bits: capsule end xyz */
};

struct PickRay {
    vec4 origin;     /* xyz */
    vec4 direction;  /* xyz, need not be unit; w: maximum distance (<= 0: unlimited) */
};

struct PickHit {
    ivec4 voxel;     /* xyz: hit voxel in the hit volume's local coordinates; w: 1 hit, 0 miss */
    ivec4 normal;    /* xyz: outward face normal in the hit volume's space; w: material */
    vec4 distance;   /* x: distance along the unit direction to the voxel's entry */
    ivec4 volume;    /* x: entity pool slot of the hit volume, -1 the world */
};

VOXEL_SHARED_END
#endif
