// Addressing of the occupancy pyramid (layout drawn in voxel_types.h), shared by the world traversal,
// the beam pass and the builds so they all read one layout.

// Index of the word of `group` (a cell of the level above) at the level whose OccupancyInfo entry is L.
int occupancyWordIndex(ivec4 L, ivec3 group)
{
    return L.w + group.x + L.x * (group.y + L.y * group.z);
}

// Whether `cell`'s bit is set in the word of its group.
bool occupancyBit(uvec2 word, ivec3 cell)
{
    ivec3 inGroup = cell & 3;
    int bit = inGroup.x | (inGroup.y << 2) | (inGroup.z << 4);
    return (((bit < 32 ? word.x : word.y) >> (bit & 31)) & 1u) != 0u;
}
