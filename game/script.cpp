// Script: recorded input from and to JSON.
#include "game/script.h"

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <voxel/files.h>

namespace voxel::game {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::filesystem::path& file, size_t event, const std::string& key, const std::string& what)
{
    throw Error(file.filename().string() + ": events[" + std::to_string(event) + "]" + (key.empty() ? "" : "." + key) + ": " + what);
}

glm::vec3 vec3Of(const json& value, const std::filesystem::path& file, size_t event, const std::string& key)
{
    if (!value.is_array() || value.size() != 3 || !value[0].is_number() || !value[1].is_number() || !value[2].is_number())
        fail(file, event, key, "expected an array of 3 numbers");
    return {value[0].get<float>(), value[1].get<float>(), value[2].get<float>()};
}

glm::vec2 vec2Of(const json& value, const std::filesystem::path& file, size_t event, const std::string& key)
{
    if (!value.is_array() || value.size() != 2 || !value[0].is_number() || !value[1].is_number()) fail(file, event, key, "expected an array of 2 numbers");
    return {value[0].get<float>(), value[1].get<float>()};
}

json vecJson(glm::vec3 v) { return json::array({v.x, v.y, v.z}); }

} // namespace

Script Script::load(const std::filesystem::path& file)
{
    json document;
    try {
        document = json::parse(readFileBytes(file, 64u << 20));
    } catch (const json::exception& e) {
        throw Error(file.filename().string() + ": not valid JSON (" + e.what() + ")");
    }
    if (!document.is_object() || !document.contains("events") || !document["events"].is_array())
        throw Error(file.filename().string() + ": expected {\"events\": [...]}");
    Script script;
    const json& events = document["events"];
    for (size_t i = 0; i < events.size(); ++i) {
        const json& e = events[i];
        if (!e.is_object()) fail(file, i, "", "expected an object");
        for (const auto& [key, value] : e.items())
            if (key != "frame" && key != "frames" && key != "camera" && key != "move" && key != "look" && key != "fast" && key != "tool" &&
                key != "material" && key != "radius" && key != "use" && key != "window_size")
                fail(file, i, key, "unknown key");
        if (!e.contains("frame") || !e["frame"].is_number_integer() || e["frame"].get<int64_t>() < 0 || e["frame"].get<int64_t>() > 100000000)
            fail(file, i, "frame", "expected an integer 0..100000000");
        const int frame = e["frame"].get<int>();
        int repeat = 1;
        if (e.contains("frames")) {
            if (!e["frames"].is_number_integer() || e["frames"].get<int64_t>() < 1 || e["frames"].get<int64_t>() > 1000000)
                fail(file, i, "frames", "expected an integer 1..1000000");
            repeat = e["frames"].get<int>();
        }
        Input input;
        if (e.contains("camera")) {
            const json& c = e["camera"];
            if (!c.is_object() || !c.contains("position") || !c.contains("look_at")) fail(file, i, "camera", "expected {\"position\", \"look_at\"}");
            Camera camera;
            camera.position = vec3Of(c["position"], file, i, "camera.position");
            camera.lookAt = vec3Of(c["look_at"], file, i, "camera.look_at");
            if (c.contains("fov_deg")) {
                if (!c["fov_deg"].is_number() || c["fov_deg"].get<double>() <= 1.0 || c["fov_deg"].get<double>() >= 179.0)
                    fail(file, i, "camera.fov_deg", "expected a number between 1 and 179");
                camera.fovDeg = c["fov_deg"].get<float>();
            }
            if (glm::length(camera.lookAt - camera.position) <= 0.0f) fail(file, i, "camera", "look_at equals position");
            input.placeCamera = camera;
        }
        if (e.contains("move")) input.move = glm::clamp(vec3Of(e["move"], file, i, "move"), glm::vec3(-1.0f), glm::vec3(1.0f));
        if (e.contains("look")) input.look = vec2Of(e["look"], file, i, "look");
        if (e.contains("fast")) {
            if (!e["fast"].is_boolean()) fail(file, i, "fast", "expected true or false");
            input.fast = e["fast"].get<bool>();
        }
        if (e.contains("tool")) {
            if (!e["tool"].is_string() || !parseTool(e["tool"].get<std::string>())) fail(file, i, "tool", "expected \"carve\", \"place\" or \"paint\"");
            input.tool = parseTool(e["tool"].get<std::string>());
        }
        if (e.contains("material")) {
            if (!e["material"].is_number_integer() || e["material"].get<int>() < 1 || e["material"].get<int>() > 255)
                fail(file, i, "material", "expected an integer 1..255");
            input.material = MaterialId(e["material"].get<int>());
        }
        if (e.contains("radius")) {
            if (!e["radius"].is_number() || e["radius"].get<double>() < 0.5 || e["radius"].get<double>() > 256.0)
                fail(file, i, "radius", "expected a number 0.5..256");
            input.radius = e["radius"].get<float>();
        }
        if (e.contains("use")) {
            glm::vec2 at = vec2Of(e["use"], file, i, "use");
            if (at.x < 0.0f || at.x > 1.0f || at.y < 0.0f || at.y > 1.0f) fail(file, i, "use", "expected a point of the image, 0..1 on each axis");
            input.useAt = at;
        }
        if (e.contains("window_size")) {
            glm::vec2 size = vec2Of(e["window_size"], file, i, "window_size");
            if (size.x < 16 || size.y < 16 || size.x > 16384 || size.y > 16384) fail(file, i, "window_size", "expected 16..16384 on each side");
            input.windowSize = glm::ivec2(size);
        }
        for (int f = frame; f < frame + repeat; ++f) {
            Input& slot = script.frames_[f];
            // Several events of one frame add up; the later one wins where both set a choice.
            slot.move += input.move;
            slot.look += input.look;
            slot.fast = slot.fast || input.fast;
            if (input.placeCamera && f == frame) slot.placeCamera = input.placeCamera;
            if (input.tool) slot.tool = input.tool;
            if (input.material) slot.material = input.material;
            if (input.radius) slot.radius = input.radius;
            if (input.useAt && f == frame) slot.useAt = input.useAt;
            if (input.windowSize && f == frame) slot.windowSize = input.windowSize;
        }
    }
    return script;
}

