// Presentation to a window surface the caller made (with GLFW, say): a swapchain of the surface's
// current size that each present() blits a finished image into and shows. It follows the surface:
// a new size or an out-of-date swapchain makes a new one, a minimised window (size 0) shows nothing.
#pragma once
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/context.h"
#include "gpu/resources.h"

namespace voxel::gpu {

class Swapchain {
public:
    // The context must have been made with VK_KHR_swapchain among its device extensions and a queue
    // that can present to the surface (checked: an Error otherwise). vsync: FIFO, else MAILBOX or
    // IMMEDIATE where the surface offers them.
    Swapchain(Context& context, VkSurfaceKHR surface, bool vsync);
    ~Swapchain();
    Swapchain(const Swapchain&) = delete;
    Swapchain& operator=(const Swapchain&) = delete;

    // Blits `image` (GENERAL layout, TRANSFER_SRC usage) scaled to the whole swapchain image and
    // presents it; waits until the GPU is done with it. Returns false when nothing was shown (a
    // minimised window); a swapchain that went out of date is made anew for the next call.
    bool present(Image& image, VkExtent2D imageSize);
    // The size of the swapchain's images (what the window shows), {0, 0} while minimised.
    VkExtent2D extent() const { return extent_; }
    void setVsync(bool vsync);
    bool vsync() const { return vsync_; }
    // Swapchains made so far: the first, then one per resize or loss.
    int generation() const { return generation_; }

private:
    void create();
    void destroySwapchain();

    Context& context_;
    VkSurfaceKHR surface_;
    bool vsync_;
    bool stale_ = true;
    int generation_ = 0;
    VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
    VkFormat format_ = VK_FORMAT_UNDEFINED;
    VkExtent2D extent_{0, 0};
    std::vector<VkImage> images_;
    VkSemaphore acquired_ = VK_NULL_HANDLE, finished_ = VK_NULL_HANDLE;
    VkFence fence_ = VK_NULL_HANDLE;
};

} // namespace voxel::gpu
