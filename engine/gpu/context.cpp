// Context: instance/device creation, device selection and validation-message plumbing.
#include "gpu/context.h"

#include <cstdlib>
#include <cstring>

#include "core/env.h"
#include "core/error.h"
#include "core/log.h"

namespace voxel::gpu {
namespace {

const char* resultName(VkResult r)
{
    switch (r) {
#define CASE(x) case x: return #x;
        CASE(VK_SUCCESS) CASE(VK_NOT_READY) CASE(VK_TIMEOUT) CASE(VK_INCOMPLETE)
        CASE(VK_ERROR_OUT_OF_HOST_MEMORY) CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        CASE(VK_ERROR_INITIALIZATION_FAILED) CASE(VK_ERROR_DEVICE_LOST) CASE(VK_ERROR_MEMORY_MAP_FAILED)
        CASE(VK_ERROR_LAYER_NOT_PRESENT) CASE(VK_ERROR_EXTENSION_NOT_PRESENT) CASE(VK_ERROR_FEATURE_NOT_PRESENT)
        CASE(VK_ERROR_INCOMPATIBLE_DRIVER) CASE(VK_ERROR_TOO_MANY_OBJECTS) CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
        CASE(VK_ERROR_OUT_OF_DATE_KHR) CASE(VK_SUBOPTIMAL_KHR) CASE(VK_ERROR_SURFACE_LOST_KHR)
#undef CASE
    default: return "VkResult error";
    }
}

VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                             VkDebugUtilsMessageTypeFlagsEXT,
                                             const VkDebugUtilsMessengerCallbackDataEXT* data, void* user)
{
    static_cast<Context*>(user)->onValidationMessage(severity, data->pMessage ? data->pMessage : "");
    return VK_FALSE;
}

bool hasLayer(const char* name)
{
    uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> layers(count);
    vkEnumerateInstanceLayerProperties(&count, layers.data());
    for (auto& l : layers)
        if (std::strcmp(l.layerName, name) == 0) return true;
    return false;
}

} // namespace

void check(VkResult result, const char* what)
{
    if (result != VK_SUCCESS) throw Error(concat("Vulkan: ", what, " failed: ", resultName(result)));
}

