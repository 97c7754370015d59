// Turns a parsed Scene into engine objects: the world volume (generator or imported file, placed at
// its offset), the camera and the render settings.
#pragma once
#include "io/scene.h"
#include "grid/camera.h"
#include "grid/volume.h"

namespace voxel {

// The world volume before any timed edit (generators, or a .vdb / native file placed at world.offset).
VoxelVolume buildWorldVolume(const Scene& scene);

Camera sceneCamera(const Scene& scene);
RenderSettings sceneRenderSettings(const Scene& scene);

// Loads a volume file by its content: native volume files, or OpenVDB (.vdb) through the importer.
VoxelVolume loadVolumeFile(const std::filesystem::path& path, const std::string& grid, MaterialId material);

} // namespace voxel
