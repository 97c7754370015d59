// GPU raycaster against the double-precision CPU reference and analytic ray-box distances, over
// random scenes and cameras (outside and inside the volume, axis-aligned and grazing rays).
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "depth_compare.h"
#include "gpu_test_support.h"
#include "edit/gpu_editor.h"
#include "grid/cpu_raycaster.h"
#include "world/gpu_world.h"
#include "render/renderer.h"
#include "grid/count_octree.h"
#include "grid/edit_command.h"
#include "grid/shapes.h"

namespace voxel {
namespace {

using test::depthMismatches;
using test::GpuTest;

VoxelVolume randomScene(std::mt19937& rng, glm::ivec3 size)
{
    VoxelVolume v(size);
    std::uniform_int_distribution<int> kind(0, 2);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    // A mix of boxes, spheres and scattered single voxels: large empty space plus fine detail.
    for (int n = 0; n < 12; ++n) {
        glm::ivec3 lo(int(u(rng) * size.x), int(u(rng) * size.y), int(u(rng) * size.z));
        glm::ivec3 ext(1 + int(u(rng) * size.x / 3), 1 + int(u(rng) * size.y / 3), 1 + int(u(rng) * size.z / 3));
        int k = kind(rng);
        glm::dvec3 c = glm::dvec3(lo) + glm::dvec3(ext) * 0.5;
        double r = std::min({ext.x, ext.y, ext.z}) * 0.5;
        for (int z = lo.z; z < std::min(size.z, lo.z + ext.z); ++z)
            for (int y = lo.y; y < std::min(size.y, lo.y + ext.y); ++y)
                for (int x = lo.x; x < std::min(size.x, lo.x + ext.x); ++x) {
                    bool solid = k == 0 || (k == 1 && glm::length(glm::dvec3(x, y, z) + 0.5 - c) <= r) || (k == 2 && u(rng) < 0.02);
                    if (solid) v.set({x, y, z}, MaterialId(1 + n % 4));
                }
    }
    return v;
}

struct GpuDepth {
    std::vector<float> depth;
    std::vector<uint32_t> heat;
};

// How a test frame is rendered: the world's leaf size, the settings' octree and start passes, and
// changes to the device's render policy.
struct TestRender {
    bool octree = true;
    int leaf = 8;
    bool beam = true;
    std::function<void(RenderPolicy&)> policy; // empty: the device's policy as it is
};

GpuDepth renderDepth(gpu::Context& context, const VoxelVolume& volume, const Camera& camera, int w, int h, const TestRender& how = {})
{
    GpuWorld world(context, {volume.size(), how.leaf, false});
    world.upload(volume);
    Palette palette;
    world.uploadPalette(palette);
    RenderPolicy policy = defaultRenderPolicy(context, w, h);
    if (how.policy) how.policy(policy);
    Renderer renderer(context, w, h, policy);
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.useOctree = how.octree;
    s.beam = how.beam;
    renderer.render(world, camera, s);
    return {renderer.readDepth(), renderer.readHeat()};
}

TEST_F(GpuTest, DepthMatchesCpuReferenceOnRandomScenes)
{
    std::mt19937 rng(1234);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int w = 96, h = 72;
    size_t totalBad = 0, totalPixels = 0;
    for (int scene = 0; scene < 10; ++scene) {
        glm::ivec3 size(48 + scene * 7, 40 + scene * 5, 56 - scene * 2);
        VoxelVolume volume = randomScene(rng, size);
        for (int cam = 0; cam < 4; ++cam) {
            Camera camera;
            glm::vec3 centre = glm::vec3(size) * 0.5f;
            if (cam == 0) { // outside, looking at the centre
                camera.position = centre + glm::normalize(glm::vec3(u(rng) - 0.5, u(rng) - 0.3, u(rng) - 0.5)) * float(size.x) * 1.6f;
                camera.lookAt = centre;
            } else if (cam == 1) { // inside the volume, random direction
                camera.position = glm::vec3(u(rng) * size.x, u(rng) * size.y, u(rng) * size.z);
                camera.lookAt = camera.position + glm::vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
            } else if (cam == 2) { // axis-aligned view from an integer position: rays along voxel faces
                camera.position = glm::vec3(float(int(size.x / 2)), float(int(size.y / 2)), -20.0f);
                camera.lookAt = camera.position + glm::vec3(0, 0, 1);
            } else { // grazing: nearly parallel to the x-z plane at a voxel face height
                camera.position = glm::vec3(-10.0f, float(int(size.y / 3)), centre.z);
                camera.lookAt = glm::vec3(size.x, float(int(size.y / 3)) - 0.01f, centre.z + 3.0f);
            }
            camera.fovDeg = float(30.0 + 60.0 * u(rng));
            std::vector<double> ref = referenceDepth(volume, camera, w, h);
            // The octree walk in both forms (they must agree bit for bit; the indexed one with the
            // invocations in 2x4 blocks, the predicated one in rows), the predicated form with
            // lazy climbs, then the plain DDA. Lazy climbs step into a face neighbour where a descent
            // would round the ray's point into the cell, so on rays exactly along voxel faces they
            // may take the other of two touching cells: they answer to the reference alone.
            std::vector<float> indexedDepth;
            for (int mode = 0; mode < 4; ++mode) {
                TestRender how;
                how.octree = mode < 3;
                how.policy = [mode](RenderPolicy& p) {
                    p.predicatedWorldWalk = mode == 1 || mode == 2;
                    p.lazyClimbs = mode == 2;
                    p.laneBlocks = mode == 0;
                };
                GpuDepth gpu = renderDepth(context(), volume, camera, w, h, how);
                size_t bad = depthMismatches(gpu.depth, ref);
                totalBad += bad;
                totalPixels += gpu.depth.size();
                const char* name = mode == 0 ? " indexed walk" : mode == 1 ? " predicated walk" : mode == 2 ? " lazy climbs" : " plain";
                EXPECT_LE(bad, 4u) << "scene " << scene << " camera " << cam << name;
                if (mode == 0) indexedDepth = gpu.depth;
                if (mode == 1) {
                    EXPECT_EQ(std::memcmp(gpu.depth.data(), indexedDepth.data(), indexedDepth.size() * sizeof(float)), 0)
                        << "scene " << scene << " camera " << cam;
                }
            }
        }
    }
    // DESIGN.md bar: equal on all but at most 0.05% of pixels.
    EXPECT_LE(double(totalBad), 0.0005 * double(totalPixels)) << totalBad << " of " << totalPixels;
}

// Long thin worlds reach occupancy levels that small cubes never have (cells of 256 and 1,024
// voxels), so rays along them descend three and more levels at once.
TEST_F(GpuTest, DeepPyramidLevelsMatchCpuReference)
{
    std::mt19937 rng(99);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int w = 80, h = 48;
    for (glm::ivec3 size : {glm::ivec3(1100, 14, 12), glm::ivec3(10, 300, 1030)}) {
        VoxelVolume volume = randomScene(rng, size);
        int longAxis = size.x > size.z ? 0 : 2;
        for (int cam = 0; cam < 3; ++cam) {
            Camera camera;
            glm::vec3 far = glm::vec3(size) * 0.5f;
            far[longAxis] = float(size[longAxis]);
            if (cam == 0) { // from beyond one end, along the volume
                camera.position = glm::vec3(size) * 0.5f;
                camera.position[longAxis] = -15.0f;
                camera.lookAt = far + glm::vec3(0.3f, -0.2f, 0.1f);
            } else if (cam == 1) { // inside, looking along it
                camera.position = glm::vec3(u(rng) * size.x, u(rng) * size.y, u(rng) * size.z);
                camera.lookAt = camera.position;
                camera.lookAt[longAxis] += (cam % 2 ? 1.0f : -1.0f) * 100.0f;
                camera.lookAt.y += float(u(rng) - 0.5);
            } else { // grazing along a voxel face
                camera.position = glm::vec3(float(int(size.x / 2)), float(int(size.y / 2)), float(int(size.z / 2)));
                camera.position[longAxis] = -5.0f;
                camera.lookAt = camera.position;
                camera.lookAt[longAxis] = float(size[longAxis]);
                camera.lookAt.y -= 0.01f;
            }
            camera.fovDeg = 40.0f;
            std::vector<double> ref = referenceDepth(volume, camera, w, h);
            std::vector<float> indexedDepth;
            // The indexed walk, the predicated walk with lazy climbs (GPUs, large images; held to the
            // reference alone, see above) and without (bit for bit the indexed walk's depth).
            for (int mode = 0; mode < 3; ++mode) {
                TestRender how;
                how.policy = [mode](RenderPolicy& p) {
                    p.predicatedWorldWalk = mode > 0;
                    p.lazyClimbs = mode == 1;
                };
                GpuDepth gpu = renderDepth(context(), volume, camera, w, h, how);
                EXPECT_LE(depthMismatches(gpu.depth, ref), 2u) << "size " << size.x << "x" << size.y << "x" << size.z << " camera " << cam << " mode " << mode;
                if (mode == 0) indexedDepth = gpu.depth;
                if (mode == 2) {
                    EXPECT_EQ(std::memcmp(gpu.depth.data(), indexedDepth.data(), indexedDepth.size() * sizeof(float)), 0) << "camera " << cam;
                }
            }
        }
    }
}

TEST_F(GpuTest, BoxSceneMatchesAnalyticDistance)
{
    VoxelVolume volume({64, 64, 64});
    glm::ivec3 lo(20, 8, 24), hi(41, 30, 37);
    for (int z = lo.z; z < hi.z; ++z)
        for (int y = lo.y; y < hi.y; ++y)
            for (int x = lo.x; x < hi.x; ++x) volume.set({x, y, z}, 1);
    Camera camera;
    camera.position = glm::vec3(5.5f, 40.25f, -12.0f);
    camera.lookAt = glm::vec3(31.0f, 18.0f, 30.0f);
    camera.fovDeg = 50.0f;
    const int w = 128, h = 96;
    GpuDepth gpu = renderDepth(context(), volume, camera, w, h);
    CameraBasis basis = cameraBasis(camera);
    std::vector<double> analytic;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            analytic.push_back(rayBoxDistance(glm::dvec3(camera.position), pixelRay(basis, x, y, w, h), glm::dvec3(lo), glm::dvec3(hi)));
    EXPECT_LE(depthMismatches(gpu.depth, analytic), size_t(w * h) / 2000);
    size_t hits = 0;
    for (float d : gpu.depth) hits += std::isinf(d) ? 0 : 1;
    EXPECT_GT(hits, size_t(w * h) / 10); // the box is actually in view
}

TEST_F(GpuTest, OctreeTakesFewerStepsThanPlainTraversal)
{
    std::mt19937 rng(7);
    VoxelVolume volume = randomScene(rng, {96, 96, 96});
    Camera camera;
    camera.position = glm::vec3(48, 120, -80);
    camera.lookAt = glm::vec3(48, 40, 48);
    GpuDepth octree = renderDepth(context(), volume, camera, 64, 48);
    TestRender plainMode;
    plainMode.octree = false;
    GpuDepth plain = renderDepth(context(), volume, camera, 64, 48, plainMode);
    uint64_t a = 0, b = 0;
    for (size_t i = 0; i < octree.heat.size(); ++i) {
        a += octree.heat[i];
        b += plain.heat[i];
    }
    EXPECT_LT(a * 2, b);
    std::vector<double> plainDepth(plain.depth.begin(), plain.depth.end());
    EXPECT_LE(depthMismatches(octree.depth, plainDepth), 2u);
}

// The start passes' weak spots (beam pass, surface splat): lone voxels that few rays of a tile meet
// and a one-voxel rod along the far edge.
void addLoneVoxelsAndRod(VoxelVolume& volume, int count, std::mt19937& rng)
{
    std::uniform_real_distribution<double> u(0.0, 1.0);
    glm::ivec3 size = volume.size();
    for (int n = 0; n < count; ++n) volume.set({int(u(rng) * size.x), int(u(rng) * size.y), int(u(rng) * size.z)}, MaterialId(1 + n % 3));
    for (int x = 0; x < size.x; ++x) volume.set({x, size.y / 2, size.z - 1}, 2);
}

// Their cameras: 0-2 outside at 1.2, 4 and 12 volume widths, 3 inside, 4 grazing along the rod's face.
Camera startProofCamera(int cam, glm::ivec3 size, std::mt19937& rng)
{
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Camera camera;
    glm::vec3 centre = glm::vec3(size) * 0.5f;
    float distance = cam == 0 ? 1.2f : cam == 1 ? 4.0f : 12.0f;
    camera.position = centre + glm::normalize(glm::vec3(u(rng) - 0.5, u(rng) - 0.3, u(rng) - 0.5)) * float(size.x) * distance;
    camera.lookAt = centre + glm::vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * float(size.x) * 0.3f;
    if (cam == 3) {
        camera.position = glm::vec3(u(rng) * size.x, u(rng) * size.y, u(rng) * size.z);
        camera.lookAt = camera.position + glm::vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    } else if (cam == 4) {
        camera.position = glm::vec3(-15.0f, float(size.y / 2 + 1), float(size.z - 1));
        camera.lookAt = glm::vec3(float(size.x), float(size.y / 2 + 1) - 0.01f, float(size.z) - 0.5f);
    }
    camera.fovDeg = float(30.0 + 80.0 * u(rng));
    return camera;
}

// A start pass's frames against the reference and against the frame traced from the camera.
struct StartProofTally {
    size_t bad = 0, pixels = 0;
    uint64_t stepsWith = 0, stepsWithout = 0;
    // bitExact: the depth equals that of the frame without the pass, bit for bit.
    void add(const GpuDepth& with, const GpuDepth& without, const std::vector<double>& reference, bool bitExact, const std::string& where)
    {
        std::vector<double> withoutDepth(without.depth.begin(), without.depth.end());
        size_t b = depthMismatches(with.depth, reference);
        if (bitExact) {
            EXPECT_EQ(depthMismatches(with.depth, withoutDepth, 0.0, 0.0), 0u) << where;
        }
        EXPECT_LE(b, 2u) << where;
        bad += b;
        pixels += with.depth.size();
        for (size_t i = 0; i < with.heat.size(); ++i) {
            stepsWith += with.heat[i];
            stepsWithout += without.heat[i];
        }
    }
};

// The beam pass may only move ray starts forward over proven-empty space. Its weak spots are lone
// voxels that few rays of a tile meet, tiles at the volume's silhouette and wide cones (few pixels,
// wide fov, far cameras, where it stops at coarse levels), so the scenes are sparse single voxels and
// thin rods, and the cameras span near, far, inside and grazing.
TEST_F(GpuTest, BeamStartsNeverSkipAVoxel)
{
    std::mt19937 rng(4242);
    StartProofTally tally;
    for (int scene = 0; scene < 6; ++scene) {
        glm::ivec3 size(40 + scene * 9, 36 + scene * 6, 44 + scene * 5);
        VoxelVolume volume(size);
        addLoneVoxelsAndRod(volume, 20 + scene * 15, rng);
        for (int cam = 0; cam < 5; ++cam) {
            Camera camera = startProofCamera(cam, size, rng);
            int w = cam == 2 ? 40 : 88, h = cam == 2 ? 30 : 56; // partial tiles at the right and bottom edges
            // Both beam walks, the GPUs' (stop at the first set cell, eight invocations per tile) and
            // lavapipe's (prove more, one invocation), with none to two rounds of parallel stretch
            // proofs after the walk, and beam tiles of 1x1 to 3x3 raycast tiles (the GPUs' wider
            // cones at high resolutions).
            // Odd scenes walk the GPUs' predicated form, with its lazy climbs as at 4K.
            auto walk = [scene](RenderPolicy& p) { p.predicatedWorldWalk = p.lazyClimbs = scene % 2 == 1; };
            TestRender withBeam, withoutBeam;
            withBeam.policy = [&](RenderPolicy& p) {
                walk(p);
                p.beamProof = BeamProof{cam % 2 == 0 ? 0 : 16, (scene + cam) % 3, scene % 2 == 0 ? 8 : 1};
                p.beamTileScale = 1 + (scene + cam) % 3;
            };
            withoutBeam.policy = walk;
            withoutBeam.beam = false;
            GpuDepth with = renderDepth(context(), volume, camera, w, h, withBeam);
            GpuDepth without = renderDepth(context(), volume, camera, w, h, withoutBeam);
            tally.add(with, without, referenceDepth(volume, camera, w, h), true, "scene " + std::to_string(scene) + " camera " + std::to_string(cam));
        }
    }
    EXPECT_LE(double(tally.bad), 0.0005 * double(tally.pixels)) << tally.bad << " of " << tally.pixels;
    EXPECT_LT(tally.stepsWith, tally.stepsWithout); // the heat map counts the beam's steps too
}

// The surface splat may only move ray starts forward to where a ray can first meet a cell's surface
// box (the bounding box of its surface voxels). Its weak spots are boxes whose projection it rounds
// (lone voxels, thin rods seen edge-on, rays grazing a face), boxes that cross the plane in front of
// the camera (cameras inside the volume, or right next to a surface), cameras inside a solid cell, and
// surface voxels in cells whose neighbour cells are all occupied (a tunnel through a block, seen from
// inside and from in front of its mouth), so the scenes mix those and the cameras span far, near,
// inside, inside solid voxels, in the tunnel, before it and grazing. The splat must give the
// reference's depth; with either walk but the lazy climbs the frame walked from the camera's, bit for
// bit.
TEST_F(GpuTest, SurfaceSplatStartsNeverSkipAVoxel)
{
    std::mt19937 rng(5151);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    StartProofTally tally;
    Palette palette;
    // The splat with the default room for surface boxes, and with room for one listed word's (the
    // rest splatting their cells whole).
    struct SplatCase {
        const char* name;
        size_t boxWords; // 0: the default
    };
    const SplatCase forms[] = {{"tiles", 0}, {"tiles, one word's boxes", 1}};
    // Renderers by image size, splat (0 none, else 1 + its form) and walk form, kept across scenes
    // (each compiles its pipelines once).
    std::map<std::tuple<int, int, int, int>, std::unique_ptr<Renderer>> renderers;
    auto renderer = [&](int w, int h, int splat, int walk) -> Renderer& {
        auto& r = renderers[{w, h, splat, walk}];
        if (!r) {
            RenderPolicy policy = defaultRenderPolicy(context(), w, h);
            policy.surfaceSplat = splat > 0;
            if (splat > 0) policy.splatBoxWords = forms[splat - 1].boxWords;
            policy.tileQueue = false; // lavapipe's queue would run the beam pass beside the splat
            policy.predicatedWorldWalk = walk > 0;
            policy.lazyClimbs = walk == 2;
            r = std::make_unique<Renderer>(context(), w, h, policy);
        }
        return *r;
    };
    // One camera's frame with the splat in each form, each against the frame walked from the camera
    // and the reference.
    auto compare = [&](StartProofTally& into, GpuWorld& world, const VoxelVolume& volume, const Camera& camera, int w, int h, int walk,
                       const std::string& where) {
        RenderSettings s;
        s.width = w;
        s.height = h;
        s.shadows = false;
        s.beam = false;
        Renderer& plain = renderer(w, h, 0, walk);
        plain.render(world, camera, s);
        GpuDepth without{plain.readDepth(), plain.readHeat()};
        std::vector<double> reference = referenceDepth(volume, camera, w, h);
        s.beam = true;
        for (int form = 0; form < int(std::size(forms)); ++form) {
            Renderer& splat = renderer(w, h, 1 + form, walk);
            splat.render(world, camera, s);
            GpuDepth with{splat.readDepth(), splat.readHeat()};
            // Lazy climbs may take the other of two touching cells on rays along voxel faces (see
            // DepthMatchesCpuReferenceOnRandomScenes): that walk answers to the reference alone.
            into.add(with, without, reference, walk != 2, where + ", " + forms[form].name);
        }
    };
    for (int scene = 0; scene < 6; ++scene) {
        glm::ivec3 size(38 + scene * 9, 34 + scene * 7, 42 + scene * 5);
        VoxelVolume volume = scene % 2 == 0 ? randomScene(rng, size) : VoxelVolume(size);
        addLoneVoxelsAndRod(volume, 20 + scene * 15, rng);
        // A solid block for the camera to sit in, wide enough that its middle cells are not surface cells.
        glm::ivec3 block = (size / 3) & ~3;
        for (int z = block.z; z < block.z + 16; ++z)
            for (int y = block.y; y < block.y + 16; ++y)
                for (int x = block.x; x < block.x + 16; ++x) volume.set({x, y, z}, 3);
        // A blind tunnel into it: past the cells next to the camera its rays cross only cells whose
        // neighbours are all occupied, up to the end wall at x = 11.
        for (int x = 0; x < 11; ++x)
            for (int y = 10; y < 12; ++y)
                for (int z = 10; z < 12; ++z) volume.set(block + glm::ivec3(x, y, z), 0);
        GpuWorld world(context(), {volume.size(), 8, false});
        world.upload(volume);
        world.uploadPalette(palette);
        int walk = scene % 4 == 1 ? 2 : scene % 2; // indexed, predicated, predicated with lazy climbs
        for (int cam = 0; cam < 9; ++cam) {
            Camera camera = startProofCamera(std::min(cam, 4), size, rng);
            if (cam == 5) { // inside the solid block, in a cell none of whose neighbours is empty
                camera.position = glm::vec3(block) + glm::vec3(6.3f, 5.9f, 6.1f);
                camera.lookAt = camera.position + glm::vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
            } else if (cam == 6) { // a hair in front of the block's face, looking along it
                camera.position = glm::vec3(block) + glm::vec3(-0.05f, 3.0f, 3.0f);
                camera.lookAt = camera.position + glm::vec3(0.2f, 0.1f, 1.0f);
            } else if (cam == 7) { // in the tunnel, looking down it
                camera.position = glm::vec3(block) + glm::vec3(1.5f, 10.9f, 11.1f);
                camera.lookAt = camera.position + glm::vec3(1.0f, 0.1f * (u(rng) - 0.5), 0.1f * (u(rng) - 0.5));
            } else if (cam == 8) { // in front of the tunnel's mouth, looking in: its walls deep inside
                camera.position = glm::vec3(block) + glm::vec3(-7.0f, 11.0f + 0.4f * (u(rng) - 0.5), 11.0f + 0.4f * (u(rng) - 0.5));
                camera.lookAt = camera.position + glm::vec3(1.0f, 0.02f * (u(rng) - 0.5), 0.02f * (u(rng) - 0.5));
            }
            int w = cam == 2 ? 40 : 88, h = cam == 2 ? 30 : 56; // partial tiles at the right and bottom edges
            compare(tally, world, volume, camera, w, h, walk, "scene " + std::to_string(scene) + " camera " + std::to_string(cam));
        }
    }
    EXPECT_LE(double(tally.bad), 0.0005 * double(tally.pixels)) << tally.bad << " of " << tally.pixels;
    EXPECT_LT(tally.stepsWith * 5, tally.stepsWithout * 4);
    // A solid block wider than an occupancy word around it: the words in its middle hold no surface
    // voxel, so the splat's word list leaves them out, and a camera inside one (in the middle, and where
    // four words meet) must still find the near cells around it; so must one in a blind tunnel that
    // looks across a word boundary, whose walls lie in cells with no empty neighbour cell. (Their rays
    // hit at once or within the tunnel either way, so they stay out of the step counts above.)
    {
        StartProofTally blockTally;
        VoxelVolume volume({64, 64, 64});
        for (int z = 8; z < 56; ++z)
            for (int y = 8; y < 56; ++y)
                for (int x = 8; x < 56; ++x) volume.set({x, y, z}, 2);
        for (int x = 20; x < 45; ++x)
            for (int y = 26; y < 28; ++y)
                for (int z = 26; z < 28; ++z) volume.set({x, y, z}, 0);
        GpuWorld world(context(), {volume.size(), 8, false});
        world.upload(volume);
        world.uploadPalette(palette);
        const glm::vec3 tunnel(29.6f, 27.0f, 27.0f);
        for (glm::vec3 eye : {glm::vec3(24.3f, 23.9f, 24.1f), glm::vec3(32.2f, 31.9f, 24.0f), tunnel}) {
            Camera camera;
            camera.position = eye;
            camera.lookAt = eye + (eye == tunnel ? glm::vec3(1.0f, 0.05f * (u(rng) - 0.5), 0.05f * (u(rng) - 0.5))
                                                 : glm::vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
            compare(blockTally, world, volume, camera, 88, 56, 1, "solid block camera");
        }
    }
    // Faces on word and leaf boundaries: a block [16, 48)^3 and a world solid to its edges, with
    // leaves of 8 and 32. Their surface voxels lie in words whose own leaves are full, so the word
    // list must see the empty layer beyond the word (or the volume's edge) to list them.
    for (int leaf : {8, 32}) {
        for (bool toTheEdges : {false, true}) {
            StartProofTally alignedTally;
            VoxelVolume volume(toTheEdges ? glm::ivec3(48, 64, 48) : glm::ivec3(64, 64, 64));
            glm::ivec3 lo = toTheEdges ? glm::ivec3(0) : glm::ivec3(16), hi = toTheEdges ? volume.size() : glm::ivec3(48);
            for (int z = lo.z; z < hi.z; ++z)
                for (int y = lo.y; y < hi.y; ++y)
                    for (int x = lo.x; x < hi.x; ++x) volume.set({x, y, z}, 2);
            GpuWorld world(context(), {volume.size(), leaf, false});
            world.upload(volume);
            world.uploadPalette(palette);
            glm::vec3 centre = glm::vec3(volume.size()) * 0.5f;
            for (glm::vec3 from : {glm::vec3(-1.0f, 0.3f, 0.2f), glm::vec3(0.2f, 1.0f, -0.3f), glm::vec3(0.4f, -0.3f, 1.0f), glm::vec3(0.6f, 0.5f, -0.7f)}) {
                Camera camera;
                camera.position = centre + glm::normalize(from) * 70.0f;
                camera.lookAt = centre;
                compare(alignedTally, world, volume, camera, 88, 56, 1,
                        std::string(toTheEdges ? "world solid to its edges" : "word-aligned block") + ", leaves of " + std::to_string(leaf));
            }
        }
    }
}

// The tile queue (lavapipe's default) sends the tiles the beam pass proved to see only sky to the sky
// pass instead of the raycast, and without the queue (GPUs) such tiles exit early: the image and depth
// must be those of the frame traced without the beam pass, bit for bit, for beam tiles of 1x1 to 3x3
// raycast tiles, images with partial tiles, shadows and mirror rays.
TEST_F(GpuTest, TileQueueRendersTheSameFrame)
{
    std::mt19937 rng(777);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Palette palette;
    palette.materials[2].reflect = 0.6f;
    uint32_t skyTiles = 0, tracedTiles = 0;
    const int w = 101, h = 67;
    Renderer traced(context(), w, h);
    for (int scale = 1; scale <= 3; ++scale) {
        RenderPolicy policy = defaultRenderPolicy(context(), w, h);
        policy.beamTileScale = scale;
        policy.beamProof = defaultBeamProof(cpuDevicePolicy(context()), scale);
        policy.tileQueue = false;
        Renderer grid(context(), w, h, policy);
        policy.tileQueue = true;
        Renderer queued(context(), w, h, policy);
        for (int scene = 0; scene < 2; ++scene) {
            glm::ivec3 size(40 + scene * 11 + scale * 3, 30 + scene * 7, 46 - scene * 5);
            VoxelVolume volume = randomScene(rng, size);
            GpuWorld world(context(), {volume.size(), 8, false});
            world.upload(volume);
            world.uploadPalette(palette);
            for (int cam = 0; cam < 4; ++cam) {
                Camera camera;
                glm::vec3 centre = glm::vec3(size) * 0.5f;
                camera.position = centre + glm::normalize(glm::vec3(u(rng) - 0.5, u(rng) * 0.5, u(rng) - 0.5)) * float(size.x) * 1.5f;
                camera.lookAt = centre;
                if (cam == 1) camera.lookAt = camera.position + glm::vec3(u(rng) - 0.5, 0.4f, u(rng) - 0.5); // mostly sky
                if (cam == 2) camera.lookAt = camera.position + (camera.position - centre); // away: all sky
                if (cam == 3) { // inside
                    camera.position = glm::vec3(u(rng) * size.x, u(rng) * size.y, u(rng) * size.z);
                    camera.lookAt = camera.position + glm::vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
                }
                camera.fovDeg = float(40.0 + 50.0 * u(rng));
                RenderSettings s;
                s.width = w;
                s.height = h;
                s.shadows = cam % 2 == 0;
                s.reflections = cam == 0 ? 2 : 0;
                grid.render(world, camera, s);
                queued.render(world, camera, s);
                RenderSettings withoutBeam = s;
                withoutBeam.beam = false;
                traced.render(world, camera, withoutBeam);
                std::string where = "scene " + std::to_string(scene) + " scale " + std::to_string(scale) + " camera " + std::to_string(cam);
                std::vector<uint8_t> colour = traced.readColor();
                EXPECT_EQ(grid.readColor(), colour) << where;
                EXPECT_EQ(queued.readColor(), colour) << where;
                std::vector<float> gridDepth = grid.readDepth(), queuedDepth = queued.readDepth(), tracedDepth = traced.readDepth();
                EXPECT_EQ(std::memcmp(gridDepth.data(), tracedDepth.data(), gridDepth.size() * sizeof(float)), 0) << where;
                EXPECT_EQ(std::memcmp(queuedDepth.data(), tracedDepth.data(), gridDepth.size() * sizeof(float)), 0) << where;
                // A sky tile's heat is the beam pass's share alone; traced ones do what the grid does.
                // (Where the beam pass proved a tile empty only for the queue, its rays walk on from
                // its start without it.)
                std::vector<uint32_t> gridHeat = grid.readHeat(), queuedHeat = queued.readHeat();
                size_t heatBad = 0;
                for (size_t i = 0; i < gridHeat.size(); ++i)
                    heatBad += std::isfinite(gridDepth[i]) ? queuedHeat[i] != gridHeat[i] : queuedHeat[i] > gridHeat[i];
                EXPECT_EQ(heatBad, 0u) << where;
                glm::uvec2 counts = queued.readTileQueueCounts();
                EXPECT_EQ(counts.x + counts.y, uint32_t(((w + 7) / 8) * ((h + 7) / 8))) << where;
                EXPECT_EQ(grid.readTileQueueCounts(), glm::uvec2(0u));
                if (cam == 2) {
                    EXPECT_EQ(counts.x, 0u) << where; // nothing of the volume in view
                }
                tracedTiles += counts.x;
                skyTiles += counts.y;
            }
        }
    }
    EXPECT_GT(tracedTiles, 0u);
    EXPECT_GT(skyTiles, tracedTiles / 4); // the sky pass really ran
}

// A renderer outlives the worlds it draws (a game loading level after level): each new world, often at
// the address of the one destroyed before it, gets its own descriptor sets and derived structures
// (more worlds than the renderer keeps sets for, so old ones are dropped on the way).
TEST_F(GpuTest, RendererFollowsWorldsMadeAfterOthersAreGone)
{
    const int w = 40, h = 30;
    Renderer renderer(context(), w, h);
    for (int level = 0; level < 12; ++level) {
        VoxelVolume volume({24 + level, 20, 24});
        for (int z = 6; z < 14 + level % 5; ++z)
            for (int y = 2; y < 9 + level % 4; ++y)
                for (int x = 4 + level; x < 12 + level; ++x) volume.set({x, y, z}, MaterialId(1 + level % 3));
        GpuWorld world(context(), {volume.size(), 8, level % 2 == 1});
        world.upload(volume);
        world.uploadPalette(Palette{});
        Camera camera;
        camera.position = glm::vec3(volume.size()) * glm::vec3(0.5f, 1.4f, -0.6f);
        camera.lookAt = glm::vec3(8 + level, 5, 10);
        RenderSettings s;
        s.width = w;
        s.height = h;
        s.shadows = true;
        renderer.render(world, camera, s);
        if (level % 2 == 1) { // the other image of a double-buffered world: a set of its own
            world.swap();
            renderer.render(world, camera, s);
        }
        std::vector<float> depth = renderer.readDepth();
        EXPECT_LE(depthMismatches(depth, referenceDepth(volume, camera, w, h)), 1u) << "level " << level;
    }
}

// The occupancy and beam pyramids are rebuilt only when the voxels changed: a renderer that keeps
// rendering one world must see every edit, GPU edits and uploads alike, on its next frame.
TEST_F(GpuTest, EditsBetweenFramesShowOnTheNextFrame)
{
    std::mt19937 rng(99);
    glm::ivec3 size(72, 48, 64);
    VoxelVolume volume = randomScene(rng, size);
    GpuWorld world(context(), {size, 8, true});
    world.upload(volume);
    world.uploadPalette(Palette{});
    GpuEditor editor(context(), world);
    const int w = 80, h = 56;
    // The device's start pass and the surface splat (GPUs'), whose list of words with surface cells
    // follows the edits.
    RenderPolicy splatPolicy = defaultRenderPolicy(context(), w, h);
    splatPolicy.surfaceSplat = true;
    Renderer renderer(context(), w, h), splat(context(), w, h, splatPolicy);
    RenderSettings s;
    s.width = w;
    s.height = h;
    Camera camera;
    camera.position = glm::vec3(-30.0f, 70.0f, -40.0f);
    camera.lookAt = glm::vec3(size) * 0.5f;
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int frame = 0; frame < 6; ++frame) {
        std::vector<double> reference = referenceDepth(volume, camera, w, h);
        for (Renderer* r : {&renderer, &splat}) {
            r->render(world, camera, s);
            EXPECT_LE(depthMismatches(r->readDepth(), reference), 2u) << "frame " << frame << (r == &splat ? " splat" : "");
        }
        // Alternately carve what the camera sees and fill free space in front of it.
        glm::vec3 centre(u(rng) * size.x, u(rng) * size.y, u(rng) * size.z);
        EditCommand edit = sphereEdit(frame % 2 ? EditOp::FillSphere : EditOp::CarveSphere, centre, 6.0f + 6.0f * u(rng), 5);
        if (frame == 3) {
            VoxelVolume box = makeBoxVolume({6, 6, 6}, 7);
            editor.uploadRegion({10, 10, 10}, box);
            for (int z = 10; z < 16; ++z)
                for (int y = 10; y < 16; ++y)
                    for (int x = 10; x < 16; ++x) volume.set({x, y, z}, 7);
        } else {
            editor.apply(std::span<const EditCommand>(&edit, 1));
            applyEdit(volume, edit);
        }
    }
}

TEST_F(GpuTest, LeafSizesGiveTheSameImage)
{
    std::mt19937 rng(99);
    VoxelVolume volume = randomScene(rng, {70, 50, 60});
    Camera camera;
    camera.position = glm::vec3(-20, 70, -30);
    camera.lookAt = glm::vec3(35, 20, 30);
    GpuDepth gpu8 = renderDepth(context(), volume, camera, 64, 48);
    std::vector<double> reference(gpu8.depth.begin(), gpu8.depth.end());
    for (int leaf : {1, 2, 4, 16, 32}) {
        TestRender how;
        how.leaf = leaf;
        EXPECT_LE(depthMismatches(renderDepth(context(), volume, camera, 64, 48, how).depth, reference), 2u) << leaf;
    }
}

TEST_F(GpuTest, GpuOctreeBuildEqualsCpuBuild)
{
    std::mt19937 rng(5);
    for (int leaf : {1, 4, 8, 32}) {
        glm::ivec3 size(37 + leaf, 64, 29);
        VoxelVolume volume = randomScene(rng, size);
        CountOctree cpu(size, leaf);
        cpu.build(volume);
        GpuWorld world(context(), {size, leaf, false});
        world.upload(volume);
        EXPECT_EQ(world.downloadCounts(), cpu.counts()) << "leaf " << leaf;
        EXPECT_EQ(cpu.rootCount(), volume.solidCount());
    }
}

} // namespace
} // namespace voxel