Context::Context(const ContextDesc& desc)
{
    validation_ = desc.validation || envFlag("VOXEL_VALIDATION");
    const char* validationLayer = "VK_LAYER_KHRONOS_validation";
    if (validation_ && !hasLayer(validationLayer))
        throw Error("Vulkan validation requested but VK_LAYER_KHRONOS_validation is not installed "
                    "(Debian: vulkan-validationlayers)");

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "voxel";
    app.pEngineName = "voxel";
    app.apiVersion = VK_API_VERSION_1_2;

    std::vector<const char*> extensions = desc.instanceExtensions;
    std::vector<const char*> layers;
    if (validation_) {
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
        layers.push_back(validationLayer);
    }
    VkDebugUtilsMessengerCreateInfoEXT messengerInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messengerInfo.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messengerInfo.pfnUserCallback = debugCallback;
    messengerInfo.pUserData = this;

    VkInstanceCreateInfo instanceInfo{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    instanceInfo.pApplicationInfo = &app;
    instanceInfo.enabledExtensionCount = uint32_t(extensions.size());
    instanceInfo.ppEnabledExtensionNames = extensions.data();
    instanceInfo.enabledLayerCount = uint32_t(layers.size());
    instanceInfo.ppEnabledLayerNames = layers.data();
    if (validation_) instanceInfo.pNext = &messengerInfo; // catches messages from vkCreateInstance itself
    check(vkCreateInstance(&instanceInfo, nullptr, &instance_), "vkCreateInstance");

    if (validation_) {
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
        if (create) check(create(instance_, &messengerInfo, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
    }

    uint32_t deviceCount = 0;
    vkEnumeratePhysicalDevices(instance_, &deviceCount, nullptr);
    require(deviceCount > 0, "Vulkan: no physical device found (install mesa-vulkan-drivers for lavapipe)");
    std::vector<VkPhysicalDevice> devices(deviceCount);
    vkEnumeratePhysicalDevices(instance_, &deviceCount, devices.data());

    std::string wanted = desc.device;
    if (wanted.empty() && std::getenv("VOXEL_DEVICE")) wanted = std::getenv("VOXEL_DEVICE");
    int chosen = -1;
    std::string available;
    for (uint32_t i = 0; i < deviceCount; ++i) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(devices[i], &p);
        available += concat(available.empty() ? "" : ", ", i, ": ", p.deviceName);
        if (!wanted.empty()) {
            bool byIndex = wanted.find_first_not_of("0123456789") == std::string::npos && std::stoul(wanted) == i;
            if (chosen < 0 && (byIndex || std::string(p.deviceName).find(wanted) != std::string::npos)) chosen = int(i);
        } else if (chosen < 0 && p.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU) {
            chosen = int(i);
        }
    }
    if (!wanted.empty() && chosen < 0) throw Error(concat("Vulkan: no device matches '", wanted, "' (available: ", available, ")"));
    if (chosen < 0) chosen = 0;
    physicalDevice_ = devices[size_t(chosen)];
    vkGetPhysicalDeviceProperties(physicalDevice_, &properties_);
    vkGetPhysicalDeviceMemoryProperties(physicalDevice_, &memoryProperties_);

    uint32_t familyCount = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physicalDevice_, &familyCount, nullptr);
    std::vector<VkQueueFamilyProperties> families(familyCount);
    vkGetPhysicalDeviceQueueFamilyProperties(physicalDevice_, &familyCount, families.data());
    bool found = false;
    for (uint32_t i = 0; i < familyCount; ++i) {
        // A graphics+compute family can also present on every desktop driver we target.
        if ((families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) && families[i].timestampValidBits > 0) {
            queueFamily_ = i;
            found = true;
            if (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) break;
        }
    }
    require(found, "Vulkan: the device has no compute queue with timestamps");

    float priority = 1.0f;
    VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queueInfo.queueFamilyIndex = queueFamily_;
    queueInfo.queueCount = 1;
    queueInfo.pQueuePriorities = &priority;

    VkPhysicalDeviceFeatures supported{};
    vkGetPhysicalDeviceFeatures(physicalDevice_, &supported);
    VkPhysicalDeviceFeatures features{};
    features.shaderInt64 = supported.shaderInt64;
    std::vector<const char*> deviceExtensions = desc.deviceExtensions;
    VkPhysicalDevicePipelineExecutablePropertiesFeaturesKHR executableFeatures{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PIPELINE_EXECUTABLE_PROPERTIES_FEATURES_KHR};
    if (desc.pipelineStatistics || envFlag("VOXEL_PIPELINE_STATISTICS")) {
        uint32_t count = 0;
        vkEnumerateDeviceExtensionProperties(physicalDevice_, nullptr, &count, nullptr);
        std::vector<VkExtensionProperties> available(count);
        vkEnumerateDeviceExtensionProperties(physicalDevice_, nullptr, &count, available.data());
        for (const auto& e : available)
            if (std::string(e.extensionName) == VK_KHR_PIPELINE_EXECUTABLE_PROPERTIES_EXTENSION_NAME) pipelineStatistics_ = true;
        if (pipelineStatistics_) {
            deviceExtensions.push_back(VK_KHR_PIPELINE_EXECUTABLE_PROPERTIES_EXTENSION_NAME);
            executableFeatures.pipelineExecutableInfo = VK_TRUE;
        } else {
            logWarning("Vulkan: the device offers no pipeline statistics (VK_KHR_pipeline_executable_properties)");
        }
    }

    VkDeviceCreateInfo deviceInfo{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    deviceInfo.pNext = pipelineStatistics_ ? &executableFeatures : nullptr;
    deviceInfo.queueCreateInfoCount = 1;
    deviceInfo.pQueueCreateInfos = &queueInfo;
    deviceInfo.enabledExtensionCount = uint32_t(deviceExtensions.size());
    deviceInfo.ppEnabledExtensionNames = deviceExtensions.data();
    deviceInfo.pEnabledFeatures = &features;
    check(vkCreateDevice(physicalDevice_, &deviceInfo, nullptr, &device_), "vkCreateDevice");
    vkGetDeviceQueue(device_, queueFamily_, 0, &queue_);

    VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    poolInfo.queueFamilyIndex = queueFamily_;
    check(vkCreateCommandPool(device_, &poolInfo, nullptr, &commandPool_), "vkCreateCommandPool");
    VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    check(vkCreateFence(device_, &fenceInfo, nullptr, &fence_), "vkCreateFence");
    logInfo("Vulkan device: ", properties_.deviceName, validation_ ? " (validation on)" : "");
}

Context::~Context()
{
    if (device_) {
        vkDeviceWaitIdle(device_);
        vkDestroyFence(device_, fence_, nullptr);
        vkDestroyCommandPool(device_, commandPool_, nullptr);
        vkDestroyDevice(device_, nullptr);
    }
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(instance_, messenger_, nullptr);
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
}

void Context::onValidationMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity, const char* message)
{
    bool isError = severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    {
        std::lock_guard lock(messageMutex_);
        messages_.emplace_back(message);
    }
    validationCount_++;
    if (isError) logError("validation: ", message);
    else logWarning("validation: ", message);
}

std::vector<std::string> Context::validationMessages() const
{
    std::lock_guard lock(messageMutex_);
    return messages_;
}

void Context::clearValidationMessages()
{
    std::lock_guard lock(messageMutex_);
    messages_.clear();
    validationCount_ = 0;
}

uint32_t Context::findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags wanted) const
{
    for (uint32_t i = 0; i < memoryProperties_.memoryTypeCount; ++i)
        if ((typeBits & (1u << i)) && (memoryProperties_.memoryTypes[i].propertyFlags & wanted) == wanted) return i;
    throw Error("Vulkan: no memory type with the wanted properties");
}

VkDeviceSize Context::deviceLocalHeapSize() const
{
    VkDeviceSize best = 0;
    for (uint32_t i = 0; i < memoryProperties_.memoryHeapCount; ++i)
        if (memoryProperties_.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
            best = std::max(best, memoryProperties_.memoryHeaps[i].size);
    return best;
}

void Context::submitAndWait(const std::function<void(VkCommandBuffer)>& record)
{
    VkCommandBufferAllocateInfo allocInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    allocInfo.commandPool = commandPool_;
    allocInfo.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    allocInfo.commandBufferCount = 1;
    VkCommandBuffer cmd;
    check(vkAllocateCommandBuffers(device_, &allocInfo, &cmd), "vkAllocateCommandBuffers");
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vkBeginCommandBuffer(cmd, &begin);
    record(cmd);
    check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    check(vkResetFences(device_, 1, &fence_), "vkResetFences");
    check(vkQueueSubmit(queue_, 1, &submit, fence_), "vkQueueSubmit");
    VkResult waited = vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX);
    vkFreeCommandBuffers(device_, commandPool_, 1, &cmd);
    check(waited, "vkWaitForFences");
}

} // namespace voxel::gpu
