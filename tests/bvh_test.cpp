// The entity BVH (binned SAH, two child boxes per node): its structure read back from the node
// array exactly as the shader reads it, a CPU copy of the shader's ordered walk against brute force
// over the boxes, the depth bound that keeps the shader's stack from overflowing, the build time,
// and on the GPU, depth and shadows of hundreds of entities against the CPU reference.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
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

constexpr float kMiss = 1e30f;

// A child slot of a node as the shader decodes it.
struct Child {
    glm::vec3 lo, hi;
    int link;
    bool leaf() const { return link < 0; }
    int first() const { return (~link) >> BVH_LEAF_COUNT_BITS; }
    int count() const { return (~link) & ((1 << BVH_LEAF_COUNT_BITS) - 1); }
};

Child child(const gpu::BvhNode& node, int which)
{
    const glm::vec4& lo = which == 0 ? node.min0 : node.min1;
    const glm::vec4& hi = which == 0 ? node.max0 : node.max1;
    return {glm::vec3(lo), glm::vec3(hi), std::bit_cast<int>(lo.w)};
}

// The shader's slab test (entity_traversal.glsl, boxEntry), in the same float operations.
glm::vec3 safeInverse(glm::vec3 d)
{
    return {d.x != 0.0f ? 1.0f / d.x : kMiss, d.y != 0.0f ? 1.0f / d.y : kMiss, d.z != 0.0f ? 1.0f / d.z : kMiss};
}

float boxEntry(glm::vec3 o, glm::vec3 invD, glm::vec3 lo, glm::vec3 hi)
{
    glm::vec3 t0 = (lo - o) * invD, t1 = (hi - o) * invD;
    glm::vec3 tn = glm::min(t0, t1), tf = glm::max(t0, t1);
    float a = std::max(std::max(tn.x, tn.y), std::max(tn.z, 0.0f));
    float b = std::min(std::min(tf.x, tf.y), tf.z);
    return a <= b ? a : kMiss;
}

struct BoxHit {
    float t = kMiss;
    int id = -1;
    int nodeVisits = 0;
};

// The shader's walk over the node array, with an entity "hit" being its own world box: nearer
// child first, farther pushed with its entry distance, both pruned by the closest hit so far.
BoxHit walk(const EntityBvh& bvh, const std::vector<EntityBox>& byId, glm::vec3 o, glm::vec3 d, bool anyHit)
{
    BoxHit best;
    if (bvh.nodes.empty()) return best;
    glm::vec3 invD = safeInverse(d);
    int stackLink[BVH_STACK_SIZE];
    float stackEntry[BVH_STACK_SIZE];
    int top = 0, link = 0;
    for (;;) {
        if (link >= 0) {
            const gpu::BvhNode& node = bvh.nodes[size_t(link)];
            best.nodeVisits++;
            Child c0 = child(node, 0), c1 = child(node, 1);
            float t0 = boxEntry(o, invD, c0.lo, c0.hi), t1 = boxEntry(o, invD, c1.lo, c1.hi);
            bool hit0 = t0 < best.t, hit1 = t1 < best.t;
            if (hit0 && hit1) {
                bool swap = t1 < t0;
                EXPECT_LT(top, BVH_STACK_SIZE);
                if (top < BVH_STACK_SIZE) {
                    stackLink[top] = swap ? c0.link : c1.link;
                    stackEntry[top++] = std::max(t0, t1);
                }
                link = swap ? c1.link : c0.link;
                continue;
            }
            if (hit0 || hit1) {
                link = hit0 ? c0.link : c1.link;
                continue;
            }
        } else {
            Child leaf{{}, {}, link};
            for (int i = 0; i < leaf.count(); ++i) {
                int id = bvh.entities[size_t(leaf.first() + i)];
                float t = boxEntry(o, invD, byId[size_t(id)].lo, byId[size_t(id)].hi);
                if (t < best.t) {
                    best.t = t;
                    best.id = id;
                    if (anyHit) return best;
                }
            }
        }
        for (;;) {
            if (top == 0) return best;
            --top;
            if (stackEntry[top] < best.t) break;
        }
        link = stackLink[top];
    }
}

