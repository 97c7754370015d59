// voxel-sandbox: the destructible demo. In a window (GLFW) it is played with the keyboard and mouse;
// with --headless it plays a recorded script on the engine's own image, without any display, and
// writes screenshots, so the demo runs in tests and on GPU machines that have no screen.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <voxel/engine.h>
#include <voxel/image.h>

#include "game/sandbox.h"
#include "game/script.h"

namespace voxel::game {
namespace {

const char* kUsage =
    "usage: voxel-sandbox [--scene FILE] [--script FILE] [--frames N] [--screenshot out.png] [--before out.png] [--headless]\n"
    "                     [--width W --height H] [--render-scale S] [--no-vsync] [--record FILE]\n"
    "Plays the scene (default scenes/thesis.json) in a window, or with --headless on the engine's own\n"
    "image without a display. --script plays recorded input (see game/script.h), --frames stops after\n"
    "N frames, --screenshot writes the last frame (F12 in a window writes sandbox-NNNN.png), --before\n"
    "the first, --record saves the session's input as a script. The window is W x H (1280x720), the\n"
    "image render-scale times that (0.5 on a CPU device, 1 on a GPU). Keys: WASD move, Q/E down/up,\n"
    "Shift fast, right mouse button look, left button use the tool, 1 carve, 2 place, 3 paint, 4-9\n"
    "material, Esc quit.\n";

struct Options {
    std::string scene = "scenes/thesis.json";
    std::string script, screenshot, before, record;
    int frames = 0; // 0: until the window closes (headless: the script's end)
    bool headless = false, vsync = true;
    int width = 1280, height = 720;
    float renderScale = 0.0f; // 0: by device
};

Options parse(int argc, char** argv)
{
    Options o;
    auto value = [&](int& i) -> std::string {
        if (i + 1 >= argc) throw Error(std::string(argv[i]) + ": expects a value");
        return argv[++i];
    };
    auto integer = [&](int& i, int lo, int hi) {
        std::string flag = argv[i], text = value(i);
        char* end = nullptr;
        long v = std::strtol(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || v < lo || v > hi) throw Error(flag + ": expected an integer " + std::to_string(lo) + ".." + std::to_string(hi));
        return int(v);
    };
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--help") {
            std::fputs(kUsage, stdout);
            std::exit(0);
        } else if (a == "--scene") o.scene = value(i);
        else if (a == "--script") o.script = value(i);
        else if (a == "--screenshot") o.screenshot = value(i);
        else if (a == "--before") o.before = value(i);
        else if (a == "--record") o.record = value(i);
        else if (a == "--frames") o.frames = integer(i, 0, 10000000);
        else if (a == "--width") o.width = integer(i, 16, 16384);
        else if (a == "--height") o.height = integer(i, 16, 16384);
        else if (a == "--render-scale") {
            std::string text = value(i);
            char* end = nullptr;
            o.renderScale = std::strtof(text.c_str(), &end);
            if (text.empty() || *end != '\0' || !(o.renderScale >= 0.05f && o.renderScale <= 4.0f)) throw Error("--render-scale: expected 0.05..4");
        } else if (a == "--headless") o.headless = true;
        else if (a == "--no-vsync") o.vsync = false;
        else throw Error(a + ": unknown argument (see voxel-sandbox --help)");
    }
    if (o.headless && o.frames == 0 && o.script.empty()) throw Error("--headless needs --frames or --script (it has no window to close)");
    for (const std::string* png : {&o.screenshot, &o.before})
        if (!png->empty() && std::filesystem::path(*png).extension() != ".png") throw Error(*png + ": a screenshot is a .png file");
    return o;
}

RenderSettings scaled(RenderSettings settings, glm::ivec2 size, float scale)
{
    settings.width = std::max(1, int(float(size.x) * scale));
    settings.height = std::max(1, int(float(size.y) * scale));
    return settings;
}

void screenshot(Engine& engine, const std::string& file)
{
    const RenderSettings& s = engine.renderSettings();
    writePng(file, s.width, s.height, engine.readColor());
    std::printf("voxel-sandbox: wrote %s (%dx%d)\n", file.c_str(), s.width, s.height);
}

