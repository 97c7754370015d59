// The C++ and GLSL views of the shared structs agree: a probe shader echoes every field.
#include <cstring>

#include <gtest/gtest.h>

#include "gpu/resources.h"
#include "gpu_test_support.h"
#include "shaders/layout_probe_comp.h"
#include "voxel_types.h"

namespace voxel {
namespace {

using test::GpuTest;

TEST_F(GpuTest, RenderParamsLayoutMatchesShader)
{
    static_assert(sizeof(gpu::OctreeInfo) == 16 * (2 + VOXEL_MAX_LEVELS));
    static_assert(sizeof(gpu::RenderParams) == 16 * 8 + sizeof(gpu::OctreeInfo));
    static_assert(sizeof(gpu::EntityRecord) == 16 * 10);
    static_assert(sizeof(gpu::BvhNode) == 32);
    gpu::RenderParams params{};
    float* f = reinterpret_cast<float*>(&params);
    for (int i = 0; i < 24; ++i) f[i] = float(i) + 0.5f;
    int* n = reinterpret_cast<int*>(&params.image);
    for (int i = 0; i < 4 * (4 + VOXEL_MAX_LEVELS); ++i) n[i] = 1000 + i;

    gpu::Buffer uniform(context(), {sizeof(params), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, gpu::MemoryUsage::HostVisible, "params"});
    uniform.upload(&params, sizeof(params));
    const size_t echoBytes = 16 * (6 + 4 + VOXEL_MAX_LEVELS);
    gpu::Buffer echo(context(), {echoBytes});
    gpu::ComputePipeline pipeline(context(), {spirv_layout_probe, {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, 0, "probe"});
    gpu::DescriptorSet set(context(), pipeline);
    set.bind(0, uniform).bind(1, echo);
    context().submitAndWait([&](VkCommandBuffer cmd) {
        pipeline.bind(cmd, set.handle());
        vkCmdDispatch(cmd, 1, 1, 1);
    });
    std::vector<uint8_t> back(echoBytes);
    echo.download(back.data(), echoBytes);
    EXPECT_EQ(std::memcmp(back.data(), &params, echoBytes), 0);
}

} // namespace
} // namespace voxel
