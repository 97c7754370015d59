// Procedural worlds: value-noise terrain and the thesis's test scene (section 5.2.1, figure 5.6),
// both scale-free (the same shapes at any volume size) and deterministic.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>

#include "grid/volume.h"

namespace voxel {

// A scene's `world` section (docs/scene-format.md), as the scene file parser fills it in.
struct WorldDesc {
    glm::ivec3 size{128, 128, 128};
    bool sizeGiven = false;                // world.size was in the file (else a source's size decides)
    std::string generator = "empty";       // "empty", "terrain", "thesis", or "file" when source is set
    std::filesystem::path source;          // a .vdb or native volume file (absolute after parsing)
    std::string grid;                      // vdb grid name (empty: first importable grid)
    glm::ivec3 offset{0};                  // where the source's voxel (0,0,0) lands in the world
    MaterialId material = 1;               // material for generators and imports
    bool materialGiven = false;            // world.material was in the file: it then replaces a native source's materials
    uint32_t seed = 1;                     // generator seed (terrain)
};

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