BoxHit bruteForce(const std::vector<EntityBox>& byId, glm::vec3 o, glm::vec3 d)
{
    BoxHit best;
    glm::vec3 invD = safeInverse(d);
    for (const EntityBox& b : byId) {
        float t = boxEntry(o, invD, b.lo, b.hi);
        if (t < best.t) {
            best.t = t;
            best.id = b.id;
        }
    }
    return best;
}

bool contains(const Child& outer, glm::vec3 lo, glm::vec3 hi)
{
    return glm::all(glm::lessThanEqual(outer.lo, lo)) && glm::all(glm::greaterThanEqual(outer.hi, hi));
}

// Walks the node array from the root and checks it is a tree over all ids, each once, with every
// child box containing what it holds and no path deeper than the shader's stack.
void checkStructure(const EntityBvh& bvh, const std::vector<EntityBox>& byId)
{
    size_t n = byId.size();
    if (n == 0) {
        EXPECT_TRUE(bvh.nodes.empty());
        return;
    }
    ASSERT_FALSE(bvh.nodes.empty());
    ASSERT_EQ(bvh.entities.size(), n);
    EXPECT_LE(bvh.nodes.size(), std::max<size_t>(1, n - 1));
    EXPECT_LE(bvh.depth, BVH_STACK_SIZE);
    std::vector<int> nodeSeen(bvh.nodes.size(), 0), slotSeen(n, 0), idSeen(n, 0);
    int maxDepth = 0, emptySlots = 0;
    struct Item {
        int node, depth;
    };
    std::vector<Item> pending{{0, 1}};
    while (!pending.empty()) {
        Item item = pending.back();
        pending.pop_back();
        ASSERT_GE(item.node, 0);
        ASSERT_LT(size_t(item.node), bvh.nodes.size());
        ASSERT_EQ(nodeSeen[size_t(item.node)]++, 0) << "node " << item.node << " reached twice";
        maxDepth = std::max(maxDepth, item.depth);
        for (int which = 0; which < 2; ++which) {
            Child c = child(bvh.nodes[size_t(item.node)], which);
            if (!c.leaf()) {
                const gpu::BvhNode& inner = bvh.nodes[size_t(c.link)];
                for (int k = 0; k < 2; ++k) {
                    Child grand = child(inner, k);
                    if (grand.leaf() && grand.count() == 0) continue;
                    EXPECT_TRUE(contains(c, grand.lo, grand.hi)) << "node " << c.link << " child " << k;
                }
                pending.push_back({c.link, item.depth + 1});
                continue;
            }
            if (c.count() == 0) { // only a root holding everything in its other slot has one
                EXPECT_EQ(item.node, 0);
                ++emptySlots;
                continue;
            }
            EXPECT_LE(c.count(), BVH_LEAF_SIZE);
            for (int i = 0; i < c.count(); ++i) {
                size_t slot = size_t(c.first() + i);
                ASSERT_LT(slot, n);
                EXPECT_EQ(slotSeen[slot]++, 0) << "entity slot " << slot << " in two leaves";
                int id = bvh.entities[slot];
                ASSERT_GE(id, 0);
                ASSERT_LT(size_t(id), n);
                idSeen[size_t(id)]++;
                EXPECT_TRUE(contains(c, byId[size_t(id)].lo, byId[size_t(id)].hi)) << "entity " << id;
            }
        }
    }
    EXPECT_EQ(maxDepth, bvh.depth);
    EXPECT_LE(emptySlots, 1);
    EXPECT_EQ(std::count(nodeSeen.begin(), nodeSeen.end(), 0), 0) << "unreachable nodes";
    EXPECT_EQ(std::count(slotSeen.begin(), slotSeen.end(), 1), std::ptrdiff_t(n));
    EXPECT_EQ(std::count(idSeen.begin(), idSeen.end(), 1), std::ptrdiff_t(n)) << "every entity exactly once";
}

enum class Layout { Uniform, Clustered, Identical, Geometric, Flat };

