// Scene -> world volume, camera and render settings.
#include "io/scene_world.h"

#include <filesystem>

#include "core/error.h"
#include "core/log.h"
#include "io/native_volume.h"
#include "io/vdb_import.h"
#include "voxel/generators.h"

namespace voxel {

VoxelVolume loadVolumeFile(const std::filesystem::path& path, const std::string& grid, MaterialId material)
{
    require(std::filesystem::exists(path), concat(path.string(), ": no such file"));
    if (isNativeVolumeFile(path)) return readNativeVolume(path);
    if (isVdbFile(path)) {
        VdbImportOptions options;
        options.grid = grid;
        options.material = material;
        return importVdb(path, options).volume;
    }
    throw Error(concat(path.string(), ": neither a native volume file nor an OpenVDB file"));
}

VoxelVolume buildWorldVolume(const Scene& scene)
{
    const WorldDesc& w = scene.world;
    if (w.generator != "file") return makeWorld(w);
    VoxelVolume source = loadVolumeFile(w.source, w.grid, w.material);
    VoxelVolume world(w.size);
    // Copy the source into the world at the offset, clipped to the world.
    glm::ivec3 lo = glm::max(w.offset, glm::ivec3(0));
    glm::ivec3 hi = glm::min(w.offset + source.size(), w.size);
    for (int z = lo.z; z < hi.z; ++z)
        for (int y = lo.y; y < hi.y; ++y)
            for (int x = lo.x; x < hi.x; ++x) world.set({x, y, z}, source.at(glm::ivec3(x, y, z) - w.offset));
    return world;
}

Camera sceneCamera(const Scene& scene)
{
    Camera c;
    c.position = scene.camera.position;
    c.lookAt = scene.camera.lookAt;
    c.fovDeg = scene.camera.fovDeg;
    return c;
}

RenderSettings sceneRenderSettings(const Scene& scene)
{
    RenderSettings s;
    s.width = scene.render.width;
    s.height = scene.render.height;
    s.reflections = scene.render.reflections;
    s.medianFilter = scene.render.medianFilter;
    s.useOctree = scene.render.useOctree;
    s.shadows = scene.sun.shadows;
    s.sunDirection = scene.sun.direction;
    return s;
}

} // namespace voxel
