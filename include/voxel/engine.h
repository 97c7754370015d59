// voxel::Engine: the one object a game or a tool makes. It owns the Vulkan context, the world
// volume (double-buffered on the GPU, with its count octree), the entities with their own volumes
// and the renderer, and advances them a frame at a time: edits, moving voxels and (once it lands)
// physics. Everything a program needs is declared in this header and <voxel/types.h>.
//
//     voxel::Engine engine;                       // headless, on the first GPU (or lavapipe)
//     engine.loadScene("scenes/thesis.json");
//     engine.queueEdit({carveSphere({256, 96, 256}, 20)});
//     engine.step();
//     engine.render();
//     std::vector<uint8_t> rgba = engine.readColor();
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "voxel/error.h"
#include "voxel/types.h"

namespace voxel {

// The engine's version (semantic versioning; CHANGELOG.md).
struct Version {
    int major, minor, patch;
};
Version engineVersion();

struct EngineDesc {
    std::string device;      // a Vulkan device name substring or index; empty: the first discrete GPU, else the first device
    bool validation = false; // the Khronos validation layer (its messages are counted: validationMessageCount)
    // For a window: the instance extensions its surface needs (glfwGetRequiredInstanceExtensions)
    // and presentation on (the swapchain extension); then make the surface with instance() and
    // hand it to setSurface().
    std::vector<std::string> instanceExtensions;
    bool presentation = false;
};

// An entity of the engine: valid from spawn() until destroy(); the value is never reused for
// another entity while the engine lives.
struct EntityId {
    uint64_t value = 0;
    bool operator==(const EntityId&) const = default;
};

struct EntitySpec {
    enum class Shape { Box, Sphere, File };
    std::string name;                // unique among the entities; empty: "entity<N>"
    Shape shape = Shape::Box;
    glm::ivec3 size{8};              // Box: voxels
    float radius = 4.0f;             // Sphere: voxels
    std::filesystem::path file;      // File: a .vdb or native volume file
    std::string grid;                // File, .vdb: the grid to import (empty: the first importable)
    std::optional<MaterialId> material; // Box, Sphere: 1 when unset; File: overrides the file's materials when set
    glm::vec3 position{0.0f};        // where the volume's centre lands in the world
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
    glm::vec3 velocity{0.0f};        // world units per second
    glm::vec3 angularVelocity{0.0f}; // radians per second
    bool dynamic = true;
};

struct EntityState {
    EntityId id;
    std::string name;
    glm::vec3 position{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
    glm::vec3 velocity{0.0f}, angularVelocity{0.0f};
    bool dynamic = true;
    glm::ivec3 size{0};        // its volume, in voxels
    uint64_t solidVoxels = 0;
};

// An edit of the world (target empty) or of the entity named `target`, applied at the next step().
struct Edit {
    EditCommand command;
    std::string target;
};
EditCommand carveSphere(glm::vec3 center, float radius);
EditCommand fillSphere(glm::vec3 center, float radius, MaterialId material);
EditCommand carveBox(glm::ivec3 min, glm::ivec3 max);
EditCommand fillBox(glm::ivec3 min, glm::ivec3 max, MaterialId material);
EditCommand setVoxel(glm::ivec3 at, MaterialId material);

// The first solid voxel along a ray, in the world or in an entity.
struct PickHit {
    bool hit = false;
    std::optional<EntityId> entity; // empty: the world
    glm::ivec3 voxel{0};            // in the hit volume's local coordinates
    glm::ivec3 normal{0};           // outward normal of the face it was entered through, in the same space
    double distance = 0.0;          // along the unit direction
    MaterialId material = kEmpty;
};

// What one step() did.
struct StepStats {
    int frame = 0;             // the frame it advanced
    size_t editsApplied = 0;   // world and entity edits
    uint64_t changedVoxels = 0; // world voxels whose material the edits changed
    uint64_t movedVoxels = 0;  // falling voxels the tick moved
};

// Sent from step() for every edit it applied, in order.
struct EditAppliedEvent {
    int frame = 0;      // the frame step() advanced
    std::string target; // empty: the world
    EditCommand command;
};

class Engine {
public:
    explicit Engine(const EngineDesc& desc = {});
    ~Engine();
    Engine(const Engine&) = delete;
    Engine& operator=(const Engine&) = delete;