// Boxes with ids 0..n-1 (index = id). Geometric spacing makes SAH peel one box off at a time, the
// case the depth limit exists for.
std::vector<EntityBox> makeBoxes(size_t n, Layout layout, uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::normal_distribution<float> g(0.0f, 1.0f);
    std::vector<EntityBox> boxes(n);
    glm::vec3 clusters[4];
    for (auto& c : clusters) c = glm::vec3(u(rng), u(rng), u(rng)) * 500.0f;
    for (size_t i = 0; i < n; ++i) {
        glm::vec3 c, e = glm::vec3(2.0f + 14.0f * u(rng), 2.0f + 14.0f * u(rng), 2.0f + 14.0f * u(rng));
        switch (layout) {
        case Layout::Uniform: c = glm::vec3(u(rng), u(rng), u(rng)) * 500.0f; break;
        case Layout::Clustered: c = clusters[i % 4] + glm::vec3(g(rng), g(rng), g(rng)) * 20.0f; break;
        case Layout::Identical:
            c = glm::vec3(100.0f);
            e = glm::vec3(5.0f);
            break;
        case Layout::Geometric:
            c = glm::vec3(std::pow(1.25f, float(i)), 0.0f, 0.0f);
            e = glm::vec3(0.25f) * std::max(1.0f, c.x * 0.01f);
            break;
        case Layout::Flat: c = glm::vec3(u(rng) * 500.0f, 7.0f, u(rng) * 500.0f); break;
        }
        boxes[i].lo = c - e;
        boxes[i].hi = c + e;
        boxes[i].id = int(i);
    }
    return boxes;
}

EntityBvh build(const std::vector<EntityBox>& byId)
{
    std::vector<EntityBox> boxes = byId;
    std::shuffle(boxes.begin(), boxes.end(), std::mt19937(99));
    EntityBvh bvh;
    EntityBvhBuilder builder;
    builder.build(boxes, bvh);
    return bvh;
}

// Rays enter an entity below the levels that hold a solid voxel in every cell.
TEST(EntityStartLevel, StartsBelowTheLevelsWithoutEmptyCells)
{
    auto startLevel = [](const VoxelVolume& volume) {
        CountOctree octree(volume.size(), 8);
        octree.build(volume);
        return entityStartLevel(octree);
    };
    EXPECT_EQ(startLevel(makeSphereVolume(16.0f, 2)), -1); // no empty 8^3 leaf: the voxels
    EXPECT_EQ(startLevel(makeBoxVolume({32, 16, 32}, 2)), -1);
    EXPECT_EQ(startLevel(makeSphereVolume(32.0f, 2)), 0); // empty corner leaves, no empty 16^3 cell
    VoxelVolume one({32, 32, 32});
    one.set({3, 3, 3}, 1);
    EXPECT_EQ(startLevel(one), 1); // only the root is full
    VoxelVolume empty({32, 32, 32});
    EXPECT_EQ(startLevel(empty), 2); // the root, which ends the ray at once
}

