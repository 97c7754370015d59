// Picks: the GPU pick (shaders/pick.comp) against the CPU reference traversal, and the CPU pick
// against brute force over every solid voxel (analytic ray-box distances).
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "core/error.h"
#include "edit/picker.h"
#include "gpu_test_support.h"
#include "grid/cpu_raycaster.h"
#include "world/gpu_world.h"
#include "grid/edit_command.h"

namespace voxel {
namespace {

using test::GpuTest;

VoxelVolume pickScene(std::mt19937& rng, glm::ivec3 size)
{
    VoxelVolume v(size);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int i = 0; i < 10; ++i) {
        EditCommand e;
        e.material = MaterialId(1 + i % 5);
        glm::vec3 c(u(rng) * size.x, u(rng) * size.y, u(rng) * size.z);
        if (i % 2 == 0) {
            e.op = EditOp::FillSphere;
            e.center = c;
            e.radius = 2.0f + u(rng) * 6.0f;
        } else {
            e.op = EditOp::FillBox;
            e.min = glm::ivec3(c);
            e.max = e.min + glm::ivec3(1 + int(u(rng) * 9), 1 + int(u(rng) * 9), 1 + int(u(rng) * 9));
        }
        applyEdit(v, e);
    }
    std::uniform_int_distribution<int> x(0, size.x - 1), y(0, size.y - 1), z(0, size.z - 1);
    for (int i = 0; i < 300; ++i) v.set({x(rng), y(rng), z(rng)}, 6); // single voxels: fine detail
    return v;
}

std::vector<PickRequest> randomRays(std::mt19937& rng, glm::ivec3 size, int count)
{
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<PickRequest> rays;
    glm::vec3 centre = glm::vec3(size) * 0.5f;
    for (int i = 0; i < count; ++i) {
        PickRequest r;
        glm::vec3 target(u(rng) * size.x, u(rng) * size.y, u(rng) * size.z);
        switch (i % 4) {
        case 0: // from outside, aimed into the volume
            r.origin = centre + glm::normalize(glm::vec3(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f)) * float(size.x) * 1.5f;
            r.direction = target - r.origin;
            break;
        case 1: // from inside, any direction
            r.origin = glm::vec3(u(rng) * size.x, u(rng) * size.y, u(rng) * size.z);
            r.direction = glm::vec3(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f);
            break;
        case 2: { // along an axis from a voxel centre
            r.origin = glm::floor(glm::vec3(u(rng) * size.x, u(rng) * size.y, -5.0f)) + 0.5f;
            r.direction = glm::vec3(0.0f);
            r.direction[i % 3] = 1.0f;
            if (i % 3 != 2) r.origin.z = u(rng) * size.z;
            break;
        }
        default: // from outside, possibly missing the volume
            r.origin = glm::vec3(-10.0f, u(rng) * size.y * 1.4f - 0.2f * size.y, u(rng) * size.z);
            r.direction = glm::vec3(1.0f, u(rng) - 0.5f, u(rng) - 0.5f);
            break;
        }
        rays.push_back(r);
    }
    return rays;
}

TEST_F(GpuTest, GpuPicksMatchCpuPicks)
{
    std::mt19937 rng(101);
    glm::ivec3 size(56, 48, 60);
    VoxelVolume volume = pickScene(rng, size);
    GpuWorld world(context(), {size, 8, true});
    world.upload(volume);
    GpuPicker picker(context(), world);
    std::vector<PickRequest> rays = randomRays(rng, size, 4000);
    for (bool octree : {true, false}) {
        std::vector<PickResult> gpu = picker.pick(rays, octree);
        int mismatches = 0, hits = 0;
        for (size_t i = 0; i < rays.size(); ++i) {
            PickResult cpu = pickCpu(volume, glm::dvec3(rays[i].origin), glm::dvec3(rays[i].direction));
            hits += cpu.hit;
            bool same = gpu[i].hit == cpu.hit;
            if (same && cpu.hit)
                same = gpu[i].voxel == cpu.voxel && gpu[i].normal == cpu.normal && gpu[i].material == cpu.material &&
                       std::abs(gpu[i].distance - cpu.distance) <= 1e-3 + 1e-5 * cpu.distance;
            mismatches += same ? 0 : 1;
        }
        EXPECT_GT(hits, 1000);
        // Float rays can only disagree where they graze an edge within a few ulps.
        EXPECT_LE(mismatches, 4) << (octree ? "octree" : "plain");
    }
}

TEST_F(GpuTest, CpuPicksMatchBruteForce)
{
    std::mt19937 rng(202);
    glm::ivec3 size(30, 26, 34);
    VoxelVolume volume = pickScene(rng, size);
    std::vector<glm::ivec3> solid;
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x)
                if (volume.at({x, y, z}) != kEmpty) solid.push_back({x, y, z});
    std::vector<PickRequest> rays = randomRays(rng, size, 600);
    int hits = 0;
    for (const PickRequest& ray : rays) {
        glm::dvec3 o(ray.origin), d = glm::normalize(glm::dvec3(ray.direction));
        PickResult pick = pickCpu(volume, o, d);
        double best = std::numeric_limits<double>::infinity();
        for (glm::ivec3 p : solid) best = std::min(best, rayBoxDistance(o, d, glm::dvec3(p), glm::dvec3(p) + 1.0));
        ASSERT_EQ(pick.hit, std::isfinite(best)) << "origin " << o.x << "," << o.y << "," << o.z;
        if (!pick.hit) continue;
        ++hits;
        EXPECT_NEAR(pick.distance, best, 1e-9 * (1.0 + best));
        EXPECT_NEAR(rayBoxDistance(o, d, glm::dvec3(pick.voxel), glm::dvec3(pick.voxel) + 1.0), best, 1e-9 * (1.0 + best));
        EXPECT_NE(volume.at(pick.voxel), kEmpty);
        // The entry face's neighbour is where the ray came from: empty or outside the volume
        // (unless the ray started inside the hit voxel).
        if (pick.distance > 0.0) {
            glm::ivec3 before = pick.voxel + pick.normal;
            EXPECT_EQ(volume.atOrEmpty(before), kEmpty);
            EXPECT_EQ(std::abs(pick.normal.x) + std::abs(pick.normal.y) + std::abs(pick.normal.z), 1);
            EXPECT_LT(glm::dot(glm::dvec3(pick.normal), d), 0.0);
        }
    }
    EXPECT_GT(hits, 200);
}

