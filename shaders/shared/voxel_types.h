/* Structs and constants shared by C++ and GLSL. Included by engine/render and engine/edit on the C++
 * side (namespace voxel::gpu, glm types) and by every shader. Layouts are std140 for uniform blocks and
 * std430 for storage buffers; only 16-byte vectors are used so both languages agree without padding
 * rules. tests/gpu_layout_test.cpp checks sizes and offsets against the shader's view.
 *
 * Count octree memory layout (one storage buffer of uint32, identical to engine/grid/count_octree.h):
 *
 *   level 0  cells of edge B = 1 << leafShift      dims d0 = ceil(size / B)      at offset 0
 *   level 1  cells of edge 2B                       dims d1 = ceil(size / 2B)     at offset |d0|
 *   ...                                             ...
 *   level L-1 (top) dims (1,1,1)
 *
 *   counts[offset_l + x + d_l.x * (y + d_l.y * z)] = number of solid voxels in cell (x,y,z) of level l
 *
 * The world volume itself is an r8ui 3D image (x fastest), one material byte per voxel, 0 = empty.
 *
 * Occupancy pyramid (the world's 64-tree view for the raycaster; one storage buffer of uvec2 words):
 *
 *   level k     cells of edge 4 << 2k (4^3, 16^3, 64^3, ...) voxels, cell dims c_k = ceil(size / (4 << 2k))
 *   words       one 64-bit mask per group of 4x4x4 cells of a level (= one cell of level k+1), word dims
 *               w_k = ceil(c_k / 4) = c_{k+1}; x holds bits 0-31, y bits 32-63
 *   bit         b = (c.x & 3) + 4 (c.y & 3) + 16 (c.z & 3), set iff the cell holds a solid voxel
 *   index       words[first_k + g.x + w_k.x * (g.y + w_k.y * g.z)] for the group g = c >> 2
 *   top level   the first whose cells all fit one group (w = 1,1,1); 512^3 has four levels
 *
 * It is derived from the voxels (GpuWorld rebuilds it whenever they changed), so it is exact after
 * every edit, like the counts.
 */
#ifndef VOXEL_TYPES_H
#define VOXEL_TYPES_H

#define VOXEL_MAX_LEVELS 16
#define OCCUPANCY_MAX_LEVELS 8
#define OCCUPANCY_BUILD_GROUP 64

#define RENDER_FLAG_OCTREE 1
#define RENDER_FLAG_SHADOWS 2
#define RENDER_FLAG_HEATMAP 4
#define RENDER_FLAG_BEAM 8              /* primary rays start where the beam pass proved their tile empty */
#define RENDER_FLAG_SPLAT 16            /* primary rays start where the surface splat puts their tile's nearest surface */

#define ENTITY_MAX_LEVELS 8
#define BVH_STACK_SIZE 32
#define BVH_LEAF_SIZE 4

#define RAYCAST_GROUP_X 8
#define RAYCAST_GROUP_Y 8
#define OCTREE_BUILD_GROUP 8
/* Entity lists (sceneLists): per beam tile TILE_LIST_INTS ints, a count (-1: too many, walk the BVH),
 * TILE_LIST_CAPACITY entities nearest first, then their cone entry distances (float bits) at
 * 1 + TILE_LIST_CAPACITY; per sun grid cell SUN_LIST_INTS ints, a count (above SUN_LIST_CAPACITY: too
 * many) and the entities, unordered. */
#define TILE_LIST_CAPACITY 31
#define TILE_LIST_INTS 64
#define SUN_LIST_CAPACITY 15
#define SUN_LIST_INTS 16
/* Tile queue (RenderPolicy::tileQueue): the beam pass sorts the frame's raycast tiles into those whose
 * primary rays may meet something, which the raycast pass traces, and those it proved see only sky,
 * which the sky pass fills, both dispatched from the queue. uint 0-2: the trace pass's
 * VkDispatchIndirectCommand (x: its tile count), 3-5: the sky pass's, 6-7 unused; from
 * TILE_QUEUE_FIRST one uint per raycast tile (x | y << 16 in workgroups): trace tiles from the front,
 * sky tiles from the back. */
#define TILE_QUEUE_FIRST 8
/* Mirror records (raycast.comp's deferred mirror rays): one uvec4 per pixel, x = hit entity + 2
 * (1: the world; 0: no mirror ray follows), y = the empty cell before the hit, x and y as 16-bit
 * two's complement (x low), z = its z (16 bits) | material << 16 | lit << 24 | face normal code << 25
 * (2 axis + 1 where it points along +axis, in the hit volume's space), w unused. */
