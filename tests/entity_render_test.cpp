// Entities rendered with the world in one pass: GPU depth against the double-precision CPU
// reference (each entity traced in its own local space) for rotated, overlapping and touching
// entities, cameras inside an entity's bounds and entities reaching outside the world; pool churn.
#include <cmath>
#include <random>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <gtest/gtest.h>

#include "depth_compare.h"
#include "gpu_test_support.h"
#include "grid/cpu_raycaster.h"
#include "world/gpu_entities.h"
#include "world/gpu_world.h"
#include "render/renderer.h"
#include "grid/shapes.h"

namespace voxel {
namespace {

using test::GpuTest;

glm::dquat randomRotation(std::mt19937& rng)
{
    std::normal_distribution<double> n(0.0, 1.0);
    return glm::normalize(glm::dquat(n(rng), n(rng), n(rng), n(rng)));
}

VoxelVolume holeyBox(glm::ivec3 size, MaterialId m, std::mt19937& rng)
{
    VoxelVolume v(size, m);
    std::bernoulli_distribution hole(0.15);
    for (auto& x : v.data())
        if (hole(rng)) x = 0;
    return v;
}

TEST_F(GpuTest, EntitiesMatchCpuReference)
{
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    VoxelVolume world({64, 48, 64});
    for (int z = 0; z < 64; ++z)
        for (int x = 0; x < 64; ++x)
            for (int y = 0; y < 6 + (x + z) % 5; ++y) world.set({x, y, z}, 1);
    // A thin wall through the middle hides some entities behind the world and cuts through others.
    for (int z = 8; z < 56; ++z)
        for (int y = 0; y < 30; ++y) world.set({31, y, z}, 2);

    std::vector<VoxelVolume> volumes;
    volumes.push_back(makeSphereVolume(6.5f, 4));
    volumes.push_back(holeyBox({9, 5, 13}, 2, rng));
    volumes.push_back(makeBoxVolume({8, 8, 8}, 3));
    volumes.push_back(holeyBox({17, 3, 6}, 5, rng));
    volumes.push_back(makeSphereVolume(3.2f, 6));

    GpuWorld gpuWorld(context(), {world.size(), 8, false});
    gpuWorld.upload(world);
    gpuWorld.uploadPalette(Palette{});
    GpuEntityPool pool(context(), {1u << 20, 1u << 16, 64, 8});
    std::vector<GpuEntityPool::Handle> handles;
    for (const auto& v : volumes) handles.push_back(pool.add(v));

    const int w = 96, h = 72;
    // Primary rays take their tile's entities after the world or before it (RenderPolicy::entitiesFirst,
    // in both bounce loops); beam tiles of 2x2 and 3x3 raycast tiles (as GPUs have at 4K and above)
    // list the entities of their wider cones; the last two start the world walk where the surface
    // splat bounds it too (as GPUs do), with the beam pass for the entity lists alone (no tile queue).
    std::vector<RenderPolicy> policies(6, defaultRenderPolicy(context(), w, h));
    auto entitiesFirst = [](RenderPolicy& p, bool first) { p.entitiesFirst = p.entitiesFirstAtSingleTraceSite = first; };
    entitiesFirst(policies[0], false);
    entitiesFirst(policies[1], true);
    policies[2].beamTileScale = 2;
    policies[3].beamTileScale = 3;
    entitiesFirst(policies[3], true);
    for (int i : {4, 5}) {
        policies[i].surfaceSplat = true;
        policies[i].tileQueue = false;
    }
    policies[5].beamTileScale = 2;
    entitiesFirst(policies[5], false);
    for (RenderPolicy& p : policies) p.beamProof = defaultBeamProof(cpuDevicePolicy(context()), p.beamTileScale);
    Renderer renderers[6] = {Renderer(context(), w, h, policies[0]), Renderer(context(), w, h, policies[1]), Renderer(context(), w, h, policies[2]),
                             Renderer(context(), w, h, policies[3]), Renderer(context(), w, h, policies[4]), Renderer(context(), w, h, policies[5])};
    size_t bad = 0, total = 0, entityPixels = 0;
    for (int trial = 0; trial < 8; ++trial) {
        std::vector<CpuEntity> cpu;
        for (size_t i = 0; i < volumes.size(); ++i) {
            CpuEntity e;
            e.volume = &volumes[i];
            // Clustered so entities overlap and touch; trial 3 pushes them past the world's edge.
            e.position = glm::dvec3(20 + u(rng) * 24, 12 + u(rng) * 20, 20 + u(rng) * 24);
            if (trial == 3) e.position.x = 62.0 + u(rng) * 6;
            e.rotation = trial == 0 ? glm::dquat(1, 0, 0, 0) : randomRotation(rng);
            if (trial == 1 && i == 1) { // touching: entity 2 placed flush against entity 1, same rotation
                e.rotation = glm::dquat(1, 0, 0, 0);
                e.position = cpu[0].position + glm::dvec3(6.5 + 4.5, 0, 0);
            }
            cpu.push_back(e);
            pool.setTransform(handles[i], glm::vec3(e.position), glm::quat(e.rotation));
        }
        pool.commit();
        Camera camera;
        if (trial == 5) { // inside the first entity's bounds
            camera.position = glm::vec3(cpu[0].position);
            camera.lookAt = camera.position + glm::vec3(0.3f, -0.2f, 1.0f);
        } else {
            camera.position = glm::vec3(32 + 50 * std::cos(trial), 45, 32 + 50 * std::sin(trial));
            camera.lookAt = glm::vec3(32, 20, 32);
        }
        camera.fovDeg = 60.0f;
        RenderSettings s;
        s.width = w;
        s.height = h;
        std::vector<double> reference = referenceDepth(world, cpu, camera, w, h);
        for (Renderer& renderer : renderers) {
            renderer.render(gpuWorld, &pool, camera, s);
            std::vector<float> depth = renderer.readDepth();
            size_t b = test::depthMismatches(depth, reference, 2e-3, 2e-4);
            EXPECT_LE(b, 8u) << "trial " << trial << ", renderer " << (&renderer - renderers);
            bad += b;
            total += depth.size();
        }
        CameraBasis basis = cameraBasis(camera);
        for (int y = 0; y < h; y += 4)
            for (int x = 0; x < w; x += 4) {
                int hitEntity = -1;
                traceSceneCpu(world, cpu, glm::dvec3(camera.position), pixelRay(basis, x, y, w, h), &hitEntity);
                entityPixels += hitEntity >= 0;
            }
    }
    EXPECT_LE(double(bad), 0.0005 * double(total)) << bad << " of " << total;
    EXPECT_GT(entityPixels, 40u); // the entities really are on screen
}

// An entity above the world, against the sky: the beam pass must not queue its tiles as sky (the
// tile queue, lavapipe's default), so the frame equals the one traced tile by tile.
TEST_F(GpuTest, TileQueueKeepsEntitiesInTheSky)
{
    VoxelVolume world({32, 32, 32});
    for (int z = 0; z < 32; ++z)
        for (int x = 0; x < 32; ++x) world.set({x, 0, z}, 1);
    GpuWorld gpuWorld(context(), {world.size(), 8, false});
    gpuWorld.upload(world);
    gpuWorld.uploadPalette(Palette{});
    GpuEntityPool pool(context(), {1u << 16, 1u << 12, 8, 8});
    VoxelVolume box = makeBoxVolume({6, 6, 6}, 3);
    // One inside the world's volume, one above it.
    std::vector<CpuEntity> cpu = {{&box, glm::dvec3(16, 24, 16), glm::dquat(glm::dvec3(0.3, 0.5, 0.1))},
                                  {&box, glm::dvec3(16, 48, 16), glm::dquat(glm::dvec3(0.2, 0.1, 0.7))}};
    for (const CpuEntity& e : cpu) pool.setTransform(pool.add(box), glm::vec3(e.position), glm::quat(e.rotation));
    pool.commit();
    Camera camera;
    camera.position = glm::vec3(16, 30, -40);
    camera.lookAt = glm::vec3(16, 36, 16);
    camera.fovDeg = 70.0f;
    const int w = 96, h = 72;
    RenderSettings s;
    s.width = w;
    s.height = h;
    RenderPolicy gridPolicy = defaultRenderPolicy(context(), w, h), queuedPolicy = gridPolicy;
    gridPolicy.tileQueue = false;
    queuedPolicy.tileQueue = true;
    Renderer grid(context(), w, h, gridPolicy), queued(context(), w, h, queuedPolicy);
    grid.render(gpuWorld, &pool, camera, s);
    queued.render(gpuWorld, &pool, camera, s);
    EXPECT_EQ(grid.readColor(), queued.readColor());
    std::vector<float> depth = queued.readDepth();
    EXPECT_EQ(grid.readDepth(), depth);
    EXPECT_LE(test::depthMismatches(depth, referenceDepth(world, cpu, camera, w, h), 2e-3, 2e-4), 4u);
    glm::uvec2 counts = queued.readTileQueueCounts();
    EXPECT_GT(counts.y, 0u); // some tiles see only sky
    CameraBasis basis = cameraBasis(camera);
    size_t aboveWorld = 0; // pixels of the entity above the world's volume
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int hitEntity = -1;
            traceSceneCpu(world, cpu, glm::dvec3(camera.position), pixelRay(basis, x, y, w, h), &hitEntity);
            aboveWorld += hitEntity == 1;
        }
    EXPECT_GT(aboveWorld, 40u);
}

TEST_F(GpuTest, EntityPoolChurnKeepsRendering)
{
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> edge(1, 24);
    GpuEntityPool pool(context(), {1u << 20, 1u << 16, 256, 8});
    std::vector<GpuEntityPool::Handle> live;
    for (int step = 0; step < 2000; ++step) {
        if (!live.empty() && (live.size() > 100 || rng() % 2)) {
            size_t i = rng() % live.size();
            pool.remove(live[i]);
            live[i] = live.back();
            live.pop_back();
        } else {
            live.push_back(pool.add(VoxelVolume({edge(rng), edge(rng), edge(rng)}, 1)));
        }
    }
    EXPECT_EQ(pool.entityCount(), live.size());
    for (auto hnd : live) pool.remove(hnd);
    EXPECT_EQ(pool.entityCount(), 0u);
    EXPECT_EQ(pool.usedVoxelBytes(), 0u);
    pool.commit();
}

} // namespace
} // namespace voxel
