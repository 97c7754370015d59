// RAII resource implementations.
#include "gpu/resources.h"

#include <algorithm>
#include <cstring>
#include <utility>

#include "core/error.h"
#include "core/log.h"

namespace voxel::gpu {
namespace {

VkDeviceMemory allocateMemory(Context& context, VkMemoryRequirements req, VkMemoryPropertyFlags flags, const char* name)
{
    VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = req.size;
    info.memoryTypeIndex = context.findMemoryType(req.memoryTypeBits, flags);
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkResult r = vkAllocateMemory(context.device(), &info, nullptr, &memory);
    if (r != VK_SUCCESS)
        throw Error(concat("GPU: cannot allocate ", req.size, " bytes for ", name,
                           r == VK_ERROR_OUT_OF_DEVICE_MEMORY ? " (out of device memory)" : ""));
    return memory;
}

template <typename T> void moveFrom(T& self, T& other) { std::swap(self, other); }

VkShaderModule createShaderModule(Context& context, std::span<const uint32_t> spirv)
{
    VkShaderModuleCreateInfo moduleInfo{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    moduleInfo.codeSize = spirv.size_bytes();
    moduleInfo.pCode = spirv.data();
    VkShaderModule module;
    check(vkCreateShaderModule(context.device(), &moduleInfo, nullptr, &module), "vkCreateShaderModule");
    return module;
}

} // namespace

// ---------------------------------------------------------------- Buffer

Buffer::Buffer(Context& context, const BufferDesc& desc) : context_(&context), size_(desc.size)
{
    require(desc.size > 0, concat("GPU: ", desc.name, " of zero size"));
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = desc.size;
    info.usage = desc.usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    check(vkCreateBuffer(context.device(), &info, nullptr, &buffer_), "vkCreateBuffer");
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(context.device(), buffer_, &req);
    VkMemoryPropertyFlags flags = desc.memory == MemoryUsage::HostVisible
                                      ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                                      : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
    memory_ = allocateMemory(context, req, flags, desc.name);
    check(vkBindBufferMemory(context.device(), buffer_, memory_, 0), "vkBindBufferMemory");
    if (desc.memory == MemoryUsage::HostVisible)
        check(vkMapMemory(context.device(), memory_, 0, VK_WHOLE_SIZE, 0, &mapped_), "vkMapMemory");
}

Buffer::~Buffer() { destroy(); }
Buffer::Buffer(Buffer&& other) noexcept { *this = std::move(other); }
Buffer& Buffer::operator=(Buffer&& other) noexcept
{
    if (this != &other) {
        destroy();
        std::swap(context_, other.context_);
        std::swap(buffer_, other.buffer_);
        std::swap(memory_, other.memory_);
        std::swap(size_, other.size_);
        std::swap(mapped_, other.mapped_);
    }
    return *this;
}

void Buffer::destroy()
{
    if (!context_) return;
    if (buffer_) vkDestroyBuffer(context_->device(), buffer_, nullptr);
    if (memory_) vkFreeMemory(context_->device(), memory_, nullptr);
    buffer_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
    mapped_ = nullptr;
    context_ = nullptr;
}

void Buffer::upload(const void* data, VkDeviceSize bytes, VkDeviceSize offset)
{
    require(offset + bytes <= size_, "GPU: buffer upload out of range");
    if (bytes == 0) return;
    if (mapped_) {
        std::memcpy(static_cast<char*>(mapped_) + offset, data, bytes);
        return;
    }
    Buffer staging(*context_, {bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::HostVisible, "staging"});
    std::memcpy(staging.mapped(), data, bytes);
    context_->submitAndWait([&](VkCommandBuffer cmd) {
        VkBufferCopy copy{0, offset, bytes};
        vkCmdCopyBuffer(cmd, staging.handle(), buffer_, 1, &copy);
    });
}

void Buffer::download(void* data, VkDeviceSize bytes, VkDeviceSize offset) const
{
    require(offset + bytes <= size_, "GPU: buffer download out of range");
    if (bytes == 0) return;
    if (mapped_) {
        std::memcpy(data, static_cast<const char*>(mapped_) + offset, bytes);
        return;
    }
    Buffer staging(*context_, {bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::HostVisible, "readback"});
    context_->submitAndWait([&](VkCommandBuffer cmd) {
        VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
        barrier.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &barrier, 0,
                             nullptr, 0, nullptr);
        VkBufferCopy copy{offset, 0, bytes};
        vkCmdCopyBuffer(cmd, buffer_, staging.handle(), 1, &copy);
    });
    std::memcpy(data, staging.mapped(), bytes);
}

// ---------------------------------------------------------------- Image

namespace {
// Copies want transfer-optimal layouts (the validation layer's performance check says so); the
// image returns to GENERAL, where every compute pass uses it.
void transition(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to)
{
    VkImageMemoryBarrier barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.oldLayout = from;
    barrier.newLayout = to;
    barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = image;
    barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0, nullptr, 1, &barrier);
}

uint32_t texelBytes(VkFormat format)
{
    switch (format) {
    case VK_FORMAT_R8_UINT: return 1;
    case VK_FORMAT_R32_UINT:
    case VK_FORMAT_R32_SFLOAT:
    case VK_FORMAT_R8G8B8A8_UNORM: return 4;
    case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
    default: throw Error("GPU: unsupported image format");
    }
}
} // namespace

