// The raycaster on worlds of the sizes users build (1024 and more on an edge, not cubic), on
// lavapipe's own choices and on the GPUs' (defaultRenderPolicy), with the surface splat and with the
// plain DDA, against the double-precision CPU reference. Small images keep it to seconds per frame.
#include <string>

#include <gtest/gtest.h>

#include "depth_compare.h"
#include "gpu_test_support.h"
#include "grid/cpu_raycaster.h"
#include "world/gpu_world.h"
#include "render/renderer.h"
#include "grid/generators.h"

namespace voxel {
namespace {

using test::depthMismatches;
using test::GpuTest;

struct LargeWorldCase {
    glm::ivec3 size;
    uint32_t seed;
    Camera camera;
};

void expectExactOnEveryPath(gpu::Context& context, const LargeWorldCase& c, int width, int height)
{
    VoxelVolume volume(c.size);
    generateTerrain(volume, c.seed, 1);
    GpuWorld world(context, {volume.size(), 32, false});
    world.upload(volume);
    world.uploadPalette(Palette{});
    const std::vector<double> reference = referenceDepth(volume, c.camera, width, height);
    RenderSettings settings;
    settings.width = width;
    settings.height = height;
    settings.shadows = false;
    std::string where = "world " + std::to_string(c.size.x) + "x" + std::to_string(c.size.y) + "x" + std::to_string(c.size.z) +
                        " seed " + std::to_string(c.seed);

    // lavapipe's choices (the beam pass and its tile queue) and the GPUs' (below 1.5 M pixels no start
    // pass, from there the splat), each as chosen and with the splat.
    for (bool cpuDevice : {true, false}) {
        for (bool splat : {false, true}) {
            RenderPolicy policy = defaultRenderPolicy(cpuDevice, width, height);
            if (splat) policy.surfaceSplat = true;
            Renderer renderer(context, width, height, policy);
            renderer.render(world, c.camera, settings);
            EXPECT_EQ(depthMismatches(renderer.readDepth(), reference), 0u)
                << where << (cpuDevice ? ", lavapipe's choices" : ", GPUs' choices") << (splat ? ", surface splat" : "");
        }
    }
    Renderer plain(context, width, height);
    RenderSettings plainSettings = settings;
    plainSettings.useOctree = false;
    plain.render(world, c.camera, plainSettings);
    EXPECT_EQ(depthMismatches(plain.readDepth(), reference), 0u) << where << ", plain DDA";
}

// Seen from above and in front of the near face, the far hills lie beyond long empty stretches: the
// beam pass's box tests there are large. (On lavapipe they once ran past its loop limit and cut off
// hilltops along tile edges: beam.comp's anySolidCell.)
TEST_F(GpuTest, WorldsWithAThousandVoxelEdgesRenderExactly)
{
    Camera camera;
    camera.position = glm::vec3(512.0f, 450.0f, -300.0f);
    camera.lookAt = glm::vec3(512.0f, 150.0f, 512.0f);
    camera.fovDeg = 60.0f;
    expectExactOnEveryPath(context(), {{1024, 512, 1024}, 1, camera}, 320, 180);
}

TEST_F(GpuTest, LongFlatWorldsRenderExactly)
{
    // 2048 voxels along x, a low camera looking down its length past the hills.
    Camera camera;
    camera.position = glm::vec3(-40.0f, 110.0f, 300.0f);
    camera.lookAt = glm::vec3(2048.0f, 20.0f, 200.0f);
    camera.fovDeg = 50.0f;
    expectExactOnEveryPath(context(), {{2048, 128, 512}, 7, camera}, 256, 144);
}

} // namespace
} // namespace voxel
