// The sun height map (sun_map.comp) only shortens shadow rays: frames with it must equal frames
// without it bit for bit, for any sun direction, texel edge, camera, edit and mirror bounce, while
// their shadow rays take fewer steps.
#include <limits>
#include <map>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "gpu_test_support.h"
#include "edit/gpu_editor.h"
#include "world/gpu_entities.h"
#include "world/gpu_world.h"
#include "render/renderer.h"
#include "grid/edit_command.h"
#include "grid/shapes.h"

namespace voxel {
namespace {

using test::GpuTest;

// Hills, floating boxes that cast shadows from high up, a slab of whole cells, a hollow block (its
// inner faces sit in cells that are neither empty nor full) and scattered single voxels.
VoxelVolume shadowScene(std::mt19937& rng, glm::ivec3 size)
{
    VoxelVolume v(size);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double phase = u(rng) * 6.0;
    for (int z = 0; z < size.z; ++z)
        for (int x = 0; x < size.x; ++x) {
            int height = int(size.y * (0.25 + 0.15 * std::sin(0.21 * x + phase) * std::cos(0.17 * z)));
            for (int y = 0; y < height; ++y) v.set({x, y, z}, MaterialId(1 + (x + z) % 2));
        }
    for (int n = 0; n < 6; ++n) {
        glm::ivec3 lo(int(u(rng) * size.x), int(size.y * (0.5 + 0.4 * u(rng))), int(u(rng) * size.z));
        glm::ivec3 ext(2 + int(u(rng) * 10), 1 + int(u(rng) * 4), 2 + int(u(rng) * 10));
        for (int z = lo.z; z < std::min(size.z, lo.z + ext.z); ++z)
            for (int y = lo.y; y < std::min(size.y, lo.y + ext.y); ++y)
                for (int x = lo.x; x < std::min(size.x, lo.x + ext.x); ++x) v.set({x, y, z}, 3);
    }
    // A slab of whole 4^3 cells: full cells whose top faces are the highest points of their lines.
    for (int z = 36; z < 52; ++z)
        for (int y = 32; y < 36; ++y)
            for (int x = 8; x < 24; ++x) v.set({x, y, z}, 3);
    glm::ivec3 lo = size / 3, hi = lo + glm::ivec3(14, 12, 14);
    for (int z = lo.z; z < hi.z; ++z)
        for (int y = lo.y; y < hi.y; ++y)
            for (int x = lo.x; x < hi.x; ++x) {
                bool wall = x < lo.x + 2 || x >= hi.x - 2 || y < lo.y + 2 || y >= hi.y - 2 || z < lo.z + 2 || z >= hi.z - 2;
                bool door = y < lo.y + 6 && z >= lo.z + 5 && z < lo.z + 9;
                v.set({x, y, z}, wall && !door ? 4 : 0);
            }
    for (int n = 0; n < 200; ++n) v.set({int(u(rng) * size.x), int(u(rng) * size.y), int(u(rng) * size.z)}, 2);
    return v;
}

Palette mirrorPalette()
{
    Palette palette;
    palette.materials[3].reflect = 0.7f; // the floating boxes: their mirror images have shadow rays too
    return palette;
}

// A 64x40x64 shadowScene on the GPU, for the scenes with entities.
std::unique_ptr<GpuWorld> makeShadowWorld(gpu::Context& context, std::mt19937& rng, const Palette& palette)
{
    glm::ivec3 size(64, 40, 64);
    auto world = std::make_unique<GpuWorld>(context, GpuWorldDesc{size, 8, false});
    world->upload(shadowScene(rng, size));
    world->uploadPalette(palette);
    return world;
}

struct Frame {
    std::vector<uint8_t> color;
    uint64_t steps = 0;
};

Frame renderFrame(Renderer& renderer, GpuWorld& world, const Camera& camera, const RenderSettings& s, const GpuEntityPool* entities = nullptr)
{
    renderer.render(world, entities, camera, s);
    Frame f;
    f.color = renderer.readColor();
    for (uint32_t h : renderer.readHeat()) f.steps += h;
    return f;
}

// The map's frame: axes perpendicular to the sun and to each other, one texel edge apart, and every
// point of the volume at least a texel inside the map, for any sun direction and world shape.
TEST(SunMapFrame, CoversTheVolumeForEverySunDirection)
{
    std::mt19937 rng(3);
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (int trial = 0; trial < 200; ++trial) {
        glm::vec3 sun = trial < 6 ? glm::vec3(trial % 3 == 0, trial % 3 == 1, trial % 3 == 2) * (trial < 3 ? 1.0f : -1.0f)
                                  : glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
        glm::ivec3 size(1 + trial % 97, 1 + (trial * 7) % 300, 1 + (trial * 13) % 150);
        float texel = 0.5f + float(trial % 8);
        SunMapFrame frame = sunMapFrame(size, sun, texel);
        glm::vec3 u = glm::vec3(frame.axisU) * texel, v = glm::vec3(frame.axisV) * texel;
        EXPECT_NEAR(glm::dot(u, sun), 0.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(v, sun), 0.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(u, v), 0.0f, 1e-5f);
        EXPECT_NEAR(glm::length(u), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::length(v), 1.0f, 1e-5f);
        for (int corner = 0; corner < 8; ++corner) {
            glm::vec3 p((corner & 1) ? size.x : 0, (corner & 2) ? size.y : 0, (corner & 4) ? size.z : 0);
            glm::vec2 at(glm::dot(p, glm::vec3(frame.axisU)) + frame.axisU.w, glm::dot(p, glm::vec3(frame.axisV)) + frame.axisV.w);
            EXPECT_GE(at.x, 0.99f);
            EXPECT_GE(at.y, 0.99f);
            EXPECT_LE(at.x, float(frame.texels.x) - 1.01f);
            EXPECT_LE(at.y, float(frame.texels.y) - 1.01f);
            EXPECT_GT(glm::dot(p, sun) - frame.depthOrigin, 0.99f);
        }
    }
}

TEST_F(GpuTest, SunHeightMapLeavesShadowsUnchanged)
{
    std::mt19937 rng(41);
    const glm::vec3 suns[] = {{0.45f, 0.8f, 0.3f}, {0.0f, 1.0f, 0.0f}, {-1.0f, 0.0f, 0.0f}, {-0.3f, 0.7f, -0.6f},
                              {0.05f, 0.2f, -0.98f}, {0.7f, 0.7f, 0.0f}};
    const float texels[] = {2.0f, 0.5f, 1.0f, 3.0f, 8.0f, 2.0f};
    const int w = 96, h = 64;
    // A renderer per texel edge, kept across scenes (each compiles its pipelines once).
    std::map<float, std::unique_ptr<Renderer>> mapped;
    auto mappedRenderer = [&](float texel) -> Renderer& {
        std::unique_ptr<Renderer>& renderer = mapped[texel];
        if (!renderer) {
            RenderPolicy policy = defaultRenderPolicy(context(), w, h);
            policy.sunMapTexel = texel;
            renderer = std::make_unique<Renderer>(context(), w, h, policy);
        }
        return *renderer;
    };
    size_t shadowedFrames = 0;
    for (int scene = 0; scene < 2; ++scene) {
        glm::ivec3 size = scene == 0 ? glm::ivec3(64, 48, 64) : glm::ivec3(70, 41, 53); // partial cells at the edges
        VoxelVolume volume = shadowScene(rng, size);
        GpuWorld world(context(), {size, 8, false});
        world.upload(volume);
        world.uploadPalette(mirrorPalette());
        RenderPolicy noMap = defaultRenderPolicy(context(), w, h);
        noMap.sunMapTexel = 0.0f;
        Renderer plain(context(), w, h, noMap);
        for (int k = 0; k < 6; ++k) {
            Renderer& mapped = mappedRenderer(texels[k]);
            Camera camera;
            if (k % 3 == 2) { // inside the volume, under the floating boxes
                camera.position = glm::vec3(size) * glm::vec3(0.2f, 0.6f, 0.25f);
                camera.lookAt = glm::vec3(size) * glm::vec3(0.7f, 0.3f, 0.6f);
            } else {
                camera.position = glm::vec3(size.x * (k % 2 ? -0.4f : 1.3f), size.y * 1.8f, size.z * (k % 2 ? 1.2f : -0.3f));
                camera.lookAt = glm::vec3(size) * 0.5f;
            }
            RenderSettings s;
            s.width = w;
            s.height = h;
            s.sunDirection = suns[k];
            s.reflections = k % 2;
            Frame without = renderFrame(plain, world, camera, s);
            Frame with = renderFrame(mapped, world, camera, s);
            EXPECT_EQ(with.color, without.color) << "scene " << scene << ", sun " << k << ", texel " << texels[k];
            EXPECT_LT(with.steps, without.steps) << "scene " << scene << ", sun " << k;
            s.shadows = false;
            shadowedFrames += renderFrame(plain, world, camera, s).color != without.color;
        }
    }
    EXPECT_EQ(shadowedFrames, 12u); // every frame has shadows to keep
}

TEST_F(GpuTest, SunHeightMapFollowsEditsAndTheSun)
{
    std::mt19937 rng(5);
    glm::ivec3 size(64, 48, 56);
    VoxelVolume volume = shadowScene(rng, size);
    GpuWorld world(context(), {size, 8, true});
    world.upload(volume);
    world.uploadPalette(mirrorPalette());
    GpuEditor editor(context(), world);
    const int w = 80, h = 56;
    RenderPolicy noMap = defaultRenderPolicy(context(), w, h);
    noMap.sunMapTexel = 0.0f;
    Renderer plain(context(), w, h, noMap), mapped(context(), w, h);
    Camera camera;
    camera.position = glm::vec3(-20.0f, 80.0f, -30.0f);
    camera.lookAt = glm::vec3(size) * 0.5f;
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    RenderSettings s;
    s.width = w;
    s.height = h;
    for (int frame = 0; frame < 6; ++frame) {
        // The sun moves on some frames, the voxels change on others, both on some.
        if (frame % 3 != 1) s.sunDirection = glm::normalize(glm::vec3(u(rng) - 0.5f, 0.3f + u(rng), u(rng) - 0.5f));
        EXPECT_EQ(renderFrame(mapped, world, camera, s).color, renderFrame(plain, world, camera, s).color) << "frame " << frame;
        if (frame % 3 == 2) continue;
        // A roof over part of the hills (new shadows far below it) or a hole through one.
        glm::vec3 centre(u(rng) * size.x, size.y * (0.6f + 0.3f * u(rng)), u(rng) * size.z);
        EditCommand edit = sphereEdit(frame % 2 ? EditOp::CarveSphere : EditOp::FillSphere, centre, 5.0f + 5.0f * u(rng), 5);
        editor.apply(std::span<const EditCommand>(&edit, 1));
    }
}

// Shadow rays test only the entities of their sun grid cell: a cloud of rotated entities, dense enough
// that some cells overflow (those rays walk the BVH), some reaching out of the world, must cast the
// same shadows on the world and on each other as through the BVH alone.
TEST_F(GpuTest, SunGridCastsTheSameEntityShadowsAsTheBvh)
{
    std::mt19937 rng(77);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::normal_distribution<float> g(0.0f, 1.0f);
    std::unique_ptr<GpuWorld> shadowWorld = makeShadowWorld(context(), rng, mirrorPalette());
    GpuWorld& world = *shadowWorld;
    std::vector<VoxelVolume> shapes;
    shapes.push_back(makeSphereVolume(3.5f, 5));
    shapes.push_back(makeBoxVolume({6, 2, 5}, 3)); // reflective, so mirror rays' shadows meet the grid too
    shapes.push_back(makeBoxVolume({1, 1, 1}, 6));
    shapes.push_back(makeBoxVolume({20, 3, 4}, 7));
    const int count = 160;
    GpuEntityPool pool(context(), {1u << 20, 1u << 18, count, 2});
    for (int i = 0; i < count; ++i) {
        GpuEntityPool::Handle handle = pool.add(shapes[size_t(i) % shapes.size()]);
        // Most over the hills, a dense knot over one spot (cells with more than fit), a few outside the world.
        glm::vec3 position(u(rng) * 64.0f, 18.0f + u(rng) * 18.0f, u(rng) * 64.0f);
        if (i % 4 == 0) position = glm::vec3(30.0f, 30.0f, 30.0f) + 3.0f * glm::vec3(g(rng), g(rng), g(rng));
        if (i % 23 == 0) position = glm::vec3(-6.0f + 80.0f * float(i % 2), 34.0f + 10.0f * u(rng), 70.0f * u(rng));
        // Some stick out of the slab of whole cells and out of the hills, their lit faces right next to
        // full cells of the world.
        if (i % 11 == 5) position = glm::vec3(10.0f + 12.0f * u(rng), 34.0f, 38.0f + 12.0f * u(rng));
        if (i % 11 == 7) position = glm::vec3(u(rng) * 64.0f, 4.0f, u(rng) * 64.0f);
        glm::quat rotation = i % 5 == 0 ? glm::quat(1.0f, 0.0f, 0.0f, 0.0f) : glm::normalize(glm::quat(g(rng), g(rng), g(rng), g(rng)));
        pool.setTransform(handle, position, rotation);
    }
    pool.commit();
    const int w = 96, h = 72;
    RenderPolicy noMap = defaultRenderPolicy(context(), w, h), unrolledLoop = noMap;
    noMap.sunMapTexel = 0.0f;
    // Frames with a mirror bounce run the one-call-site loop; the unrolled loop must light them alike.
    unrolledLoop.singleTraceSite = false;
    Renderer plain(context(), w, h, noMap), mapped(context(), w, h), unrolled(context(), w, h, unrolledLoop);
    const glm::vec3 suns[] = {{0.45f, 0.8f, 0.3f}, {0.0f, 1.0f, 0.0f}, {-0.6f, 0.5f, 0.2f}, {0.3f, 0.9f, -0.4f}};
    for (int k = 0; k < 4; ++k) {
        Camera camera;
        camera.position = k == 3 ? glm::vec3(20.0f, 26.0f, 14.0f) : glm::vec3(32.0f + 70.0f * std::cos(1.7f * k), 60.0f, 32.0f + 70.0f * std::sin(1.7f * k));
        camera.lookAt = glm::vec3(32.0f, 16.0f, 32.0f);
        RenderSettings s;
        s.width = w;
        s.height = h;
        s.sunDirection = suns[k];
        s.reflections = k % 2;
        Frame without = renderFrame(plain, world, camera, s, &pool);
        Frame with = renderFrame(mapped, world, camera, s, &pool);
        EXPECT_EQ(with.color, without.color) << "sun " << k;
        if (s.reflections > 0) {
            EXPECT_EQ(renderFrame(unrolled, world, camera, s, &pool).color, with.color) << "sun " << k;
        }
        EXPECT_LT(with.steps, without.steps) << "sun " << k; // BVH nodes count as steps
        s.shadows = false;
        std::vector<uint8_t> unshadowed = renderFrame(plain, world, camera, s, &pool).color;
        EXPECT_NE(unshadowed, without.color) << "sun " << k;
        if (s.reflections > 0) {
            EXPECT_EQ(renderFrame(unrolled, world, camera, s, &pool).color, unshadowed) << "sun " << k;
        }
    }
}

// Mirror rays deferred to a pass of their own (the GPUs' choice) must give the frame of one pass: the
// mirror pass rebuilds each reflecting hit's light from its record, and its rays start where the
// main pass's would have gone on. Both loops of the one-pass frame, one and two bounces, with and
// without shadows; reflecting world boxes and reflecting rotated entities.
TEST_F(GpuTest, DeferredMirrorRaysGiveTheSameFrame)
{
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::normal_distribution<float> g(0.0f, 1.0f);
    Palette palette = mirrorPalette();
    palette.materials[2].reflect = 0.4f; // the hills' second material too: long mirror walks
    std::unique_ptr<GpuWorld> shadowWorld = makeShadowWorld(context(), rng, palette);
    GpuWorld& world = *shadowWorld;
    std::vector<VoxelVolume> shapes;
    shapes.push_back(makeSphereVolume(3.5f, 3));
    shapes.push_back(makeBoxVolume({6, 2, 5}, 5));
    shapes.push_back(makeBoxVolume({4, 4, 4}, 3));
    GpuEntityPool pool(context(), {1u << 20, 1u << 18, 64, 2});
    for (int i = 0; i < 40; ++i) {
        GpuEntityPool::Handle handle = pool.add(shapes[size_t(i) % shapes.size()]);
        glm::vec3 position(u(rng) * 64.0f, 14.0f + u(rng) * 20.0f, u(rng) * 64.0f);
        pool.setTransform(handle, position, glm::normalize(glm::quat(g(rng), g(rng), g(rng), g(rng))));
    }
    pool.commit();
    const int w = 96, h = 72;
    const RenderPolicy device = defaultRenderPolicy(context(), w, h);
    RenderPolicy deferring = device, unrolledLoop = device, singleSite = device;
    deferring.deferMirrorsMinEntities = 0; // the world alone too
    deferring.deferMirrorsMaxEntities = std::numeric_limits<int>::max();
    unrolledLoop.deferMirrorsMaxEntities = singleSite.deferMirrorsMaxEntities = -1;
    unrolledLoop.singleTraceSite = false;
    Renderer deferred(context(), w, h, deferring), unrolled(context(), w, h, unrolledLoop), single(context(), w, h, singleSite);
    size_t frames = 0;
    for (int k = 0; k < 4; ++k) {
        Camera camera;
        camera.position = k == 3 ? glm::vec3(20.0f, 26.0f, 14.0f) : glm::vec3(32.0f + 70.0f * std::cos(1.3f * k), 55.0f, 32.0f + 70.0f * std::sin(1.3f * k));
        camera.lookAt = glm::vec3(32.0f, 16.0f, 32.0f);
        for (int variant = 0; variant < 4; ++variant) {
            RenderSettings s;
            s.width = w;
            s.height = h;
            s.sunDirection = glm::normalize(glm::vec3(0.4f, 0.8f, 0.2f * float(k) - 0.3f));
            s.reflections = 1 + variant % 2;
            s.shadows = variant < 2;
            for (const GpuEntityPool* entities : std::initializer_list<const GpuEntityPool*>{nullptr, &pool}) {
                Renderer& whole = entities ? single : unrolled;
                whole.render(world, entities, camera, s);
                std::vector<uint8_t> color = whole.readColor();
                std::vector<float> depth = whole.readDepth();
                std::vector<uint32_t> heat = whole.readHeat();
                deferred.render(world, entities, camera, s);
                std::string where = "camera " + std::to_string(k) + ", variant " + std::to_string(variant) + (entities ? ", entities" : "");
                EXPECT_EQ(deferred.readColor(), color) << where;
                EXPECT_EQ(deferred.readDepth(), depth) << where;
                std::vector<uint32_t> deferredHeat = deferred.readHeat();
                if (entities) {
                    // The one-call-site loop takes a tile's entities after the world, so its rays count
                    // other steps; the unrolled loop's order is the deferred passes' order.
                    unrolled.render(world, entities, camera, s);
                    EXPECT_EQ(unrolled.readColor(), color) << where << ", unrolled";
                    heat = unrolled.readHeat();
                }
                EXPECT_EQ(deferredHeat, heat) << where;
                ++frames;
            }
        }
    }
    EXPECT_EQ(frames, 32u);
}

} // namespace
} // namespace voxel
