// Builds the beam pass's dilated bit pyramid (BeamPyramid in voxel_types.h) from the occupancy
// pyramid, in two passes of one invocation per 32-cell word (the pass is a specialization constant):
//   0: occupancy, bit set where the padded cell is inside the volume and holds a solid voxel;
//   1: dilation, bit set where the cell or one of its 26 neighbours is occupied. Along x this is a
//      shift of the word and its neighbours' edge bits, along y and z an OR of neighbouring rows.
// Every word is written, so nothing needs clearing between frames.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "voxel_types.h"
#include "occupancy.glsl"

layout(local_size_x = 64) in;
layout(constant_id = 0) const int kPass = 0;

layout(std430, set = 0, binding = 0) readonly buffer OccupancyWords { uvec2 occupancyWords[]; };
layout(std140, set = 0, binding = 1) uniform Params { RenderParams params; };
layout(std140, set = 0, binding = 2) uniform Pyramid { BeamPyramid pyramid; };
layout(std430, set = 0, binding = 3) buffer Occupied { uint occupied[]; };
layout(std430, set = 0, binding = 4) writeonly buffer NearSolid { uint nearSolid[]; };

// Occupancy word of row (y, z) at word x of a level, 0 outside the padded level.
uint occupiedWord(BeamLevel L, int x, int y, int z)
{
    if (x < 0 || x >= L.rowWords.x || y < 0 || y >= L.dims.y || z < 0 || z >= L.dims.z) return 0u;
    return occupied[L.dims.w + (z * L.dims.y + y) * L.rowWords.x + x];
}

void main()
{
    int word = int(gl_GlobalInvocationID.x);
    if (word >= pyramid.totals.y) return;
    int level = 0;
    while (level + 1 < pyramid.totals.z && pyramid.levels[level + 1].dims.w <= word) level++;
    BeamLevel L = pyramid.levels[level];
    int local = word - L.dims.w;
    int wx = local % L.rowWords.x, y = (local / L.rowWords.x) % L.dims.y, z = local / (L.rowWords.x * L.dims.y);

    if (kPass == 0) {
        ivec4 words = params.occupancy.levels[level];
        ivec3 cells = L.dims.xyz - 2;
        ivec3 cell = ivec3(wx * 32, y, z) - 1; // padded index q = cell + 1
        uint bits = 0u;
        if (cell.y >= 0 && cell.y < cells.y && cell.z >= 0 && cell.z < cells.z) {
            for (int i = 0; i < 32; ++i) {
                ivec3 c = ivec3(cell.x + i, cell.y, cell.z);
                if (c.x < 0 || c.x >= cells.x) continue;
                if (occupancyBit(occupancyWords[occupancyWordIndex(words, c >> 2)], c)) bits |= 1u << i;
            }
        }
        occupied[word] = bits;
        return;
    }

    uint bits = 0u;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
            uint w = occupiedWord(L, wx, y + dy, z + dz);
            bits |= w | (w << 1) | (w >> 1) | (occupiedWord(L, wx - 1, y + dy, z + dz) >> 31) |
                    (occupiedWord(L, wx + 1, y + dy, z + dz) << 31);
        }
    nearSolid[word] = bits;
}