Image::Image(Context& context, const ImageDesc& desc) : context_(&context), extent_(desc.extent), format_(desc.format)
{
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = desc.type;
    info.format = desc.format;
    info.extent = desc.extent;
    info.mipLevels = 1;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = desc.usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    check(vkCreateImage(context.device(), &info, nullptr, &image_), "vkCreateImage");
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(context.device(), image_, &req);
    memorySize_ = req.size;
    memory_ = allocateMemory(context, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, desc.name);
    check(vkBindImageMemory(context.device(), image_, memory_, 0), "vkBindImageMemory");

    VkImageViewCreateInfo viewInfo{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    viewInfo.image = image_;
    viewInfo.viewType = desc.type == VK_IMAGE_TYPE_3D ? VK_IMAGE_VIEW_TYPE_3D : VK_IMAGE_VIEW_TYPE_2D;
    viewInfo.format = desc.format;
    viewInfo.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    check(vkCreateImageView(context.device(), &viewInfo, nullptr, &view_), "vkCreateImageView");

    context.submitAndWait([&](VkCommandBuffer cmd) {
        VkImageMemoryBarrier barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
        barrier.srcAccessMask = 0;
        barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
        barrier.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        barrier.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        barrier.image = image_;
        barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0,
                             nullptr, 1, &barrier);
        VkClearColorValue zero{};
        VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        vkCmdClearColorImage(cmd, image_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &zero, 1, &range);
        transition(cmd, image_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL);
    });
}

Image::~Image() { destroy(); }
Image::Image(Image&& other) noexcept { *this = std::move(other); }
Image& Image::operator=(Image&& other) noexcept
{
    if (this != &other) {
        destroy();
        std::swap(context_, other.context_);
        std::swap(image_, other.image_);
        std::swap(view_, other.view_);
        std::swap(memory_, other.memory_);
        std::swap(extent_, other.extent_);
        std::swap(format_, other.format_);
        std::swap(memorySize_, other.memorySize_);
    }
    return *this;
}

void Image::destroy()
{
    if (!context_) return;
    if (view_) vkDestroyImageView(context_->device(), view_, nullptr);
    if (image_) vkDestroyImage(context_->device(), image_, nullptr);
    if (memory_) vkFreeMemory(context_->device(), memory_, nullptr);
    view_ = VK_NULL_HANDLE;
    image_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
    context_ = nullptr;
}