// An entity's solid bounds hold every point of every solid voxel, in its local space (the box is the
// exact one, the sphere no larger than its farthest voxel corner needs) and in the world at any
// rotation; an empty volume has none.
TEST(EntitySolidBounds, HoldEverySolidVoxelAndLittleMore)
{
    std::mt19937 rng(23);
    std::uniform_int_distribution<int> edge(1, 24);
    std::normal_distribution<float> n(0.0f, 1.0f);
    for (int trial = 0; trial < 60; ++trial) {
        SCOPED_TRACE(testing::Message() << "trial " << trial);
        glm::ivec3 size(edge(rng), edge(rng), edge(rng));
        VoxelVolume volume(size);
        // Sparse clusters, a single voxel, or a dense block with holes.
        std::bernoulli_distribution solid(trial % 3 == 0 ? 0.002 : trial % 3 == 1 ? 0.05 : 0.9);
        for (auto& v : volume.data()) v = solid(rng) ? MaterialId(1) : kEmpty;
        if (trial == 1) std::fill(volume.data().begin(), volume.data().end(), kEmpty);
        if (trial == 4) {
            std::fill(volume.data().begin(), volume.data().end(), kEmpty);
            volume.set(size - 1, 2);
        }
        EntitySolidBounds bounds = entitySolidBounds(volume);
        glm::ivec3 lo = size, hi(0);
        double farthest = 0.0;
        std::vector<glm::ivec3> voxels;
        for (int z = 0; z < size.z; ++z)
            for (int y = 0; y < size.y; ++y)
                for (int x = 0; x < size.x; ++x)
                    if (volume.at({x, y, z}) != kEmpty) voxels.push_back({x, y, z});
        if (voxels.empty()) {
            EXPECT_TRUE(bounds.empty());
            continue;
        }
        ASSERT_FALSE(bounds.empty());
        for (glm::ivec3 v : voxels) {
            lo = glm::min(lo, v);
            hi = glm::max(hi, v + 1);
            for (int corner = 0; corner < 8; ++corner) {
                glm::dvec3 p = glm::dvec3(v) + glm::dvec3(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
                double distance = glm::length(p - glm::dvec3(bounds.centre));
                farthest = std::max(farthest, distance);
                EXPECT_LE(distance, double(bounds.radius));
            }
        }
        EXPECT_EQ(bounds.lo, lo);
        EXPECT_EQ(bounds.hi, hi);
        EXPECT_LE(double(bounds.radius), farthest + 0.05);
        // World bounds at a random rotation hold every corner's world position.
        glm::quat rotation = glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng)));
        glm::vec3 position(n(rng) * 100.0f, n(rng) * 100.0f, n(rng) * 100.0f);
        glm::vec3 worldLo, worldHi, boxLo, boxHi;
        GpuEntityPool::solidWorldBounds(size, bounds, position, rotation, worldLo, worldHi);
        GpuEntityPool::worldBounds(size, position, rotation, boxLo, boxHi);
        glm::dmat3 r = glm::mat3_cast(rotation);
        for (glm::ivec3 v : voxels)
            for (int corner = 0; corner < 8; ++corner) {
                glm::dvec3 local = glm::dvec3(v) + glm::dvec3(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
                glm::dvec3 world = r * (local - glm::dvec3(size) * 0.5) + glm::dvec3(position);
                for (int axis = 0; axis < 3; ++axis) {
                    EXPECT_GE(world[axis], double(worldLo[axis]));
                    EXPECT_LE(world[axis], double(worldHi[axis]));
                }
            }
        for (int axis = 0; axis < 3; ++axis) {
            EXPECT_GE(worldLo[axis], boxLo[axis] - 0.01f);
            EXPECT_LE(worldHi[axis], boxHi[axis] + 0.01f);
        }
    }
}

TEST(Bvh, EveryEntityOnceAndBoundsNest)
{
    for (Layout layout : {Layout::Uniform, Layout::Clustered, Layout::Identical, Layout::Flat})
        for (size_t n : {0, 1, 2, 3, 4, 5, 9, 17, 100, 1000, 10000}) {
            SCOPED_TRACE(testing::Message() << "layout " << int(layout) << ", " << n << " boxes");
            std::vector<EntityBox> byId = makeBoxes(n, layout, uint32_t(n) * 7 + uint32_t(layout));
            checkStructure(build(byId), byId);
        }
}

TEST(Bvh, DepthStaysWithinTheShaderStack)
{
    // Unchecked, SAH splits geometrically spaced boxes one at a time: a path as long as the set.
    std::vector<EntityBox> byId = makeBoxes(300, Layout::Geometric, 5);
    EntityBvh bvh = build(byId);
    EXPECT_GT(bvh.depth, 16); // the limit really was reached ...
    EXPECT_LE(bvh.depth, BVH_STACK_SIZE); // ... and held
    checkStructure(bvh, byId);
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int i = 0; i < 500; ++i) {
        glm::vec3 o(u(rng) * 50.0f, u(rng) * 10.0f + 0.1f, u(rng) * 10.0f);
        glm::vec3 d = glm::normalize(glm::vec3(1.0f, u(rng) * 0.01f, u(rng) * 0.01f));
        EXPECT_EQ(walk(bvh, byId, o, d, false).t, bruteForce(byId, o, d).t);
    }
}