TEST_F(GpuTest, PickDetails)
{
    glm::ivec3 size(16, 16, 16);
    VoxelVolume volume(size);
    volume.set({8, 4, 8}, 3);
    volume.set({8, 10, 8}, 2);
    GpuWorld world(context(), {size, 4, true});
    world.upload(volume);
    GpuPicker picker(context(), world);
    // Straight down onto the top voxel: normal +y, distance to its top face.
    PickRequest down{{8.5f, 20.0f, 8.5f}, {0.0f, -2.0f, 0.0f}, 0.0f};
    PickResult hit = picker.pick(down);
    ASSERT_TRUE(hit.hit);
    EXPECT_EQ(hit.voxel, glm::ivec3(8, 10, 8));
    EXPECT_EQ(hit.normal, glm::ivec3(0, 1, 0));
    EXPECT_FLOAT_EQ(float(hit.distance), 9.0f);
    EXPECT_EQ(hit.material, 2);
    // A maximum distance short of it: a miss.
    down.maxDistance = 8.5f;
    EXPECT_FALSE(picker.pick(down).hit);
    // Starting inside a solid voxel: distance 0, that voxel.
    PickRequest inside{{8.25f, 4.5f, 8.75f}, {1.0f, 0.2f, 0.0f}, 0.0f};
    hit = picker.pick(inside);
    ASSERT_TRUE(hit.hit);
    EXPECT_EQ(hit.voxel, glm::ivec3(8, 4, 8));
    EXPECT_EQ(hit.distance, 0.0);
    PickResult cpu = pickCpu(volume, glm::dvec3(inside.origin), glm::dvec3(inside.direction));
    EXPECT_EQ(cpu.normal, hit.normal);
    // Misses: away from everything, and outside the volume entirely.
    EXPECT_FALSE(picker.pick(PickRequest{{8.5f, 12.0f, 8.5f}, {0.0f, 1.0f, 0.0f}, 0.0f}).hit);
    EXPECT_FALSE(picker.pick(PickRequest{{-5.0f, -5.0f, -5.0f}, {-1.0f, 0.0f, 0.0f}, 0.0f}).hit);
    EXPECT_THROW(picker.pick(PickRequest{{0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}, 0.0f}), Error);
    EXPECT_THROW(pickCpu(volume, {0, 0, 0}, {0, 0, 0}), Error);
    // After a swap the picker traces the new current volume.
    VoxelVolume moved(size);
    moved.set({2, 2, 2}, 1);
    world.next().upload(moved.data().data(), moved.data().size());
    world.swap();
    world.buildOctree();
    hit = picker.pick(PickRequest{{2.5f, 2.5f, -3.0f}, {0.0f, 0.0f, 1.0f}, 0.0f});
    ASSERT_TRUE(hit.hit);
    EXPECT_EQ(hit.voxel, glm::ivec3(2, 2, 2));
    EXPECT_EQ(hit.normal, glm::ivec3(0, 0, -1));
}

} // namespace
} // namespace voxel

