// Sandbox: the fly camera's motion and the tools, each a pick through the image point and an edit
// of the volume it hit (the world, or the entity by name).
#include "game/sandbox.h"

#include <algorithm>
#include <cmath>

namespace voxel::game {

const char* toolName(Tool tool)
{
    switch (tool) {
    case Tool::Carve: return "carve";
    case Tool::Place: return "place";
    case Tool::Paint: return "paint";
    }
    return "?";
}

std::optional<Tool> parseTool(const std::string& name)
{
    for (Tool tool : {Tool::Carve, Tool::Place, Tool::Paint})
        if (name == toolName(tool)) return tool;
    return std::nullopt;
}

glm::vec3 FlyCamera::forward() const
{
    return {std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch)};
}

Camera FlyCamera::camera() const
{
    Camera c;
    c.position = position;
    c.lookAt = position + forward();
    c.fovDeg = fovDeg;
    return c;
}

void FlyCamera::lookAlong(const Camera& camera)
{
    position = camera.position;
    fovDeg = camera.fovDeg;
    glm::vec3 d = glm::normalize(camera.lookAt - camera.position);
    pitch = std::asin(std::clamp(d.y, -1.0f, 1.0f));
    yaw = std::atan2(d.x, d.z);
}

Sandbox::Sandbox(Engine& engine) : engine_(engine) { camera_.lookAlong(engine.camera()); }

std::optional<ToolUse> Sandbox::update(const Input& input, double dt)
{
    if (input.placeCamera) camera_.lookAlong(*input.placeCamera);
    if (input.tool) tool_ = *input.tool;
    if (input.material) material_ = *input.material;
    if (input.radius) radius_ = *input.radius;
    // Pitch stops short of straight up or down, where the camera's right vector is undefined.
    camera_.yaw += input.look.x;
    camera_.pitch = std::clamp(camera_.pitch + input.look.y, -1.55f, 1.55f);
    glm::vec3 forward = camera_.forward();
    glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.0f)));
    float distance = camera_.speed * float(dt) * (input.fast ? 4.0f : 1.0f);
    camera_.position += (right * input.move.x + glm::vec3(0.0f, 1.0f, 0.0f) * input.move.y + forward * input.move.z) * distance;
    engine_.setCamera(camera_.camera());
    std::optional<ToolUse> used;
    if (input.useAt) used = use(*input.useAt);
    engine_.step(dt);
    return used;
}

std::optional<ToolUse> Sandbox::use(glm::vec2 at)
{
    // The ray through the image point, by the camera convention (docs/scene-format.md).
    const Camera camera = camera_.camera();
    const RenderSettings& settings = engine_.renderSettings();
    glm::vec3 forward = glm::normalize(camera.lookAt - camera.position);
    glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.0f)));
    glm::vec3 up = glm::cross(right, forward);
    float tanHalf = std::tan(glm::radians(camera.fovDeg) * 0.5f);
    float u = (at.x * 2.0f - 1.0f) * tanHalf * float(settings.width) / float(settings.height);
    float v = (1.0f - at.y * 2.0f) * tanHalf;
    PickHit hit = engine_.pick(camera.position, forward + u * right + v * up);
    ToolUse use{hit.hit, tool_};
    if (!hit.hit) return use;
    use.voxel = hit.voxel;
    use.target = hit.entity ? engine_.entity(*hit.entity).name : std::string("world");
    const std::string target = hit.entity ? use.target : std::string();
    const glm::vec3 centre = glm::vec3(hit.voxel) + 0.5f;
    switch (tool_) {
    case Tool::Carve: engine_.queueEdit({carveSphere(centre, radius_), target}); break;
    case Tool::Place: engine_.queueEdit({setVoxel(hit.voxel + hit.normal, material_), target}); break;
    case Tool::Paint: {
        EditCommand paint;
        paint.op = EditOp::Paint;
        paint.center = centre;
        paint.radius = radius_;
        paint.material = material_;
        engine_.queueEdit({paint, target});
        break;
    }
    }
    return use;
}

} // namespace voxel::game