TEST(Bvh, WalkFindsTheClosestBoxLikeBruteForce)
{
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (Layout layout : {Layout::Uniform, Layout::Clustered, Layout::Flat, Layout::Identical})
        for (size_t n : {1, 3, 6, 50, 2000}) {
            SCOPED_TRACE(testing::Message() << "layout " << int(layout) << ", " << n << " boxes");
            std::vector<EntityBox> byId = makeBoxes(n, layout, uint32_t(n) + 100 * uint32_t(layout));
            EntityBvh bvh = build(byId);
            long visits = 0, hits = 0;
            const int rays = 2000;
            for (int i = 0; i < rays; ++i) {
                // Origins outside and inside the cloud; some axis-aligned directions (zero slopes).
                glm::vec3 o = glm::vec3(u(rng), u(rng), u(rng)) * 700.0f - 100.0f;
                glm::vec3 d(g(rng), g(rng), g(rng));
                if (i % 5 == 0) d[i % 3] = 0.0f;
                if (i % 7 == 0) {
                    d = glm::vec3(0.0f);
                    d[i % 3] = i % 2 ? 1.0f : -1.0f;
                }
                if (i % 3 == 0) d = glm::vec3(250.0f) - o + glm::vec3(g(rng), g(rng), g(rng)) * 60.0f; // into the cloud
                d = glm::normalize(d);
                BoxHit expected = bruteForce(byId, o, d);
                BoxHit closest = walk(bvh, byId, o, d, false);
                ASSERT_EQ(closest.t, expected.t) << "ray " << i;
                if (expected.id >= 0) {
                    const EntityBox& found = byId[size_t(closest.id)];
                    EXPECT_EQ(boxEntry(o, safeInverse(d), found.lo, found.hi), expected.t);
                }
                EXPECT_EQ(walk(bvh, byId, o, d, true).id >= 0, expected.id >= 0) << "ray " << i;
                visits += closest.nodeVisits;
                hits += expected.id >= 0;
            }
            if (n == 2000 && layout == Layout::Uniform) {
                // The walk is a real search: far fewer node visits than boxes.
                EXPECT_LT(double(visits) / rays, 0.05 * double(n));
                EXPECT_GT(hits, rays / 4);
            }
        }
}

glm::dquat randomRotation(std::mt19937& rng)
{
    std::normal_distribution<double> n(0.0, 1.0);
    return glm::normalize(glm::dquat(n(rng), n(rng), n(rng), n(rng)));
}

