// The sandbox's play state over voxel::Engine: a fly camera and the edit tools (carve, place, paint)
// driven by one Input per frame, whether it comes from the keyboard and mouse or from a script, so a
// recorded session plays the same in a window and headless.
#pragma once
#include <optional>
#include <string>

#include <voxel/engine.h>

namespace voxel::game {

enum class Tool { Carve, Place, Paint };
const char* toolName(Tool tool);
std::optional<Tool> parseTool(const std::string& name);

// One frame of input. Movement is in the camera's frame (x right, y up, z forward), -1..1 per axis.
struct Input {
    glm::vec3 move{0.0f};
    glm::vec2 look{0.0f};            // radians of yaw and pitch this frame
    bool fast = false;               // speed x4
    std::optional<glm::vec2> useAt;  // the tool used at this point of the image (0..1, y down)
    std::optional<Tool> tool;        // a tool picked this frame
    std::optional<MaterialId> material;
    std::optional<float> radius;       // of the carve and paint tools, voxels
    std::optional<Camera> placeCamera; // scripts: put the camera here
    std::optional<glm::ivec2> windowSize; // scripts: resize the window (a window only)
};

struct FlyCamera {
    glm::vec3 position{0.0f};
    float yaw = 0.0f, pitch = 0.0f; // radians; yaw 0 looks along +z
    float fovDeg = 60.0f;
    float speed = 40.0f;            // voxels per second
    glm::vec3 forward() const;
    Camera camera() const;
    void lookAlong(const Camera& camera);
};

struct ToolUse {
    bool hit = false;
    Tool tool = Tool::Carve;
    std::string target; // "world" or the entity's name
    glm::ivec3 voxel{0};
};

class Sandbox {
public:
    explicit Sandbox(Engine& engine);

    // Moves the camera, uses the tool, steps the engine; dt in seconds.
    std::optional<ToolUse> update(const Input& input, double dt);

    FlyCamera& camera() { return camera_; }
    Tool tool() const { return tool_; }
    MaterialId material() const { return material_; }
    float radius() const { return radius_; }

private:
    std::optional<ToolUse> use(glm::vec2 at);

    Engine& engine_;
    FlyCamera camera_;
    Tool tool_ = Tool::Carve;
    MaterialId material_ = 2;
    float radius_ = 8.0f;
};

} // namespace voxel::game