    std::string deviceName() const;
    // Messages of the validation layer since the engine was made (0 without validation).
    size_t validationMessageCount() const;

    // ---- the world ----
    // Replaces everything with the scene file's world, materials, entities, camera, render settings
    // and timed edits (docs/scene-format.md); frame() starts at 0. Throws voxel::Error naming the file
    // and key for bad input, leaving the engine as it was.
    void loadScene(const std::filesystem::path& file);
    // Replaces everything with an empty world of `size` voxels and the default palette.
    void createWorld(glm::ivec3 size);
    glm::ivec3 worldSize() const;
    uint64_t worldSolidCount() const;
    void setMaterial(MaterialId id, const Material& material);

    // ---- entities ----
    EntityId spawn(const EntitySpec& spec);
    void destroy(EntityId entity);
    std::optional<EntityId> findEntity(const std::string& name) const;
    std::vector<EntityId> entities() const; // in spawn order
    EntityState entity(EntityId entity) const;
    void setTransform(EntityId entity, glm::vec3 position, glm::quat rotation);
    void setVelocity(EntityId entity, glm::vec3 velocity, glm::vec3 angularVelocity);
    void setDynamic(EntityId entity, bool dynamic);

    // ---- time ----
    void queueEdit(const Edit& edit);
    // Advances one frame: the scene's timed edits of frame() and the queued edits, then one tick of
    // the moving voxels. dt (seconds; <= 0: the scene's physics.dt) advances time().
    StepStats step(double dt = 0.0);
    int frame() const;
    double time() const;

    // ---- queries ----
    // The GPU pick (the renderer's exact traversal); `reference` takes the double-precision CPU
    // traversal instead (slow: it downloads the world).
    PickHit pick(glm::vec3 origin, glm::vec3 direction, float maxDistance = 0.0f) const;
    PickHit pickReference(glm::dvec3 origin, glm::dvec3 direction) const;

    // Checks what must hold after any sequence of edits and moves, by recounting from the voxels
    // (slow: it downloads the world): the world's old and new volumes agree, every count-octree
    // node equals a recount and the occupancy pyramid equals a rebuild. Returns one line per
    // violation; empty when all hold.
    std::vector<std::string> checkInvariants() const;

    // ---- rendering ----
    void setCamera(const Camera& camera);
    const Camera& camera() const;
    void setRenderSettings(const RenderSettings& settings);
    const RenderSettings& renderSettings() const;
    // Renders the current state into the engine's own images (the settings' size).
    FrameTimings render();
    std::vector<uint8_t> readColor() const; // RGBA8, top row first
    std::vector<float> readDepth() const;   // ray distance to the first solid voxel per pixel, +inf on a miss
    std::vector<uint32_t> readHeat() const; // traversal iterations per pixel
    std::vector<uint8_t> heatImage() const; // readHeat() as RGBA8 through the thesis's ramp

    // ---- a window ----
    // The Vulkan instance, to make a window surface with (glfwCreateWindowSurface).
    VkInstance instance() const;
    // Shows frames on `surface` from now on; the engine owns it from here (it is destroyed with the
    // engine or the next setSurface). Needs EngineDesc::presentation. VK_NULL_HANDLE: headless again.
    void setSurface(VkSurfaceKHR surface, bool vsync = true);
    void setVsync(bool vsync);
    // Shows the last rendered frame on the surface, scaled to its size, and waits until it is shown.
    // False when nothing was shown (a minimised window, or a swapchain just gone out of date: the
    // next call makes a new one). A window's new size is followed by itself.
    bool present();
    // The surface's size in pixels ({0, 0} while minimised or without a surface): set the render
    // size from it, times a render scale.
    glm::ivec2 surfaceSize() const;

    // ---- events ----
    using EditAppliedHandler = std::function<void(const EditAppliedEvent&)>;
    // Returns a token for unsubscribe().
    int onEditApplied(EditAppliedHandler handler);
    void unsubscribe(int token);

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

} // namespace voxel
