// Vulkan instance, physical device choice, logical device and compute queue; knows nothing about
// voxels. Headless by default; a caller that wants a window passes the surface extensions and checks
// presentSupport() later. The Khronos validation layer, when on, reports through our log and every
// warning or error is counted so tests can demand zero.
#pragma once
#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace voxel::gpu {

struct ContextDesc {
    // Validation: on when requested here or when VOXEL_VALIDATION=1 is set in the environment.
    bool validation = false;
    // Device choice: substring of the device name or its index; "" falls back to VOXEL_DEVICE, then to
    // the first discrete GPU, then the first device.
    std::string device;
    std::vector<const char*> instanceExtensions; // e.g. from glfwGetRequiredInstanceExtensions
    std::vector<const char*> deviceExtensions;   // e.g. VK_KHR_swapchain for a window
    // Shader statistics (registers, instruction counts) of every pipeline, where the driver offers
    // VK_KHR_pipeline_executable_properties; also on with VOXEL_PIPELINE_STATISTICS=1.
    bool pipelineStatistics = false;
};

// Throws voxel::Error with the Vulkan result's name if a call fails.
void check(VkResult result, const char* what);

class Context {
public:
    explicit Context(const ContextDesc& desc = {});
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physicalDevice() const { return physicalDevice_; }
    VkDevice device() const { return device_; }
    VkQueue queue() const { return queue_; }
    uint32_t queueFamily() const { return queueFamily_; }
    VkCommandPool commandPool() const { return commandPool_; }
    const VkPhysicalDeviceProperties& properties() const { return properties_; }
    std::string deviceName() const { return properties_.deviceName; }
    bool validationEnabled() const { return validation_; }
    bool pipelineStatisticsEnabled() const { return pipelineStatistics_; }

    // Validation messages (warnings and errors) seen since creation or the last clear.
    uint32_t validationMessageCount() const { return validationCount_.load(); }
    std::vector<std::string> validationMessages() const;
    void clearValidationMessages();

    uint32_t findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags wanted) const;
    VkDeviceSize deviceLocalHeapSize() const;

    // Records commands into a fresh command buffer, submits, waits. For uploads, builds and tests;
    // frame loops use their own command buffers.
    void submitAndWait(const std::function<void(VkCommandBuffer)>& record);

    // Called by the debug messenger callback.
    void onValidationMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity, const char* message);

private:
    bool validation_ = false;
    bool pipelineStatistics_ = false;
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkPhysicalDevice physicalDevice_ = VK_NULL_HANDLE;
    VkPhysicalDeviceProperties properties_{};
    VkPhysicalDeviceMemoryProperties memoryProperties_{};
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t queueFamily_ = 0;
    VkCommandPool commandPool_ = VK_NULL_HANDLE;
    VkFence fence_ = VK_NULL_HANDLE;

    mutable std::mutex messageMutex_;
    std::vector<std::string> messages_;
    std::atomic<uint32_t> validationCount_{0};
};

} // namespace voxel::gpu