/* Surface splat (surface_splat.comp): a pyramid of tiles holding the distance (float bits, atomicMin)
 * below which no primary ray through the tile meets the world; +inf: none meets it. Level k's tiles
 * are (8 << k) x (4 << k) pixels (level 0: the 8x4 pixels of one warp of a raycast workgroup),
 * row-major from tileStarts[splatLevels[k].z]: tile (x, y) of level k holds the pixels (px, py) with
 * px >> (SPLAT_TILE_SHIFT_X + SPLAT_LEVEL_SHIFT k) == x, likewise py. Each surface cell writes at the
 * finest level where its projection spans at most SPLAT_LEVEL_SPAN tiles a side; the top level has
 * at most that many. A ray's bound is the smallest of its tiles at every level. After the pyramid,
 * tileStarts[splat.y] holds the near end (float bits, atomicMax, 0: none): how far the boxes of the
 * occupied cells next to the camera reach, cells that write no bound; rays walk from the camera to
 * it before they jump to their bound. tileStarts[splat.y + 1] holds the levels the splat wrote (bit k:
 * level k, atomicOr): a ray reads only those. */
/* The surface splat's work list (rebuilt when the voxels change), for a world of W level-0 words:
 * uint 0 = the number of words with a surface voxel, 1 = 2 = 1 (an indirect dispatch), 3 unused; from
 * SPLAT_WORDS_FIRST one uint per such word, its coordinates x | y << 10 | z << 20; from
 * SPLAT_WORDS_FIRST + W, 32 uints per listed word in list order for the first B = splat.z of them
 * (RenderParams; later words splat their occupied cells whole), its 64 cells' surface boxes (the
 * bounding box of the cell's surface voxels, solid voxels with an empty or outside face neighbour)
 * as 16 bits each, cell k = x + 4 y + 16 z in the low half of uint k / 2 when k is even:
 *
 *   bit   15..13   12        11..10  9..8  7..6   5..4  3..2  1..0
 *         0        present   hi.z    hi.y  hi.x   lo.z  lo.y  lo.x     (voxels within the cell, 0..3)
 *
 * 0: no surface voxel. Words near the camera go to a second dispatch each frame for the near end. */
#define SPLAT_WORDS_FIRST 4
#define SPLAT_BOX_PRESENT 4096u
#define SPLAT_NEAR_DEPTH 0.5 /* voxels: the clip plane's depth in front of the camera */
#define SPLAT_MARGIN 0.02    /* voxels: a cell box's growth, well above the walk's rounding in any world size */
#define SPLAT_TILE_SHIFT_X 3
#define SPLAT_TILE_SHIFT_Y 2
#define SPLAT_LEVEL_SPAN 16
#define SPLAT_MAX_LEVELS 12
#define SPLAT_LEVEL_SHIFT 1
#define SUN_CELL_TEXELS 4               /* sun height map texels per side of a sun grid cell (shadow rays' entity lists) */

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
    ivec4 data;                         /* x: first voxel byte in the pool (multiple of 4), y: first count, z: leaf shift,
                                           w: the count level rays entering it start at (-1: voxels) */
    ivec4 levelOffsets[2];              /* level l's offset from data.y at [l / 4][l % 4] */
    vec4 bounds;                        /* xyz: centre of a sphere holding every solid voxel (local), w: its radius
                                           (< 0: no solid voxel); EntitySolidBounds in gpu_entities.h */
};

/* Bounding volume hierarchy over the entities' world AABBs (binned SAH), rebuilt on the CPU each
 * frame. A node holds the boxes of both its children, so one 64-byte fetch tests two boxes; node 0
 * is the root and has no box of its own. Each child has a link (int bits in its min.w):
 *
 *   link >= 0   inner node bvhNodes[link]
 *   link <  0   leaf: with packed = ~link, entities first = packed >> BVH_LEAF_COUNT_BITS and on,
 *               count = packed & ((1 << BVH_LEAF_COUNT_BITS) - 1) of them, of the BVH-ordered entity
 *               list (bvhEntities). Count 0 is an empty slot (a root whose whole set is one leaf).
 *
 * The count travels in the link so a stack entry is one int. No root-to-leaf path has more than
 * BVH_STACK_SIZE inner nodes (the build falls back to median splits near the limit), so the
 * shader's stack of far children never overflows. */
#define BVH_LEAF_COUNT_BITS 3
struct BvhNode {
    vec4 min0;                          /* child 0 box min xyz; w: intBitsToFloat(link of child 0) */
    vec4 max0;                          /* child 0 box max xyz; w: 0 */
    vec4 min1;                          /* child 1 box min xyz; w: intBitsToFloat(link of child 1) */
    vec4 max1;                          /* child 1 box max xyz; w: 0 */
};