Input Script::input(int frame) const
{
    auto found = frames_.find(frame);
    return found == frames_.end() ? Input{} : found->second;
}

void Script::record(int frame, const Input& input)
{
    const bool any = input.move != glm::vec3(0.0f) || input.look != glm::vec2(0.0f) || input.useAt || input.tool || input.material || input.radius || input.placeCamera ||
                     input.windowSize;
    if (any) frames_[frame] = input;
}

void Script::save(const std::filesystem::path& file) const
{
    json events = json::array();
    for (const auto& [frame, input] : frames_) {
        json e = {{"frame", frame}};
        if (input.placeCamera)
            e["camera"] = {{"position", vecJson(input.placeCamera->position)}, {"look_at", vecJson(input.placeCamera->lookAt)},
                           {"fov_deg", input.placeCamera->fovDeg}};
        if (input.move != glm::vec3(0.0f)) e["move"] = vecJson(input.move);
        if (input.look != glm::vec2(0.0f)) e["look"] = json::array({input.look.x, input.look.y});
        if (input.fast) e["fast"] = true;
        if (input.tool) e["tool"] = toolName(*input.tool);
        if (input.material) e["material"] = int(*input.material);
        if (input.radius) e["radius"] = *input.radius;
        if (input.useAt) e["use"] = json::array({input.useAt->x, input.useAt->y});
        if (input.windowSize) e["window_size"] = json::array({input.windowSize->x, input.windowSize->y});
        events.push_back(e);
    }
    writeFileAtomic(file, json{{"events", events}}.dump(1) + "\n");
}

} // namespace voxel::game
