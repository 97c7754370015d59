// The moving-voxel rule (thesis 5.3.7), read entirely from the `old` volume so every invocation of
// a tick sees the same state. engine/edit/falling_reference.cpp is the same rule on the CPU.
//
// A falling voxel at s wants one of the five cells below it: straight down if that is empty, else the
// first empty of the four edge-diagonal cells (s + (dx, -1, dz)) in an order rotated by a hash of
// (s.x, s.z, tick), so piles spread evenly without a drift to one side. A cell outside the volume is
// never empty: nothing falls out. An empty cell t takes the voxel of the first candidate source in
// the fixed priority order (t + (0,1,0), then t - diagonal 0..3) that wants t. A source moves only
// if it is the one its target takes. Sources are solid and targets empty in `old`, every target
// takes at most one source and every source wants at most one target: moves are a one-to-one match,
// so no voxel is lost or duplicated, whatever the number of voxels aiming at one cell.
//
// Expects: `oldVolume` (r8ui uimage3D), `info` (OctreeInfo), `pc.falling` (uvec4[2], a bit per
// material), `pc.params.x` (the tick number) and `bool brickScheduled(ivec3 brick)`.

const ivec2 kDiagonals[4] = ivec2[4](ivec2(1, 0), ivec2(0, 1), ivec2(-1, 0), ivec2(0, -1));

bool insideVolume(ivec3 p) { return all(greaterThanEqual(p, ivec3(0))) && all(lessThan(p, info.volume.xyz)); }
bool emptyCell(ivec3 p) { return insideVolume(p) && imageLoad(oldVolume, p).r == 0u; }

bool fallingMaterial(uint m)
{
    uvec4 words = m < 128u ? pc.falling[0] : pc.falling[1];
    uint word = words[(m >> 5) & 3u];
    return m != 0u && ((word >> (m & 31u)) & 1u) != 0u;
}

uint diagonalRotation(ivec3 s, uint tick)
{
    uint h = uint(s.x) * 0x9E3779B1u ^ uint(s.z) * 0x85EBCA77u ^ tick * 0xC2B2AE3Du;
    h ^= h >> 15;
    h *= 0x2C1B3C6Du;
    h ^= h >> 12;
    return h & 3u;
}

ivec3 moveOffset(int move) { return move == 0 ? ivec3(0, -1, 0) : ivec3(kDiagonals[move - 1].x, -1, kDiagonals[move - 1].y); }

// The move the falling voxel at s wants: 0 straight down, 1 + j diagonal j, -1 none.
int wantedMove(ivec3 s, uint tick)
{
    if (emptyCell(s + ivec3(0, -1, 0))) return 0;
    uint r = diagonalRotation(s, tick);
    for (uint k = 0u; k < 4u; ++k) {
        uint j = (r + k) & 3u;
        if (emptyCell(s + ivec3(kDiagonals[j].x, -1, kDiagonals[j].y))) return 1 + int(j);
    }
    return -1;
}

// Which candidate the empty cell t takes (-1 none). `deferred` is set when a candidate wanted t but
// its brick is not scheduled this tick: it waits, and the caller wakes both bricks.
int chosenSource(ivec3 t, uint tick, out bool deferred)
{
    deferred = false;
    for (int k = 0; k < 5; ++k) {
        ivec3 c = t - moveOffset(k);
        if (!insideVolume(c) || !fallingMaterial(imageLoad(oldVolume, c).r) || wantedMove(c, tick) != k) continue;
        if (!brickScheduled(c >> EDIT_BRICK_SHIFT)) {
            deferred = true;
            continue;
        }
        return k;
    }
    return -1;
}
