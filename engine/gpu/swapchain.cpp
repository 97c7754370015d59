// Swapchain: made for the surface's current size, blitted into and presented; made anew when the
// surface changes size or reports the swapchain out of date.
#include "gpu/swapchain.h"

#include <algorithm>
#include <limits>

#include "core/error.h"
#include "core/log.h"

namespace voxel::gpu {

Swapchain::Swapchain(Context& context, VkSurfaceKHR surface, bool vsync) : context_(context), surface_(surface), vsync_(vsync)
{
    require(surface != VK_NULL_HANDLE, "swapchain: no surface");
    VkBool32 supported = VK_FALSE;
    check(vkGetPhysicalDeviceSurfaceSupportKHR(context.physicalDevice(), context.queueFamily(), surface, &supported), "vkGetPhysicalDeviceSurfaceSupportKHR");
    require(supported == VK_TRUE, concat("swapchain: the queue of ", context.deviceName(), " cannot present to this surface"));
    VkSemaphoreCreateInfo semaphoreInfo{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    check(vkCreateSemaphore(context.device(), &semaphoreInfo, nullptr, &acquired_), "vkCreateSemaphore");
    check(vkCreateSemaphore(context.device(), &semaphoreInfo, nullptr, &finished_), "vkCreateSemaphore");
    VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    check(vkCreateFence(context.device(), &fenceInfo, nullptr, &fence_), "vkCreateFence");
}

Swapchain::~Swapchain()
{
    vkDeviceWaitIdle(context_.device());
    destroySwapchain();
    vkDestroyFence(context_.device(), fence_, nullptr);
    vkDestroySemaphore(context_.device(), finished_, nullptr);
    vkDestroySemaphore(context_.device(), acquired_, nullptr);
}

void Swapchain::destroySwapchain()
{
    if (swapchain_ != VK_NULL_HANDLE) vkDestroySwapchainKHR(context_.device(), swapchain_, nullptr);
    swapchain_ = VK_NULL_HANDLE;
    images_.clear();
}

void Swapchain::setVsync(bool vsync)
{
    if (vsync != vsync_) stale_ = true;
    vsync_ = vsync;
}

void Swapchain::create()
{
    VkPhysicalDevice gpu = context_.physicalDevice();
    VkSurfaceCapabilitiesKHR caps{};
    check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(gpu, surface_, &caps), "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
    // A minimised window has no size: nothing to make until it has one again.
    VkExtent2D extent = caps.currentExtent;
    if (extent.width == std::numeric_limits<uint32_t>::max()) extent = caps.minImageExtent;
    if (extent.width == 0 || extent.height == 0) {
        extent_ = {0, 0};
        return;
    }
    require((caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT) != 0, "swapchain: the surface's images cannot be copied into");

    uint32_t count = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(gpu, surface_, &count, nullptr);
    std::vector<VkSurfaceFormatKHR> formats(count);
    vkGetPhysicalDeviceSurfaceFormatsKHR(gpu, surface_, &count, formats.data());
    require(!formats.empty(), "swapchain: the surface offers no format");
    // The renderer's bytes are already display-encoded, so a UNORM format shows them as a PNG would.
    VkSurfaceFormatKHR format = formats.front();
    for (const VkSurfaceFormatKHR& f : formats)
        if ((f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
            format = f;
            break;
        }

    vkGetPhysicalDeviceSurfacePresentModesKHR(gpu, surface_, &count, nullptr);
    std::vector<VkPresentModeKHR> modes(count);
    vkGetPhysicalDeviceSurfacePresentModesKHR(gpu, surface_, &count, modes.data());
    VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR; // always offered
    if (!vsync_)
        for (VkPresentModeKHR wanted : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR})
            if (std::find(modes.begin(), modes.end(), wanted) != modes.end()) {
                mode = wanted;
                break;
            }

    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = surface_;
    info.minImageCount = caps.maxImageCount == 0 ? caps.minImageCount + 1 : std::min(caps.minImageCount + 1, caps.maxImageCount);
    info.imageFormat = format.format;
    info.imageColorSpace = format.colorSpace;
    info.imageExtent = extent;
    info.imageArrayLayers = 1;
    info.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = caps.currentTransform;
    info.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    for (VkCompositeAlphaFlagBitsKHR alpha : {VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR, VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR, VK_COMPOSITE_ALPHA_PRE_MULTIPLIED_BIT_KHR,
                                              VK_COMPOSITE_ALPHA_POST_MULTIPLIED_BIT_KHR})
        if (caps.supportedCompositeAlpha & alpha) {
            info.compositeAlpha = alpha;
            break;
        }
    info.presentMode = mode;
    info.clipped = VK_TRUE;
    info.oldSwapchain = swapchain_;
    VkSwapchainKHR created = VK_NULL_HANDLE;
    vkDeviceWaitIdle(context_.device()); // the old swapchain's images may still be in use
    check(vkCreateSwapchainKHR(context_.device(), &info, nullptr, &created), "vkCreateSwapchainKHR");
    destroySwapchain();
    swapchain_ = created;
    format_ = format.format;
    extent_ = extent;
    vkGetSwapchainImagesKHR(context_.device(), swapchain_, &count, nullptr);
    images_.resize(count);
    vkGetSwapchainImagesKHR(context_.device(), swapchain_, &count, images_.data());
    stale_ = false;
    ++generation_;
    logDebug("swapchain ", generation_, ": ", extent.width, "x", extent.height, ", ", count, " images, present mode ", int(mode));
}

bool Swapchain::present(Image& image, VkExtent2D imageSize)
{
    // A resize shows in the surface's size before (or instead of) an out-of-date result.
    VkSurfaceCapabilitiesKHR caps{};
    check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(context_.physicalDevice(), surface_, &caps), "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
    if (caps.currentExtent.width != std::numeric_limits<uint32_t>::max() &&
        (caps.currentExtent.width != extent_.width || caps.currentExtent.height != extent_.height))
        stale_ = true;
    if (stale_) create();
    if (extent_.width == 0 || extent_.height == 0) return false;

    uint32_t index = 0;
    VkResult acquired = vkAcquireNextImageKHR(context_.device(), swapchain_, std::numeric_limits<uint64_t>::max(), acquired_, VK_NULL_HANDLE, &index);
    if (acquired == VK_ERROR_OUT_OF_DATE_KHR) {
        stale_ = true;
        return false;
    }
    if (acquired != VK_SUBOPTIMAL_KHR) check(acquired, "vkAcquireNextImageKHR");

    VkCommandBufferAllocateInfo allocate{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    allocate.commandPool = context_.commandPool();
    allocate.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    allocate.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    check(vkAllocateCommandBuffers(context_.device(), &allocate, &cmd), "vkAllocateCommandBuffers");
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vkBeginCommandBuffer(cmd, &begin);

    // The frame's compute writes before the blit's read; the swapchain image from "whatever it held"
    // to a copy target, then to presentation.
    VkImageMemoryBarrier barriers[2]{};
    barriers[0] = {VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    barriers[0].srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    barriers[0].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    barriers[0].oldLayout = VK_IMAGE_LAYOUT_GENERAL; // every image here lives in GENERAL; the blit reads in its own layout
    barriers[0].newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    barriers[0].srcQueueFamilyIndex = barriers[0].dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barriers[0].image = image.handle();
    barriers[0].subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    barriers[1] = barriers[0];
    barriers[1].srcAccessMask = 0;
    barriers[1].dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barriers[1].oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    barriers[1].newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    barriers[1].image = images_[index];
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0,
                         nullptr, 2, barriers);
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.srcOffsets[1] = {int32_t(imageSize.width), int32_t(imageSize.height), 1};
    blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.dstOffsets[1] = {int32_t(extent_.width), int32_t(extent_.height), 1};
    vkCmdBlitImage(cmd, image.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, images_[index], VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit,
                   VK_FILTER_LINEAR);
    VkImageMemoryBarrier after[2] = {barriers[0], barriers[1]};
    after[0].srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT; // back to GENERAL before the next frame writes it
    after[0].dstAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT;
    after[0].oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    after[0].newLayout = VK_IMAGE_LAYOUT_GENERAL;
    after[1].srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    after[1].dstAccessMask = 0;
    after[1].oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    after[1].newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0, 0, nullptr,
                         0, nullptr, 2, after);
    check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");

    VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_TRANSFER_BIT;
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.waitSemaphoreCount = 1;
    submit.pWaitSemaphores = &acquired_;
    submit.pWaitDstStageMask = &waitStage;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    submit.signalSemaphoreCount = 1;
    submit.pSignalSemaphores = &finished_;
    vkResetFences(context_.device(), 1, &fence_);
    check(vkQueueSubmit(context_.queue(), 1, &submit, fence_), "vkQueueSubmit");

    VkPresentInfoKHR present{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    present.waitSemaphoreCount = 1;
    present.pWaitSemaphores = &finished_;
    present.swapchainCount = 1;
    present.pSwapchains = &swapchain_;
    present.pImageIndices = &index;
    VkResult presented = vkQueuePresentKHR(context_.queue(), &present);
    // Waiting here keeps one image in flight, so the semaphores and the source image are free
    // again when present() returns.
    check(vkWaitForFences(context_.device(), 1, &fence_, VK_TRUE, std::numeric_limits<uint64_t>::max()), "vkWaitForFences");
    vkFreeCommandBuffers(context_.device(), context_.commandPool(), 1, &cmd);
    if (presented == VK_ERROR_OUT_OF_DATE_KHR) {
        // The present may not have waited on `finished_`: a fresh one, so no wait is left pending.
        vkDeviceWaitIdle(context_.device());
        vkDestroySemaphore(context_.device(), finished_, nullptr);
        VkSemaphoreCreateInfo semaphoreInfo{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        check(vkCreateSemaphore(context_.device(), &semaphoreInfo, nullptr, &finished_), "vkCreateSemaphore");
    }
    if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR || acquired == VK_SUBOPTIMAL_KHR) {
        stale_ = true;
        return presented != VK_ERROR_OUT_OF_DATE_KHR;
    }
    check(presented, "vkQueuePresentKHR");
    return true;
}

} // namespace voxel::gpu