namespace voxel {
namespace {

// Entities are picked like the world: the first solid voxel of any volume along the ray, with which
// volume it is, the voxel and normal in that volume's local space; the GPU and the CPU reference agree.
TEST_F(GpuTest, PicksFindEntitiesAndAgreeWithTheCpu)
{
    std::mt19937 rng(2024);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    VoxelVolume world = pickScene(rng, {48, 32, 64});
    GpuWorld gpuWorld(context(), {world.size(), 8, false});
    gpuWorld.upload(world);
    GpuEntityPool pool(context());
    std::vector<VoxelVolume> volumes;
    for (int i = 0; i < 6; ++i) volumes.push_back(pickScene(rng, {6 + i * 3, 5 + i, 9 + i * 2}));
    std::vector<CpuEntity> cpuEntities;
    std::vector<GpuEntityPool::Handle> handles;
    for (size_t i = 0; i < volumes.size(); ++i) {
        glm::vec3 position(u(rng) * 48.0f, u(rng) * 32.0f, u(rng) * 64.0f);
        glm::quat rotation = glm::normalize(glm::quat(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f));
        handles.push_back(pool.add(volumes[i]));
        pool.setTransform(handles.back(), position, rotation);
        cpuEntities.push_back({&volumes[i], glm::dvec3(position), glm::dquat(rotation)});
    }
    pool.remove(handles[2]); // a freed slot among the records is skipped
    cpuEntities.erase(cpuEntities.begin() + 2);
    handles.erase(handles.begin() + 2);
    pool.commit();
    GpuPicker picker(context(), gpuWorld, &pool);

    std::vector<PickRequest> rays;
    for (int i = 0; i < 400; ++i) {
        glm::vec3 origin(u(rng) * 96.0f - 24.0f, u(rng) * 64.0f - 16.0f, u(rng) * 128.0f - 32.0f);
        const CpuEntity& target = cpuEntities[size_t(i) % cpuEntities.size()];
        glm::vec3 direction = glm::vec3(target.position) + glm::vec3(u(rng), u(rng), u(rng)) * 4.0f - 2.0f - origin;
        rays.push_back({origin, direction, 0.0f});
    }
    std::vector<PickResult> gpu = picker.pick(rays);
    int entityHits = 0, disagreements = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        PickResult cpu = pickCpu(world, glm::dvec3(rays[i].origin), glm::dvec3(rays[i].direction), std::numeric_limits<double>::infinity(), cpuEntities);
        int cpuHandle = cpu.entity >= 0 ? int(handles[size_t(cpu.entity)]) : -1;
        ASSERT_EQ(gpu[i].hit, cpu.hit) << "ray " << i;
        if (!cpu.hit) continue;
        entityHits += cpu.entity >= 0;
        EXPECT_NEAR(gpu[i].distance, cpu.distance, 1e-3 + 1e-5 * cpu.distance) << "ray " << i;
        // A ray through an edge or corner within float rounding may take either face or volume.
        bool same = gpu[i].entity == cpuHandle && gpu[i].voxel == cpu.voxel && gpu[i].normal == cpu.normal && gpu[i].material == cpu.material;
        disagreements += !same;
    }
    EXPECT_GT(entityHits, 200);
    EXPECT_LE(disagreements, 4) << "of " << rays.size() << " rays";
}

} // namespace
} // namespace voxel
