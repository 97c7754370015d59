// Scene -> world volume, camera and render settings.
#include "io/scene_world.h"

#include <filesystem>

#include "core/error.h"
#include "core/log.h"
#include "io/native_volume.h"
#include "io/vdb_import.h"
#include "grid/generators.h"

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
    VoxelVolume source;
    try {
        source = loadVolumeFile(w.source, w.grid, w.material);
    } catch (const Error& e) {
        throw Error(concat(scene.displayName.empty() ? std::string("scene") : scene.displayName, ": world.source: ", e.what()));
    }
    // As for entities: a material given replaces the file's own (a .vdb has none, so it takes it anyway).
    if (w.materialGiven)
        for (MaterialId& voxel : source.data())
            if (voxel != kEmpty) voxel = w.material;
    // Without a size the world is the source's box placed at the offset (grown to hold it where the
    // offset is positive); with one, whatever falls outside it is cut off, and the log says so.
    glm::ivec3 size = w.sizeGiven ? w.size : glm::max(source.size() + w.offset, glm::ivec3(1));
    if (!w.sizeGiven) checkVolumeSize(size, "world (the source's size plus world.offset)");
    glm::ivec3 lo = glm::max(w.offset, glm::ivec3(0));
    glm::ivec3 hi = glm::min(w.offset + source.size(), size);
    glm::ivec3 kept = glm::max(hi - lo, glm::ivec3(0));
    if (kept != source.size())
        logWarning(w.source.filename().string(), " (", source.size().x, "x", source.size().y, "x", source.size().z, ") is clipped to ", kept.x, "x", kept.y,
                   "x", kept.z, " voxels by the world's ", w.sizeGiven ? "size " : "box ", size.x, "x", size.y, "x", size.z, " at offset ", w.offset.x,
                   ",", w.offset.y, ",", w.offset.z);
    VoxelVolume world(size);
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
