// Procedural worlds: value-noise terrain and the thesis's test scene (section 5.2.1, figure 5.6),
// both scale-free (the same shapes at any volume size) and deterministic.
#pragma once
#include <cstdint>

#include "voxel/volume.h"

namespace voxel {

struct WorldDesc; // io/scene.h: plain data, so the voxel library needs no link to io

// Replaces the whole volume with smooth value-noise hills of material `ground`: column (x,z) is
// solid for y < height(x,z), heights spanning 10% to 60% of the volume height. The same seed and
// size give the same voxels on every machine.
void generateTerrain(VoxelVolume& volume, uint32_t seed, MaterialId ground);

// Replaces the whole volume with the thesis's test scene: hills (material 1) up to 321/512 of the
// height, a sphere (material 4) floating above the valley in the middle, a stone wall (material 2),
// and two mirrors (material 3): a silver wall facing the sphere and a flat mirror slab.
void generateThesisScene(VoxelVolume& volume);

// The world volume a scene's `world` section describes, for generators "empty", "terrain" and
// "thesis". Throws Error for "file" (the caller runs the importer) and for unknown generators.
VoxelVolume makeWorld(const WorldDesc& world);

} // namespace voxel
