// The scene file (JSON) as plain structs. The format is specified in docs/scene-format.md; every
// unknown key or wrong type is an Error naming the key path (e.g. "entities[2].shape.box.size").
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "grid/edit_command.h"
#include "grid/generators.h"
#include "grid/volume.h"

namespace voxel {

struct ShapeDesc {
    enum class Kind { Sphere, Box, Vdb, File } kind = Kind::Box;
    float radius = 4.0f;                   // sphere
    glm::ivec3 size{8, 8, 8};              // box (voxels)
    std::filesystem::path path;            // vdb / file (absolute after parsing)
    std::string grid;                      // vdb grid name
};

struct EntityDesc {
    std::string name;
    ShapeDesc shape;
    MaterialId material = 1;
    bool materialGiven = false;            // the entity has a "material" key: on a file shape it then
                                           // replaces the material of every solid voxel of the file
    glm::vec3 position{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f}; // w,x,y,z in the file; normalised on load
    glm::vec3 velocity{0.0f};
    glm::vec3 angularVelocity{0.0f};
    bool dynamic = true;
};

struct CameraDesc {
    glm::vec3 position{64.0f, 90.0f, -60.0f};
    glm::vec3 lookAt{64.0f, 30.0f, 64.0f};
    float fovDeg = 60.0f;
};

struct SunDesc {
    glm::vec3 direction{0.3f, 1.0f, 0.2f}; // towards the sun; normalised on load
    bool shadows = true;
};

struct RenderDesc {
    int width = 320;
    int height = 240;
    int reflections = 1;        // mirror bounce count
    bool medianFilter = false;
    bool useOctree = true;      // false: the thesis's plain traversal (Table 5.1)
    int leafSize = 32;          // finest count-octree node edge (power of two, 4..64), the thesis's 32
};

struct PhysicsDesc {
    glm::vec3 gravity{0.0f, -9.81f, 0.0f}; // m/s^2
    float dt = 1.0f / 60.0f;               // s
    float voxelSizeM = 0.1f;               // metres per voxel
};

struct MaterialDesc {
    int id = 1;
    Material material;
};

struct Scene {
    std::filesystem::path file;            // where it was loaded from (empty for in-memory scenes)
    std::string displayName;               // what error messages call the file (as loadScene was given it)
    WorldDesc world;
    std::vector<MaterialDesc> materials;
    std::vector<EntityDesc> entities;
    CameraDesc camera;
    SunDesc sun;
    RenderDesc render;
    PhysicsDesc physics;
    std::vector<EditDesc> edits;

    Palette palette() const;               // default palette overlaid with `materials`
};

// Parses a scene file; throws Error("scene.json: entities[0].position: expected an array of 3 numbers").
Scene loadScene(const std::filesystem::path& file);
// Parses JSON text; relative paths resolve against baseDir.
Scene parseScene(const std::string& jsonText, const std::filesystem::path& baseDir, const std::string& displayName);

} // namespace voxel
