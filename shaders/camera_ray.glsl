// Primary ray directions, shared by the raycaster and the beam pass so both see exactly the same
// rays, and the image's grids of raycast and splat tiles.
// Expects `params` (RenderParams) in a uniform block.

// DESIGN.md camera convention: u, v through the pixel centre, y = 0 is the top row.
vec3 pixelDirection(ivec2 pixel)
{
    ivec2 imageSize = params.image.xy;
    float u = (float(pixel.x) + 0.5) / float(imageSize.x) * 2.0 - 1.0;
    float v = 1.0 - (float(pixel.y) + 0.5) / float(imageSize.y) * 2.0;
    return normalize(params.cameraForward.xyz + u * params.cameraRight.xyz + v * params.cameraUp.xyz);
}

// Log2 of the width and height of the surface splat's tiles at `level` (voxel_types.h).
ivec2 splatTileShift(int level) { return ivec2(SPLAT_TILE_SHIFT_X, SPLAT_TILE_SHIFT_Y) + SPLAT_LEVEL_SHIFT * level; }

// The image's raycast tiles (workgroups) per row and column; the tile queue's layout depends on them.
ivec2 raycastTiles() { return (params.image.xy + ivec2(RAYCAST_GROUP_X, RAYCAST_GROUP_Y) - 1) / ivec2(RAYCAST_GROUP_X, RAYCAST_GROUP_Y); }
