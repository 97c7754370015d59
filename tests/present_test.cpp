// Frames shown in a real window (GLFW; lavapipe presents to Xvfb): the surface made with the
// engine's instance, frames presented, a resize followed by a swapchain of the new size, vsync off
// and on again, validation clean. It needs a display: scripts/test.sh runs it under xvfb-run, and
// without one it says so and is skipped.
#include <chrono>
#include <cstdlib>
#include <thread>

#include <gtest/gtest.h>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include "voxel/engine.h"

namespace voxel {
namespace {

// Renders a frame of the surface's size and presents it; a swapchain gone out of date is made anew
// by the next present, so one retry.
bool renderAndPresent(Engine& engine)
{
    RenderSettings settings = engine.renderSettings();
    glm::ivec2 size = engine.surfaceSize();
    settings.width = std::max(1, size.x / 2); // a render scale of one half
    settings.height = std::max(1, size.y / 2);
    engine.setRenderSettings(settings);
    engine.render();
    return engine.present() || engine.present();
}

// Polls window events until the surface has the size asked for (a window manager may take a while).
bool waitForSize(GLFWwindow* window, Engine& engine, glm::ivec2 size)
{
    for (int i = 0; i < 200 && engine.surfaceSize() != size; ++i) {
        glfwPollEvents();
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    (void)window;
    return engine.surfaceSize() == size;
}

TEST(Present, FramesReachAWindowAndFollowItsSize)
{
    if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no display: scripts/test.sh runs this test under xvfb-run";
    ASSERT_EQ(glfwInit(), GLFW_TRUE);
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    GLFWwindow* window = glfwCreateWindow(160, 120, "voxel present test", nullptr, nullptr);
    ASSERT_NE(window, nullptr);
    uint32_t count = 0;
    const char** names = glfwGetRequiredInstanceExtensions(&count);
    ASSERT_NE(names, nullptr) << "GLFW found no Vulkan surface support";
    EngineDesc desc;
    desc.validation = true;
    desc.presentation = true;
    for (uint32_t i = 0; i < count; ++i) desc.instanceExtensions.push_back(names[i]);
    {
        Engine engine(desc);
        VkSurfaceKHR surface = VK_NULL_HANDLE;
        ASSERT_EQ(glfwCreateWindowSurface(engine.instance(), window, nullptr, &surface), VK_SUCCESS);
        engine.setSurface(surface);
        engine.createWorld({32, 16, 32});
        engine.queueEdit({fillBox({0, 0, 0}, {32, 4, 32}, 1)});
        engine.step();
        ASSERT_TRUE(waitForSize(window, engine, {160, 120}));
        for (int frame = 0; frame < 3; ++frame) EXPECT_TRUE(renderAndPresent(engine)) << "frame " << frame;

        glfwSetWindowSize(window, 240, 100);
        ASSERT_TRUE(waitForSize(window, engine, {240, 100})) << "the window did not take its new size";
        EXPECT_TRUE(renderAndPresent(engine));
        EXPECT_EQ(engine.renderSettings().width, 120);

        engine.setVsync(false);
        EXPECT_TRUE(renderAndPresent(engine));
        engine.setVsync(true);
        EXPECT_TRUE(renderAndPresent(engine));
        engine.setSurface(VK_NULL_HANDLE); // headless again: rendering goes on
        engine.render();
        EXPECT_EQ(engine.validationMessageCount(), 0u);
    }
    glfwDestroyWindow(window);
    glfwTerminate();
}

} // namespace
} // namespace voxel