// Headless: the script's input frame by frame on the engine's own image.
int runHeadless(const Options& o, const Script& script)
{
    Engine engine;
    engine.loadScene(o.scene);
    const float scale = o.renderScale > 0.0f ? o.renderScale : 1.0f;
    engine.setRenderSettings(scaled(engine.renderSettings(), {o.width, o.height}, scale));
    Sandbox sandbox(engine);
    const int frames = o.frames > 0 ? o.frames : script.lastFrame() + 1;
    const uint64_t solidBefore = engine.worldSolidCount();
    int uses = 0;
    for (int frame = 0; frame < frames; ++frame) {
        std::optional<ToolUse> used = sandbox.update(script.input(frame), 1.0 / 60.0);
        if (used && used->hit) ++uses;
        if (frame == 0 && !o.before.empty()) { // the first frame, as a window would show it
            engine.render();
            screenshot(engine, o.before);
        }
    }
    FrameTimings timings = engine.render();
    if (!o.screenshot.empty()) screenshot(engine, o.screenshot);
    std::printf("voxel-sandbox: %d frames headless on %s, %d tool uses, world %llu -> %llu solid voxels, last frame %.2f ms GPU\n", frames,
                engine.deviceName().c_str(), uses, static_cast<unsigned long long>(solidBefore),
                static_cast<unsigned long long>(engine.worldSolidCount()), timings.totalMs);
    if (engine.validationMessageCount() > 0) throw Error(std::to_string(engine.validationMessageCount()) + " Vulkan validation message(s); see the log");
    return 0;
}

struct WindowInput {
    glm::dvec2 lastCursor{0.0};
    bool looking = false;
    bool clicked = false;
    bool screenshot = false;
    std::optional<Tool> tool;
    std::optional<MaterialId> material;
};

void onKey(GLFWwindow* window, int key, int, int action, int)
{
    if (action != GLFW_PRESS) return;
    auto* in = static_cast<WindowInput*>(glfwGetWindowUserPointer(window));
    if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(window, GLFW_TRUE);
    if (key == GLFW_KEY_1) in->tool = Tool::Carve;
    if (key == GLFW_KEY_2) in->tool = Tool::Place;
    if (key == GLFW_KEY_3) in->tool = Tool::Paint;
    if (key >= GLFW_KEY_4 && key <= GLFW_KEY_9) in->material = MaterialId(key - GLFW_KEY_4 + 1);
    if (key == GLFW_KEY_F12) in->screenshot = true;
}

void onMouseButton(GLFWwindow* window, int button, int action, int)
{
    auto* in = static_cast<WindowInput*>(glfwGetWindowUserPointer(window));
    if (button == GLFW_MOUSE_BUTTON_LEFT && action == GLFW_PRESS) in->clicked = true;
    if (button == GLFW_MOUSE_BUTTON_RIGHT) {
        in->looking = action == GLFW_PRESS;
        glfwGetCursorPos(window, &in->lastCursor.x, &in->lastCursor.y);
    }
}