/* The beam pass's view of the world: a pyramid of bits, one per cell of the occupancy pyramid's levels
 * (edge 4 << 2k), set where the cell or one of its 26 neighbours at the same level holds a solid voxel
 * ("something solid within one cell"). Each level is padded by one cell on every side (cell -1 ..
 * dims), so cells just outside the volume answer too. Level k, padded dims p = c_k + 2, cell c:
 *
 *   q = c + 1;   word = first + (q.z * p.y + q.y) * rowWords + q.x / 32;   bit = q.x % 32
 *
 * Rebuilt from the occupancy pyramid by beam_pyramid.comp whenever the voxels changed. */
struct BeamLevel {
    ivec4 dims;                         /* xyz: padded dims, w: first word of the level */
    ivec4 rowWords;                     /* x: words per row (32 cells each) */
};

struct BeamPyramid {
    BeamLevel levels[OCCUPANCY_MAX_LEVELS];
    ivec4 totals;                       /* y: words, z: level count */
};

/* Sun height map (renderer, sun_map.comp): the world seen from the sun. Axes U, V span the plane
 * perpendicular to the sun direction s (scaled by 1 / texel edge), so every shadow ray, p + t s,
 * stays in one texel. Texel value: float bits of (h - sunDirection.w), h the highest sun depth
 * dot(q, s) of any solid world voxel whose projection may cover the texel (0: none), so a shadow ray
 * from p can meet the world only for t <= h - dot(p, s):
 *
 *   texel  = floor((dot(p, U.xyz) + U.w, dot(p, V.xyz) + V.w)),  0 <= texel < sunMap.xy
 *   height = uintBitsToFloat(sunHeights[texel.y * sunMap.x + texel.x]) + sunDirection.w
 *
 * Rebuilt when the voxels or the sun direction changed.
 *
 * Sun grid (sun_entities.comp, frames with entities): cells of SUN_CELL_TEXELS x SUN_CELL_TEXELS
 * texels, cell = floor(texel coordinates / SUN_CELL_TEXELS), each a list like a tile's
 * (SUN_LIST_INTS ints from sceneLists[entities.z + (cell.y * sunMap.z + cell.x) * SUN_LIST_INTS]):
 * the entities whose projected boxes overlap the cell, the only ones a shadow ray there can meet. */

struct OccupancyInfo {
    ivec4 levels[OCCUPANCY_MAX_LEVELS]; /* xyz: word dims w_k of level k, w: first word */
    ivec4 counts;                       /* x: level count, y: total words, z: level rays start at */
};

/* Beam pass result per raycast workgroup tile, row-major over tiles. */
struct BeamStart {
    float t;                            /* no primary ray of the tile hits the world before t; 1e30: none hits it */
    int level;                          /* occupancy level the tile's rays start at, -1: the default */
    uint steps;                         /* beam iterations (shared by the tile's pixels in the heat map) */
    uint unused;
};

struct RenderParams {
    vec4 cameraPosition;                /* xyz; w unused */
    vec4 cameraForward;                 /* unit forward */
    vec4 cameraRight;                   /* right * tan(fov/2) * width/height */
    vec4 cameraUp;                      /* up * tan(fov/2) */
    vec4 sunDirection;                  /* xyz: unit vector towards the sun; w: the sun height map's depth origin */
    vec4 skyColor;                      /* rgb zenith colour; w: ambient term */
    ivec4 image;                        /* x: width, y: height, z: RENDER_FLAG_*, w: reflection bounces */
    ivec4 entities;                     /* x: entity count, y: BVH node count, z: first int of the sun grid's lists (-1: none) */
    ivec4 beam;                         /* x: beam tile edge in raycast tiles, y, z: beam tiles per row, column */
    OctreeInfo octree;
    OccupancyInfo occupancy;
    vec4 sunAxisU;                      /* sun height map texel of p: (dot(p, U.xyz) + U.w, dot(p, V.xyz) + V.w), floored */
    vec4 sunAxisV;
    ivec4 sunMap;                       /* x, y: texels per row, column (0: no map this frame); z, w: sun grid cells per row, column */
    ivec4 splat;                        /* x: surface splat tile levels (0: no splat this frame), y: the near end's index, z: listed words with surface boxes, w unused */
    ivec4 splatLevels[SPLAT_MAX_LEVELS]; /* xy: tiles per row, column of level k; z: its first tile */
};

VOXEL_SHARED_END
#endif
