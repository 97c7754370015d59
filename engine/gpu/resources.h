// RAII GPU resources made from small create-info structs with defaults: buffers, images, compute
// pipelines (with their descriptor layouts), descriptor sets and timestamp queries. One memory allocation per resource: the engine holds a handful of large
// resources, so a sub-allocator would not pay for itself yet.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/context.h"

namespace voxel::gpu {

enum class MemoryUsage { DeviceLocal, HostVisible };

struct BufferDesc {
    VkDeviceSize size = 0;
    VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    MemoryUsage memory = MemoryUsage::DeviceLocal;
    const char* name = "buffer";
};

class Buffer {
public:
    Buffer() = default;
    Buffer(Context& context, const BufferDesc& desc);
    ~Buffer();
    Buffer(Buffer&& other) noexcept;
    Buffer& operator=(Buffer&& other) noexcept;

    VkBuffer handle() const { return buffer_; }
    VkDeviceSize size() const { return size_; }
    void* mapped() const { return mapped_; } // host-visible buffers only
    explicit operator bool() const { return buffer_ != VK_NULL_HANDLE; }

    // Copies through a staging buffer when the memory is device-local. Blocking.
    void upload(const void* data, VkDeviceSize bytes, VkDeviceSize offset = 0);
    void download(void* data, VkDeviceSize bytes, VkDeviceSize offset = 0) const;
    template <typename T> std::vector<T> downloadAll() const
    {
        std::vector<T> out(size_ / sizeof(T));
        download(out.data(), out.size() * sizeof(T));
        return out;
    }

private:
    void destroy();
    Context* context_ = nullptr;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkDeviceSize size_ = 0;
    void* mapped_ = nullptr;
};

struct ImageDesc {
    VkImageType type = VK_IMAGE_TYPE_2D;
    VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
    VkExtent3D extent{1, 1, 1};
    VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    const char* name = "image";
};

// Images live in VK_IMAGE_LAYOUT_GENERAL for their whole life: every pass here is compute or a copy.
class Image {
public:
    Image() = default;
    Image(Context& context, const ImageDesc& desc);
    ~Image();
    Image(Image&& other) noexcept;
    Image& operator=(Image&& other) noexcept;

    VkImage handle() const { return image_; }
    VkImageView view() const { return view_; }
    VkExtent3D extent() const { return extent_; }
    VkFormat format() const { return format_; }
    VkDeviceSize memorySize() const { return memorySize_; }
    explicit operator bool() const { return image_ != VK_NULL_HANDLE; }

    // Whole-image or region copies through a staging buffer; `texelBytes` per texel.
    void upload(const void* data, VkDeviceSize bytes, VkOffset3D offset = {0, 0, 0}, VkExtent3D extent = {0, 0, 0});
    void download(void* data, VkDeviceSize bytes) const;

private:
    void destroy();
    Context* context_ = nullptr;
    VkImage image_ = VK_NULL_HANDLE;
    VkImageView view_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkExtent3D extent_{};
    VkFormat format_ = VK_FORMAT_UNDEFINED;
    VkDeviceSize memorySize_ = 0;
};

struct PipelineDesc {
    std::span<const uint32_t> spirv;
    std::vector<VkDescriptorType> bindings; // binding i has type bindings[i]
    uint32_t pushConstantBytes = 0;
    const char* name = "pipeline";
    std::vector<uint32_t> specialization; // value of specialization constant i (constant_id = i)
};

// What a pipeline owns: the pipeline, its layout of one descriptor set (binding i has type
// bindings()[i]) and a push constant range, and the set layout DescriptorSet allocates from.
class Pipeline {
public:
    VkPipeline handle() const { return pipeline_; }
    VkPipelineLayout layout() const { return layout_; }
    VkDescriptorSetLayout setLayout() const { return setLayout_; }
    const std::vector<VkDescriptorType>& bindings() const { return bindings_; }

protected:
    Pipeline() = default;
    // The set layout and the pipeline layout, every binding and the push constants seen by `stage`;
    // the derived class makes pipeline_.
    Pipeline(Context& context, const std::vector<VkDescriptorType>& bindings, VkShaderStageFlags stage, uint32_t pushConstantBytes);
    ~Pipeline();
    Pipeline(Pipeline&& other) noexcept;
    Pipeline& operator=(Pipeline&& other) noexcept;

    Context* context_ = nullptr;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;

private:
    void destroy();
    VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
    std::vector<VkDescriptorType> bindings_;
};

class ComputePipeline : public Pipeline {
public:
    ComputePipeline() = default;
    ComputePipeline(Context& context, const PipelineDesc& desc);

    void bind(VkCommandBuffer cmd, VkDescriptorSet set) const;
    void pushConstants(VkCommandBuffer cmd, const void* data, uint32_t bytes) const;
    // The driver's statistics of the compiled shader ("name = value; ..."), empty unless the context
    // has pipeline statistics on.
    std::string statistics() const;
};

// One descriptor set with its own small pool, matching a pipeline's bindings.
class DescriptorSet {
public:
    DescriptorSet() = default;
    DescriptorSet(Context& context, const Pipeline& pipeline);
    ~DescriptorSet();
    DescriptorSet(DescriptorSet&& other) noexcept;
    DescriptorSet& operator=(DescriptorSet&& other) noexcept;

    VkDescriptorSet handle() const { return set_; }
    DescriptorSet& bind(uint32_t binding, const Buffer& buffer);
    DescriptorSet& bind(uint32_t binding, const Image& image);

private:
    void destroy();
    Context* context_ = nullptr;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    VkDescriptorSet set_ = VK_NULL_HANDLE;
    std::vector<VkDescriptorType> types_;
};

// A ring of timestamp queries read back in milliseconds.
class TimestampQueries {
public:
    TimestampQueries(Context& context, uint32_t count);
    ~TimestampQueries();
    TimestampQueries(const TimestampQueries&) = delete;
    TimestampQueries& operator=(const TimestampQueries&) = delete;

    void reset(VkCommandBuffer cmd);
    void write(VkCommandBuffer cmd, uint32_t index, VkPipelineStageFlagBits stage = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
    // The first `written` queries' times in milliseconds after query 0 of the last submitted batch
    // (blocks until ready).
    std::vector<double> readMilliseconds(uint32_t written) const;
    double elapsedMs(uint32_t from, uint32_t to) const;

private:
    Context& context_;
    VkQueryPool pool_ = VK_NULL_HANDLE;
    uint32_t count_;
    double periodNs_;
    uint64_t validMask_;
};

// A full compute->compute/transfer memory barrier: the passes here are few and large, so precise
// per-resource barriers buy nothing measurable.
void computeBarrier(VkCommandBuffer cmd);
// Compute/transfer writes -> compute shader reads and indirect dispatch arguments.
void indirectBarrier(VkCommandBuffer cmd);

} // namespace voxel::gpu
