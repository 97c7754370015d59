// The engine's public vocabulary: plain structs that the API hands out and takes, shared with the
// engine's internals so nothing is converted at the boundary. glm is the math library of the API.
#pragma once
#include <cstdint>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace voxel {

// One voxel's material: an index into the 256-entry palette, 0 = empty.
using MaterialId = uint8_t;
constexpr MaterialId kEmpty = 0;

struct Material {
    glm::vec3 color{0.8f, 0.8f, 0.8f};
    float reflect = 0.0f; // mirror reflectivity in [0,1]
    bool falling = false; // loose material (sand, rubble) moved by the falling-voxel pass
};

// A pinhole camera: `fovDeg` is the vertical field of view. Pixel (x, y), y = 0 the top row, shoots a
// ray through its centre (docs/scene-format.md gives the formula).
struct Camera {
    glm::vec3 position{64.0f, 90.0f, -60.0f};
    glm::vec3 lookAt{64.0f, 30.0f, 64.0f};
    float fovDeg = 60.0f;
};

// What one frame draws and how.
struct RenderSettings {
    int width = 320;
    int height = 240;
    int reflections = 1; // mirror bounces, 0..8
    bool medianFilter = false;
    bool useOctree = true;
    bool shadows = true;
    // Octree mode only: the start passes bound where primary rays may first meet the world. False:
    // every ray walks from the camera (for measurements only; the image is the same).
    bool beam = true;
    glm::vec3 sunDirection{0.3f, 1.0f, 0.2f}; // towards the sun
    float ambient = 0.3f;
};

// GPU time of a rendered frame by pass, from timestamps (milliseconds).
struct FrameTimings {
    double rebuildMs = 0.0; // structures derived from the voxels, rebuilt when they changed (0: not this frame)
    double raycastMs = 0.0; // the beam pass and the raycast
    double sunGridMs = 0.0; // of which the sun grid's entity lists (frames with entities and shadows)
    double beamMs = 0.0;    // of which the start passes: the surface splat and the beam pass (tile starts, entity lists)
    double mainPassMs = 0.0;   // of which the raycast's main pass (all of it when mirrors are not deferred)
    double mirrorPassMs = 0.0; // of which the mirror pass (deferred mirror rays)
    bool deferredMirrors = false; // whether the frame deferred its mirror rays (the mirror pass ran)
    double medianMs = 0.0;
    double totalMs = 0.0;
};

enum class EditOp { SetVoxel, FillSphere, CarveSphere, FillBox, CarveBox, FillCapsule, CarveCapsule, Paint };

// One voxel edit with the exact coverage rules of docs/scene-format.md.
struct EditCommand {
    EditOp op = EditOp::FillBox;
    glm::ivec3 min{0}, max{0};      // boxes: voxels with min <= (i,j,k) < max
    glm::vec3 center{0.0f};         // spheres: voxels whose centre (i+.5,j+.5,k+.5) is within radius
    float radius = 0.0f;            // spheres, capsules, paint (paint covers a sphere)
    glm::vec3 from{0.0f}, to{0.0f}; // capsules: voxel centres within radius of the segment
    glm::ivec3 at{0};               // set
    MaterialId material = 0;        // fills, set (0 = clear), paint
};

} // namespace voxel
