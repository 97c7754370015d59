// The C++ and GLSL views of the shared structs agree: a probe shader echoes every field.
#include <cstddef>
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
    static_assert(sizeof(gpu::OccupancyInfo) == 16 * (1 + OCCUPANCY_MAX_LEVELS));
    static_assert(sizeof(gpu::RenderParams) == 16 * (13 + SPLAT_MAX_LEVELS) + sizeof(gpu::OctreeInfo) + sizeof(gpu::OccupancyInfo));
    static_assert(sizeof(gpu::EntityRecord) == 16 * 11);
    static_assert(sizeof(gpu::BvhNode) == 64);
    // The beam pass's structs: only 16-byte vectors (std140 uniform) and four scalars (std430).
    static_assert(sizeof(gpu::BeamLevel) == 32);
    static_assert(sizeof(gpu::BeamPyramid) == 32 * OCCUPANCY_MAX_LEVELS + 16);
    static_assert(sizeof(gpu::BeamStart) == 16);
    static_assert(offsetof(gpu::BvhNode, max0) == 16 && offsetof(gpu::BvhNode, min1) == 32 && offsetof(gpu::BvhNode, max1) == 48);
    gpu::RenderParams params{};
    float* f = reinterpret_cast<float*>(&params);
    for (int i = 0; i < 24; ++i) f[i] = float(i) + 0.5f;
    int* n = reinterpret_cast<int*>(&params.image);
    for (int i = 0; i < 4 * (6 + VOXEL_MAX_LEVELS + OCCUPANCY_MAX_LEVELS); ++i) n[i] = 1000 + i;
    params.sunAxisU = glm::vec4(0.25f, -1.5f, 2.75f, 4.0f);
    params.sunAxisV = glm::vec4(-0.5f, 8.25f, 3.5f, -7.0f);
    params.sunMap = glm::ivec4(11, 22, 33, 44);
    params.splat = glm::ivec4(5, -6, 7, -8);
    for (int l = 0; l < SPLAT_MAX_LEVELS; ++l) params.splatLevels[l] = glm::ivec4(100 * l + 1, 100 * l + 2, 100 * l + 3, -l);

    gpu::Buffer uniform(context(), {sizeof(params), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, gpu::MemoryUsage::HostVisible, "params"});
    uniform.upload(&params, sizeof(params));
    const size_t echoBytes = 16 * (6 + 6 + VOXEL_MAX_LEVELS + OCCUPANCY_MAX_LEVELS + 3 + 1 + SPLAT_MAX_LEVELS);
    gpu::Buffer echo(context(), {echoBytes});
    gpu::BvhNode nodes[2];
    float* nf = reinterpret_cast<float*>(nodes);
    for (size_t i = 0; i < 2 * sizeof(gpu::BvhNode) / sizeof(float); ++i) nf[i] = float(i) * 0.25f - 3.0f;
    gpu::Buffer nodeBuffer(context(), {sizeof(nodes), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, gpu::MemoryUsage::HostVisible, "nodes"});
    nodeBuffer.upload(nodes, sizeof(nodes));
    gpu::Buffer nodeEcho(context(), {sizeof(nodes)});
    gpu::ComputePipeline pipeline(context(), {spirv_layout_probe,
                                              {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                               VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                                              0, "probe"});
    gpu::DescriptorSet set(context(), pipeline);
    set.bind(0, uniform).bind(1, echo).bind(2, nodeBuffer).bind(3, nodeEcho);
    context().submitAndWait([&](VkCommandBuffer cmd) {
        pipeline.bind(cmd, set.handle());
        vkCmdDispatch(cmd, 1, 1, 1);
    });
    std::vector<uint8_t> back(echoBytes);
    echo.download(back.data(), echoBytes);
    EXPECT_EQ(std::memcmp(back.data(), &params, echoBytes), 0);
    gpu::BvhNode nodesBack[2];
    nodeEcho.download(nodesBack, sizeof(nodesBack));
    EXPECT_EQ(std::memcmp(nodesBack, nodes, sizeof(nodes)), 0);
}

} // namespace
} // namespace voxel