void Image::upload(const void* data, VkDeviceSize bytes, VkOffset3D offset, VkExtent3D extent)
{
    if (extent.width == 0) extent = extent_;
    VkDeviceSize expected = VkDeviceSize(extent.width) * extent.height * extent.depth * texelBytes(format_);
    require(bytes == expected, "GPU: image upload size mismatch");
    Buffer staging(*context_, {bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::HostVisible, "staging"});
    std::memcpy(staging.mapped(), data, bytes);
    context_->submitAndWait([&](VkCommandBuffer cmd) {
        VkBufferImageCopy copy{};
        copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        copy.imageOffset = offset;
        copy.imageExtent = extent;
        transition(cmd, image_, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
        vkCmdCopyBufferToImage(cmd, staging.handle(), image_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
        transition(cmd, image_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL);
    });
}

void Image::download(void* data, VkDeviceSize bytes) const
{
    VkDeviceSize expected = VkDeviceSize(extent_.width) * extent_.height * extent_.depth * texelBytes(format_);
    require(bytes == expected, "GPU: image download size mismatch");
    Buffer staging(*context_, {bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::HostVisible, "readback"});
    context_->submitAndWait([&](VkCommandBuffer cmd) {
        VkBufferImageCopy copy{};
        copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        copy.imageExtent = extent_;
        transition(cmd, image_, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
        vkCmdCopyImageToBuffer(cmd, image_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.handle(), 1, &copy);
        transition(cmd, image_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL);
    });
    std::memcpy(data, staging.mapped(), bytes);
}

// ---------------------------------------------------------------- Pipeline

Pipeline::Pipeline(Context& context, const std::vector<VkDescriptorType>& bindings, VkShaderStageFlags stage, uint32_t pushConstantBytes)
    : context_(&context), bindings_(bindings)
{
    std::vector<VkDescriptorSetLayoutBinding> layoutBindings;
    for (uint32_t i = 0; i < bindings.size(); ++i) layoutBindings.push_back({i, bindings[i], 1, stage, nullptr});
    VkDescriptorSetLayoutCreateInfo setInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    setInfo.bindingCount = uint32_t(layoutBindings.size());
    setInfo.pBindings = layoutBindings.data();
    check(vkCreateDescriptorSetLayout(context.device(), &setInfo, nullptr, &setLayout_), "vkCreateDescriptorSetLayout");

    VkPushConstantRange range{stage, 0, pushConstantBytes};
    VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layoutInfo.setLayoutCount = 1;
    layoutInfo.pSetLayouts = &setLayout_;
    layoutInfo.pushConstantRangeCount = pushConstantBytes ? 1 : 0;
    layoutInfo.pPushConstantRanges = &range;
    check(vkCreatePipelineLayout(context.device(), &layoutInfo, nullptr, &layout_), "vkCreatePipelineLayout");
}

Pipeline::~Pipeline() { destroy(); }
Pipeline::Pipeline(Pipeline&& other) noexcept { *this = std::move(other); }
Pipeline& Pipeline::operator=(Pipeline&& other) noexcept
{
    if (this != &other) {
        destroy();
        std::swap(context_, other.context_);
        std::swap(setLayout_, other.setLayout_);
        std::swap(layout_, other.layout_);
        std::swap(pipeline_, other.pipeline_);
        std::swap(bindings_, other.bindings_);
    }
    return *this;
}

void Pipeline::destroy()
{
    if (!context_) return;
    if (pipeline_) vkDestroyPipeline(context_->device(), pipeline_, nullptr);
    if (layout_) vkDestroyPipelineLayout(context_->device(), layout_, nullptr);
    if (setLayout_) vkDestroyDescriptorSetLayout(context_->device(), setLayout_, nullptr);
    pipeline_ = VK_NULL_HANDLE;
    layout_ = VK_NULL_HANDLE;
    setLayout_ = VK_NULL_HANDLE;
    context_ = nullptr;
}

// ---------------------------------------------------------------- ComputePipeline

ComputePipeline::ComputePipeline(Context& context, const PipelineDesc& desc)
    : Pipeline(context, desc.bindings, VK_SHADER_STAGE_COMPUTE_BIT, desc.pushConstantBytes)
{
    VkShaderModule module = createShaderModule(context, desc.spirv);

    VkComputePipelineCreateInfo pipelineInfo{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    pipelineInfo.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    pipelineInfo.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    pipelineInfo.stage.module = module;
    pipelineInfo.stage.pName = "main";
    std::vector<VkSpecializationMapEntry> entries;
    for (uint32_t i = 0; i < desc.specialization.size(); ++i) entries.push_back({i, i * 4u, 4u});
    VkSpecializationInfo specialization{uint32_t(entries.size()), entries.data(), desc.specialization.size() * 4u, desc.specialization.data()};
    if (!entries.empty()) pipelineInfo.stage.pSpecializationInfo = &specialization;
    pipelineInfo.layout = layout_;
    if (context.pipelineStatisticsEnabled()) pipelineInfo.flags |= VK_PIPELINE_CREATE_CAPTURE_STATISTICS_BIT_KHR;
    VkResult r = vkCreateComputePipelines(context.device(), VK_NULL_HANDLE, 1, &pipelineInfo, nullptr, &pipeline_);
    vkDestroyShaderModule(context.device(), module, nullptr);
    check(r, desc.name);
}

std::string ComputePipeline::statistics() const
{
    if (!context_ || !context_->pipelineStatisticsEnabled()) return {};
    auto getProperties = reinterpret_cast<PFN_vkGetPipelineExecutablePropertiesKHR>(
        vkGetDeviceProcAddr(context_->device(), "vkGetPipelineExecutablePropertiesKHR"));
    auto getStatistics = reinterpret_cast<PFN_vkGetPipelineExecutableStatisticsKHR>(
        vkGetDeviceProcAddr(context_->device(), "vkGetPipelineExecutableStatisticsKHR"));
    if (!getProperties || !getStatistics) return {};
    VkPipelineInfoKHR pipelineInfo{VK_STRUCTURE_TYPE_PIPELINE_INFO_KHR};
    pipelineInfo.pipeline = pipeline_;
    uint32_t executables = 0;
    getProperties(context_->device(), &pipelineInfo, &executables, nullptr);
    std::string out;
    for (uint32_t e = 0; e < executables; ++e) {
        VkPipelineExecutableInfoKHR info{VK_STRUCTURE_TYPE_PIPELINE_EXECUTABLE_INFO_KHR};
        info.pipeline = pipeline_;
        info.executableIndex = e;
        uint32_t count = 0;
        getStatistics(context_->device(), &info, &count, nullptr);
        std::vector<VkPipelineExecutableStatisticKHR> stats(count, {VK_STRUCTURE_TYPE_PIPELINE_EXECUTABLE_STATISTIC_KHR});
        getStatistics(context_->device(), &info, &count, stats.data());
        for (const auto& s : stats) {
            out += out.empty() ? "" : "; ";
            out += s.name;
            out += " = ";
            switch (s.format) {
            case VK_PIPELINE_EXECUTABLE_STATISTIC_FORMAT_BOOL32_KHR: out += s.value.b32 ? "true" : "false"; break;
            case VK_PIPELINE_EXECUTABLE_STATISTIC_FORMAT_INT64_KHR: out += std::to_string(s.value.i64); break;
            case VK_PIPELINE_EXECUTABLE_STATISTIC_FORMAT_UINT64_KHR: out += std::to_string(s.value.u64); break;
            case VK_PIPELINE_EXECUTABLE_STATISTIC_FORMAT_FLOAT64_KHR: out += std::to_string(s.value.f64); break;
            default: out += "?";
            }
        }
    }
    return out;
}
void ComputePipeline::bind(VkCommandBuffer cmd, VkDescriptorSet set) const
{
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &set, 0, nullptr);
}

void ComputePipeline::pushConstants(VkCommandBuffer cmd, const void* data, uint32_t bytes) const
{
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, bytes, data);
}

// ---------------------------------------------------------------- DescriptorSet

DescriptorSet::DescriptorSet(Context& context, const Pipeline& pipeline) : context_(&context), types_(pipeline.bindings())
{
    VkDescriptorSetLayout layout = pipeline.setLayout();
    std::vector<VkDescriptorPoolSize> sizes;
    for (VkDescriptorType t : types_) sizes.push_back({t, 1});
    VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    poolInfo.maxSets = 1;
    poolInfo.poolSizeCount = uint32_t(sizes.size());
    poolInfo.pPoolSizes = sizes.data();
    check(vkCreateDescriptorPool(context.device(), &poolInfo, nullptr, &pool_), "vkCreateDescriptorPool");
    VkDescriptorSetAllocateInfo allocInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    allocInfo.descriptorPool = pool_;
    allocInfo.descriptorSetCount = 1;
    allocInfo.pSetLayouts = &layout;
    check(vkAllocateDescriptorSets(context.device(), &allocInfo, &set_), "vkAllocateDescriptorSets");
}

DescriptorSet::~DescriptorSet() { destroy(); }
DescriptorSet::DescriptorSet(DescriptorSet&& other) noexcept { *this = std::move(other); }
DescriptorSet& DescriptorSet::operator=(DescriptorSet&& other) noexcept
{
    if (this != &other) {
        destroy();
        std::swap(context_, other.context_);
        std::swap(pool_, other.pool_);
        std::swap(set_, other.set_);
        std::swap(types_, other.types_);
    }
    return *this;
}

void DescriptorSet::destroy()
{
    if (context_ && pool_) vkDestroyDescriptorPool(context_->device(), pool_, nullptr);
    pool_ = VK_NULL_HANDLE;
    set_ = VK_NULL_HANDLE;
    context_ = nullptr;
}

DescriptorSet& DescriptorSet::bind(uint32_t binding, const Buffer& buffer)
{
    require(binding < types_.size(), "GPU: descriptor binding out of range");
    VkDescriptorBufferInfo info{buffer.handle(), 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstSet = set_;
    write.dstBinding = binding;
    write.descriptorCount = 1;
    write.descriptorType = types_[binding];
    write.pBufferInfo = &info;
    vkUpdateDescriptorSets(context_->device(), 1, &write, 0, nullptr);
    return *this;
}

DescriptorSet& DescriptorSet::bind(uint32_t binding, const Image& image)
{
    require(binding < types_.size(), "GPU: descriptor binding out of range");
    VkDescriptorImageInfo info{VK_NULL_HANDLE, image.view(), VK_IMAGE_LAYOUT_GENERAL};
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstSet = set_;
    write.dstBinding = binding;
    write.descriptorCount = 1;
    write.descriptorType = types_[binding];
    write.pImageInfo = &info;
    vkUpdateDescriptorSets(context_->device(), 1, &write, 0, nullptr);
    return *this;
}

// ---------------------------------------------------------------- TimestampQueries

TimestampQueries::TimestampQueries(Context& context, uint32_t count)
    : context_(context), count_(count), periodNs_(context.properties().limits.timestampPeriod)
{
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = count;
    check(vkCreateQueryPool(context.device(), &info, nullptr, &pool_), "vkCreateQueryPool");
    uint32_t familyCount = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(context.physicalDevice(), &familyCount, nullptr);
    std::vector<VkQueueFamilyProperties> families(familyCount);
    vkGetPhysicalDeviceQueueFamilyProperties(context.physicalDevice(), &familyCount, families.data());
    uint32_t bits = families[context.queueFamily()].timestampValidBits;
    validMask_ = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
}

TimestampQueries::~TimestampQueries() { vkDestroyQueryPool(context_.device(), pool_, nullptr); }

void TimestampQueries::reset(VkCommandBuffer cmd) { vkCmdResetQueryPool(cmd, pool_, 0, count_); }

void TimestampQueries::write(VkCommandBuffer cmd, uint32_t index, VkPipelineStageFlagBits stage)
{
    vkCmdWriteTimestamp(cmd, stage, pool_, index);
}

std::vector<double> TimestampQueries::readMilliseconds(uint32_t written) const
{
    std::vector<uint64_t> ticks(written);
    check(vkGetQueryPoolResults(context_.device(), pool_, 0, written, ticks.size() * sizeof(uint64_t), ticks.data(),
                                sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
          "vkGetQueryPoolResults");
    std::vector<double> out;
    for (uint64_t t : ticks) out.push_back(double((t - ticks[0]) & validMask_) * periodNs_ * 1e-6);
    return out;
}

double TimestampQueries::elapsedMs(uint32_t from, uint32_t to) const
{
    std::vector<double> ms = readMilliseconds(std::max(from, to) + 1);
    return ms[to] - ms[from];
}

void computeBarrier(VkCommandBuffer cmd)
{
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

void indirectBarrier(VkCommandBuffer cmd)
{
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, 0, 1, &barrier, 0, nullptr, 0,
                         nullptr);
}

} // namespace voxel::gpu