int runWindowed(const Options& o, const Script& script)
{
    if (!glfwInit()) throw Error("no display for a window (use --headless)");
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    GLFWwindow* window = glfwCreateWindow(o.width, o.height, "voxel sandbox", nullptr, nullptr);
    if (!window) {
        glfwTerminate();
        throw Error("could not open a window (use --headless)");
    }
    WindowInput in;
    glfwSetWindowUserPointer(window, &in);
    glfwSetKeyCallback(window, onKey);
    glfwSetMouseButtonCallback(window, onMouseButton);
    int status = 0;
    {
        uint32_t count = 0;
        const char** names = glfwGetRequiredInstanceExtensions(&count);
        if (!names) throw Error("GLFW finds no Vulkan surface support on this display");
        EngineDesc desc;
        desc.presentation = true;
        desc.instanceExtensions.assign(names, names + count);
        Engine engine(desc);
        VkSurfaceKHR surface = VK_NULL_HANDLE;
        if (glfwCreateWindowSurface(engine.instance(), window, nullptr, &surface) != VK_SUCCESS) throw Error("could not make a Vulkan surface for the window");
        engine.setSurface(surface, o.vsync);
        engine.loadScene(o.scene);
        const bool cpu = engine.deviceName().find("llvmpipe") != std::string::npos;
        const float scale = o.renderScale > 0.0f ? o.renderScale : (cpu ? 0.5f : 1.0f);
        Sandbox sandbox(engine);
        Script recording;
        double last = glfwGetTime();
        int frame = 0;
        for (; !glfwWindowShouldClose(window) && (o.frames == 0 || frame < o.frames); ++frame) {
            glfwPollEvents();
            const double now = glfwGetTime();
            const double dt = std::min(now - last, 0.1);
            last = now;
            Input input = script.input(frame);
            auto down = [&](int key) { return glfwGetKey(window, key) == GLFW_PRESS ? 1.0f : 0.0f; };
            input.move += glm::vec3(down(GLFW_KEY_D) - down(GLFW_KEY_A), down(GLFW_KEY_E) - down(GLFW_KEY_Q), down(GLFW_KEY_W) - down(GLFW_KEY_S));
            input.fast = input.fast || down(GLFW_KEY_LEFT_SHIFT) > 0.0f;
            glm::dvec2 cursor;
            glfwGetCursorPos(window, &cursor.x, &cursor.y);
            // Right turns right (yaw towards the camera's right, -x at yaw 0), down looks down.
            if (in.looking) input.look -= glm::vec2(float(cursor.x - in.lastCursor.x), float(cursor.y - in.lastCursor.y)) * 0.004f;
            in.lastCursor = cursor;
            int windowWidth = 0, windowHeight = 0;
            glfwGetWindowSize(window, &windowWidth, &windowHeight);
            if (in.clicked && windowWidth > 0 && windowHeight > 0) input.useAt = glm::vec2(float(cursor.x / windowWidth), float(cursor.y / windowHeight));
            if (in.tool) input.tool = in.tool;
            if (in.material) input.material = in.material;
            in.clicked = false;
            in.tool.reset();
            in.material.reset();
            if (input.windowSize) glfwSetWindowSize(window, input.windowSize->x, input.windowSize->y);
            if (!o.record.empty()) recording.record(frame, input);
            sandbox.update(input, dt);
            const glm::ivec2 size = engine.surfaceSize();
            if (size.x == 0 || size.y == 0) continue; // minimised: the world goes on, nothing is drawn
            engine.setRenderSettings(scaled(engine.renderSettings(), size, scale));
            engine.render();
            if (frame == 0 && !o.before.empty()) screenshot(engine, o.before);
            if (in.screenshot) {
                char name[32];
                std::snprintf(name, sizeof(name), "sandbox-%04d.png", frame);
                screenshot(engine, name);
                in.screenshot = false;
            }
            engine.present();
            char title[160];
            std::snprintf(title, sizeof(title), "voxel sandbox: %s, material %d, %dx%d image", toolName(sandbox.tool()), int(sandbox.material()),
                          engine.renderSettings().width, engine.renderSettings().height);
            if (frame % 30 == 0) glfwSetWindowTitle(window, title);
        }
        if (!o.screenshot.empty()) screenshot(engine, o.screenshot);
        if (!o.record.empty()) recording.save(o.record);
        std::printf("voxel-sandbox: %d frames in a window on %s\n", frame, engine.deviceName().c_str());
        if (engine.validationMessageCount() > 0) status = 1;
    }
    glfwDestroyWindow(window);
    glfwTerminate();
    return status;
}

} // namespace
} // namespace voxel::game

int main(int argc, char** argv)
{
    try {
        voxel::game::Options options = voxel::game::parse(argc, argv);
        voxel::game::Script script = options.script.empty() ? voxel::game::Script{} : voxel::game::Script::load(options.script);
        const bool window = !options.headless && (std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY"));
        if (!options.headless && !window) throw voxel::Error("no display: run with --headless (and --script or --frames)");
        return window ? voxel::game::runWindowed(options, script) : voxel::game::runHeadless(options, script);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "voxel-sandbox: %s\n", e.what());
        return 1;
    }
}