// Hundreds of rotated entities, so the walk runs deep trees with pruning and both push orders:
// primary depth must equal the brute-force CPU reference and sun shadows (the any-hit path) must
// fall where the CPU reference says.
TEST_F(GpuTest, ManyEntitiesMatchCpuReference)
{
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    VoxelVolume world({64, 40, 64});
    for (int z = 0; z < 64; ++z)
        for (int x = 0; x < 64; ++x)
            for (int y = 0; y < 3 + (x * 3 + z) % 4; ++y) world.set({x, y, z}, 1);
    std::vector<VoxelVolume> shapes;
    shapes.push_back(makeSphereVolume(2.5f, 2));
    shapes.push_back(makeBoxVolume({3, 2, 5}, 3));
    shapes.push_back(makeBoxVolume({1, 1, 1}, 4));
    shapes.push_back(makeSphereVolume(1.5f, 5));
    shapes.push_back(makeBoxVolume({6, 1, 2}, 6));
    // With leaf edge 2 these have 5 and 6 octree levels, so the DDA also reads levels 4 and up
    // (the second half of the level table it is handed); the rod is empty near its origin, so a
    // wrong level offset there reads an empty cell and loses the rod.
    VoxelVolume slab({20, 5, 17}, 7);
    std::bernoulli_distribution hole(0.2);
    for (auto& v : slab.data())
        if (hole(rng)) v = 0;
    shapes.push_back(std::move(slab));
    VoxelVolume rod({33, 4, 4});
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 4; ++y)
            for (int x = 20; x < 33; ++x) rod.set({x, y, z}, 8);
    shapes.push_back(std::move(rod));

    GpuWorld gpuWorld(context(), {world.size(), 8, false});
    gpuWorld.upload(world);
    gpuWorld.uploadPalette(Palette{});
    const int count = 300;
    GpuEntityPool pool(context(), {1u << 20, 1u << 18, count, 2});
    std::vector<CpuEntity> cpu;
    for (int i = 0; i < count; ++i) {
        // Mostly small shapes, a few large ones.
        const VoxelVolume& shape = shapes[i % 20 == 0 ? 5 + size_t(i / 20) % 2 : size_t(i) % 5];
        GpuEntityPool::Handle h = pool.add(shape);
        CpuEntity e;
        e.volume = &shape;
        // A dense cloud over the terrain, some entities overlapping, some axis-aligned.
        e.position = glm::dvec3(8 + u(rng) * 48, 10 + u(rng) * 22, 8 + u(rng) * 48);
        e.rotation = i % 4 == 0 ? glm::dquat(1, 0, 0, 0) : randomRotation(rng);
        pool.setTransform(h, glm::vec3(e.position), glm::quat(e.rotation));
        cpu.push_back(e);
    }
    pool.commit();
    EXPECT_GT(pool.bvh().depth, 4);

    const int w = 96, h = 72;
    Renderer renderer(context(), w, h);
    RenderPolicy worldFirst = defaultRenderPolicy(context(), w, h), entitiesFirst = worldFirst;
    worldFirst.entitiesFirst = worldFirst.entitiesFirstAtSingleTraceSite = false;
    entitiesFirst.entitiesFirst = entitiesFirst.entitiesFirstAtSingleTraceSite = true;
    Renderer ordered[2] = {Renderer(context(), w, h, worldFirst), Renderer(context(), w, h, entitiesFirst)};
    const glm::vec3 sun = glm::normalize(glm::vec3(0.4f, 1.0f, 0.25f));
    size_t compared = 0, shadowMismatches = 0, shadowed = 0;
    for (int trial = 0; trial < 3; ++trial) {
        Camera camera;
        if (trial == 2) { // inside the cloud
            camera.position = glm::vec3(30, 22, 30);
            camera.lookAt = glm::vec3(50, 18, 45);
        } else {
            camera.position = glm::vec3(32 + 60 * std::cos(2.0 * trial + 0.5), 50, 32 + 60 * std::sin(2.0 * trial + 0.5));
            camera.lookAt = glm::vec3(32, 16, 32);
        }
        camera.fovDeg = 60.0f;
        RenderSettings s;
        s.width = w;
        s.height = h;
        s.reflections = 0;
        s.sunDirection = sun;
        s.shadows = false;
        renderer.render(gpuWorld, &pool, camera, s);
        std::vector<uint8_t> unshadowed = renderer.readColor();
        s.shadows = true;
        renderer.render(gpuWorld, &pool, camera, s);
        std::vector<uint8_t> color = renderer.readColor();
        std::vector<float> depth = renderer.readDepth();
        // A frame with a mirror bounce traces through the single-call-site loop (raycast.comp); no
        // material here reflects, so it must give the same image, shadows included.
        s.reflections = 1;
        renderer.render(gpuWorld, &pool, camera, s);
        EXPECT_EQ(renderer.readColor(), color) << "trial " << trial;
        // Primary rays may take their tile's entities before the world or after it: the same hits.
        for (int first = 0; first < 2; ++first) {
            ordered[first].render(gpuWorld, &pool, camera, s);
            EXPECT_EQ(ordered[first].readColor(), color) << "trial " << trial << ", entities first " << first;
            EXPECT_EQ(ordered[first].readDepth(), depth) << "trial " << trial << ", entities first " << first;
        }
        s.reflections = 0;
        std::vector<double> reference = referenceDepth(world, cpu, camera, w, h);
        EXPECT_LE(test::depthMismatches(depth, reference, 2e-3, 2e-4), 8u) << "trial " << trial; // 0 on lavapipe

        // Shadows: where the sun is clearly above the surface, the pixel darkens exactly where a
        // CPU ray towards the sun (from just off the surface) is blocked.
        CameraBasis basis = cameraBasis(camera);
        glm::dvec3 o(camera.position);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                glm::dvec3 d = pixelRay(basis, x, y, w, h);
                int entity = -1;
                CpuHit hit = traceSceneCpu(world, cpu, o, d, &entity);
                if (!hit.hit) continue;
                glm::dvec3 n = glm::dvec3(hit.normal);
                if (entity >= 0) n = glm::mat3_cast(glm::normalize(cpu[size_t(entity)].rotation)) * n;
                if (glm::dot(n, glm::dvec3(sun)) < 0.2) continue;
                glm::dvec3 p = o + d * hit.t + n * 1e-4;
                bool blocked = traceSceneCpu(world, cpu, p, glm::dvec3(sun)).hit;
                size_t i = 4 * (size_t(y) * size_t(w) + size_t(x));
                bool darker = color[i] + 2 < unshadowed[i];
                ++compared;
                shadowed += blocked;
                shadowMismatches += blocked != darker;
            }
    }
    EXPECT_GT(shadowed, compared / 20); // the shadows are really there
    EXPECT_LE(double(shadowMismatches), 0.005 * double(compared)) << shadowMismatches << " of " << compared; // 0 on lavapipe
}

} // namespace
} // namespace voxel
