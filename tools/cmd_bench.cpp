// `voxel bench`: the benchmark suite. GPU figures come from timestamp queries (median over many
// frames); a table for people, --json for machines. Runs on lavapipe and on real GPUs alike; this
// binary needs only the Vulkan loader so it can be carried to a GPU machine.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include "core/ecs.h"
#include "core/error.h"
#include "core/log.h"
#include "gpu/context.h"
#include "io/scene.h"
#include "io/scene_entities.h"
#include "io/scene_world.h"
#include "world/entity_systems.h"
#include "world/gpu_entities.h"
#include "world/gpu_world.h"
#include "render/renderer.h"
#include "tools/bench.h"
#include "tools/commands.h"
#include "grid/generators.h"
#include "grid/shapes.h"

#include <glm/gtc/quaternion.hpp>
#include <cmath>
#include <random>

namespace voxel::tools {
namespace {

const char* kBenchUsage =
    "usage: voxel bench [--json] [--quick] [--only render,entities,edit,import,ecs] [--world N] [--frames N] [--device NAME]\n"
    "                   [--entities N,N,...] [--largest] [--modes MODE,...] [--sizes WxH,...] [--start splat|beam]\n"
    "                   [--camera thesis|ground[:EYE]] [--scene SCENE.json]\n"
    "Runs the benchmark suites and prints a table (or JSON with --json).\n"
    "--quick uses small sizes (for lavapipe and CI smoke runs).\n"
    "--entities picks the entity counts of the entities suite (default 10,100,1000,10000).\n"
    "--largest renders at the largest image size only (3840x2160; 640x360 with --quick).\n"
    "--modes picks the render suite's modes: plain, octree-without-beam, octree, octree+shadows,\n"
    "        octree+shadows+reflections (default all); --sizes its image sizes (e.g. 3840x2160,1920x1088).\n"
    "--start picks where primary rays start in octree modes: the surface splat's bound (splat) or the\n"
    "        beam pass's (beam; default: the device's choice, the splat on GPUs from 1.5 M pixels, the\n"
    "        beam pass on lavapipe).\n"
    "--camera picks the render and entity suites' camera: the thesis scene's (default) or a player's EYE\n"
    "        voxels (default 2, at most 64) above the valley floor, looking level across it.\n"
    "--scene runs the render suite on a scene file instead of the thesis scene: its world (before its\n"
    "        timed edits), entities, camera and sun, at its render size unless --sizes is given; alone,\n"
    "        it runs the render suite only.\n";

// The non-empty items of a comma-separated flag value.
std::vector<std::string> commaSeparated(const std::string& text)
{
    std::vector<std::string> items;
    std::stringstream list(text);
    for (std::string item; std::getline(list, item, ',');)
        if (!item.empty()) items.push_back(item);
    return items;
}

// A list flag's items; given with nothing in it ("--only ,") is an error rather than "all".
std::vector<std::string> listFlag(const Args& args, const std::string& flag)
{
    std::vector<std::string> items = commaSeparated(flagValue(args, flag));
    require(items.empty() == !hasFlag(args, flag), concat(flag, ": expected a comma-separated list, got '", flagValue(args, flag), "'"));
    return items;
}

const char* const kSuites[] = {"render", "entities", "edit", "import", "ecs"};

// The suites each narrowing flag applies to: given while --only runs none of them, it would do nothing.
struct FlagSuites {
    const char* flag;
    std::vector<std::string> suites;
};
const FlagSuites kFlagSuites[] = {{"--modes", {"render"}},
                                  {"--sizes", {"render"}},
                                  {"--entities", {"entities"}},
                                  {"--largest", {"render", "entities"}},
                                  {"--start", {"render", "entities"}},
                                  {"--scene", {"render"}},
                                  {"--camera", {"render", "entities"}},
                                  {"--frames", {"render", "entities"}},
                                  {"--world", {"render", "entities", "edit"}},
                                  {"--device", {"render", "entities", "edit"}}};

std::string joined(const std::vector<std::string>& items, const char* last)
{
    std::string text;
    for (size_t i = 0; i < items.size(); ++i) text += concat(i == 0 ? "" : i + 1 == items.size() ? last : ", ", items[i]);
    return text;
}

double median(std::vector<double> v)
{
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// Renders warm-up frames (the callable returns a frame's GPU milliseconds) for at least 200 ms of
// wall time and until the GPU's speed has settled: after seconds of CPU work (generating the world,
// filling a large entity pool, compiling a pipeline variant) a GPU's clock has dropped, and a few
// frames are too short for it to ramp up again (seen on the GPU machines, whose first rows then ran
// at the idle clock: docs/benchmark-history.md). Settled: the median of the last eight frames
// within 3% of the eight before; at most 3 s.
template <class Frame>
void warmUp(Frame&& frame)
{
    auto start = std::chrono::steady_clock::now();
    std::vector<double> ms;
    auto settled = [&] {
        if (ms.size() < 16) return false;
        double last = median({ms.end() - 8, ms.end()}), before = median({ms.end() - 16, ms.end() - 8});
        return std::abs(last - before) <= 0.03 * before;
    };
    for (;;) {
        ms.push_back(frame());
        auto elapsed = std::chrono::steady_clock::now() - start;
        if (elapsed > std::chrono::seconds(3) || ms.size() >= 2000) break;
        if (ms.size() >= 3 && elapsed >= std::chrono::milliseconds(200) && settled()) break;
    }
}

struct RenderMode {
    const char* name;
    bool octree, shadows;
    int reflections;
    bool beam = true;
};

// A mode's name as --modes spells it (no spaces).
std::string modeFlagName(const RenderMode& mode)
{
    std::string name = mode.name;
    std::replace(name.begin(), name.end(), ' ', '-');
    return name;
}

// The modes of thesis Tables 5.1 and 5.2. "without beam" is the octree mode with the beam pre-pass
// off, for the pre-pass's own share (the other octree rows run it where the renderer judges it pays).
const RenderMode kRenderModes[] = {{"plain", false, false, 0},          {"octree without beam", true, false, 0, false},
                                   {"octree", true, false, 0},          {"octree+shadows", true, true, 0},
                                   {"octree+shadows+reflections", true, true, 1}};

// The camera of every thesis-scene figure in docs/benchmarks.md (above the hills' near corner, not
// scenes/thesis.json's view from the front), scaled to the world size.
Camera thesisCamera(int worldSize)
{
    float s = float(worldSize) / 512.0f;
    Camera c;
    c.position = glm::vec3(470.0f, 360.0f, -90.0f) * s;
    c.lookAt = glm::vec3(256.0f, 170.0f, 256.0f) * s;
    c.fovDeg = 60.0f;
    return c;
}

// A player's camera on the thesis scene's valley floor: `eye` voxels above the ground, in front of the
// mirror pool, looking level across the valley to the hills at the back. The lower half of its image
// is ground close to the camera; below about two voxels the cells under the camera are near cells
// (surface_splat.comp), the case the surface splat's near end exists for.
Camera groundCamera(const VoxelVolume& world, float eye)
{
    const glm::ivec3 size = world.size();
    const int x = size.x / 2, z = int(0.34 * size.z);
    int ground = 0;
    for (int y = size.y - 1; y >= 0 && ground == 0; --y)
        if (world.at({x, y, z}) != kEmpty) ground = y + 1;
    Camera c;
    c.position = glm::vec3(float(x) + 0.5f, float(ground) + eye, float(z) + 0.5f);
    c.lookAt = glm::vec3(c.position.x, c.position.y, float(size.z));
    c.fovDeg = 60.0f;
    return c;
}

// The bench world: the thesis scene at n^3 on the GPU (count-octree leaves of 32^3, the thesis's and
// the scene file's default; the renderer walks the occupancy pyramid), grey with mirror material 3,
// and the camera the options pick.
std::unique_ptr<GpuWorld> thesisWorld(gpu::Context& context, const BenchOptions& options, Camera& camera)
{
    const int n = options.worldSize;
    VoxelVolume world({n, n, n});
    generateThesisScene(world);
    camera = options.groundEye > 0.0f ? groundCamera(world, options.groundEye) : thesisCamera(n);
    logInfo("bench camera at (", camera.position.x, ", ", camera.position.y, ", ", camera.position.z, ") looking at (", camera.lookAt.x,
            ", ", camera.lookAt.y, ", ", camera.lookAt.z, ")");
    Palette palette;
    for (auto& m : palette.materials) m.color = glm::vec3(0.7f);
    palette.materials[3].reflect = 0.8f;
    auto gpuWorld = std::make_unique<GpuWorld>(context, GpuWorldDesc{world.size(), 32, false});
    gpuWorld->upload(world);
    gpuWorld->uploadPalette(palette);
    return gpuWorld;
}

// The renderer's policy for one image size: the device's measured choices, the start bound --start names.
RenderPolicy benchPolicy(gpu::Context& context, const BenchOptions& options, glm::ivec2 size)
{
    RenderPolicy policy = defaultRenderPolicy(context, size.x, size.y);
    if (options.start == BenchOptions::Start::Splat) policy.surfaceSplat = true;
    if (options.start == BenchOptions::Start::Beam) {
        policy.surfaceSplat = false;
        policy.beamPass = true;
    }
    return policy;
}

// What the render suite draws: the thesis scene or a scene file's world, with its entities, camera,
// sun and image sizes, and how its rows name it.
struct RenderSubject {
    std::unique_ptr<GpuWorld> world;
    // A scene file's entities. Members go in reverse order: the registry (whose hooks release pool
    // storage) before the pool, both before the world.
    std::unique_ptr<GpuEntityPool> pool;
    std::unique_ptr<Registry> registry;
    Camera camera;
    glm::vec3 sunDirection{0.45f, 0.8f, 0.3f};
    std::vector<glm::ivec2> sizes;
    std::string worldName; // the memory rows' name of the world: "512^3 world"
    std::string label;     // the render rows' name of the scene: "thesis scene 512^3"
    ~RenderSubject()
    {
        if (registry) registry->clear();
    }
    const GpuEntityPool* entities() const { return pool && pool->entityCount() > 0 ? pool.get() : nullptr; }
};

// The thesis scene at the suite's sizes (thesis Tables 5.1 and 5.2).
void thesisSubject(gpu::Context& context, const BenchOptions& options, RenderSubject& subject)
{
    const int n = options.worldSize;
    subject.world = thesisWorld(context, options, subject.camera);
    subject.sizes = {{720, 416}, {1088, 720}, {1920, 1088}, {3840, 2160}};
    if (options.quick) subject.sizes = {{640, 360}};
    subject.worldName = concat(n, "^3 world");
    subject.label = concat("thesis scene ", n, "^3", options.groundEye > 0.0f ? concat(", ground camera ", options.groundEye, " voxels up") : std::string());
}

// A scene file's world (generator or source file, before its timed edits) with its palette and leaf
// size, its entities, camera and sun, at its render size.
void sceneSubject(gpu::Context& context, const Scene& scene, const std::string& name, RenderSubject& subject)
{
    VoxelVolume volume = buildWorldVolume(scene);
    subject.world = std::make_unique<GpuWorld>(context, GpuWorldDesc{volume.size(), scene.render.leafSize, false});
    subject.world->upload(volume);
    subject.world->uploadPalette(scene.palette());
    subject.pool = std::make_unique<GpuEntityPool>(context);
    subject.registry = std::make_unique<Registry>();
    connectEntityPool(*subject.registry, *subject.pool);
    spawnSceneEntities(scene, *subject.registry);
    syncEntitiesToGpu(*subject.registry, *subject.pool);
    subject.camera = sceneCamera(scene);
    subject.sunDirection = scene.sun.direction;
    subject.sizes = {{scene.render.width, scene.render.height}};
    glm::ivec3 size = volume.size();
    subject.worldName = concat(size.x, "x", size.y, "x", size.z, " world");
    size_t entities = subject.pool->entityCount();
    subject.label = concat("scene ", name, " ", size.x, "x", size.y, "x", size.z, entities > 0 ? concat(", ", entities, " entities") : std::string());
}

void benchRender(gpu::Context& context, const BenchOptions& options, const Scene* scene, int frames, std::vector<BenchRow>& rows)
{
    RenderSubject subject;
    if (scene)
        sceneSubject(context, *scene, std::filesystem::path(options.scene).filename().string(), subject);
    else
        thesisSubject(context, options, subject);
    GpuWorld& gpuWorld = *subject.world;
    const GpuEntityPool* entities = subject.entities();
    const Camera& camera = subject.camera;
    const std::string& label = subject.label;
    const glm::ivec3 worldSize = gpuWorld.size();

    size_t volumeBytes = size_t(worldSize.x) * size_t(worldSize.y) * size_t(worldSize.z);
    rows.push_back({"memory", "octree overhead", 100.0 * double(gpuWorld.octreeCounts().size()) / double(volumeBytes), "%",
                    concat(subject.worldName, ", leaf ", gpuWorld.layout().leafSize(), ", ", gpuWorld.octreeCounts().size(), " bytes of counts")});
    rows.push_back({"memory", "occupancy pyramid overhead", 100.0 * double(gpuWorld.occupancyWords().size()) / double(volumeBytes), "%",
                    concat(subject.worldName, ", ", gpuWorld.occupancyWords().size(), " bytes of 64-bit masks")});
    GpuWorld doubled(context, {worldSize, gpuWorld.layout().leafSize(), true});
    rows.push_back({"memory", "device bytes per voxel", double(doubled.deviceBytes()) / double(volumeBytes), "B/voxel",
                    concat(subject.worldName, ": old + new volumes, count octree, occupancy pyramid")});

    std::vector<glm::ivec2> sizes = subject.sizes;
    if (options.onlyLargest) sizes = {sizes.back()};
    if (!options.renderSizes.empty()) {
        sizes.clear();
        for (auto [w, h] : options.renderSizes) sizes.push_back({w, h});
    }
    for (glm::ivec2 size : sizes) {
        Renderer renderer(context, size.x, size.y, benchPolicy(context, options, size));
        double plainMs = 0.0;
        for (const RenderMode& mode : kRenderModes) {
            if (!options.renderModes.empty() &&
                std::find(options.renderModes.begin(), options.renderModes.end(), modeFlagName(mode)) == options.renderModes.end())
                continue;
            RenderSettings s;
            s.width = size.x;
            s.height = size.y;
            s.useOctree = mode.octree;
            s.shadows = mode.shadows;
            s.reflections = mode.reflections;
            s.beam = mode.beam;
            s.sunDirection = subject.sunDirection;
            warmUp([&] { return renderer.render(gpuWorld, entities, camera, s).raycastMs; });
            if (std::string stats = renderer.lastRaycastStatistics(); !stats.empty() && size == sizes.front())
                logInfo("raycast shader, ", mode.name, ": ", stats);
            std::vector<double> ms, beamMs;
            for (int f = 0; f < frames; ++f) {
                FrameTimings timings = renderer.render(gpuWorld, entities, camera, s);
                ms.push_back(timings.raycastMs);
                beamMs.push_back(timings.beamMs);
            }
            double m = median(ms);
            if (!mode.octree) plainMs = m;
            std::vector<uint32_t> heat = renderer.readHeat();
            double iterations = 0.0;
            for (uint32_t h : heat) iterations += h;
            iterations /= double(std::max<size_t>(1, heat.size()));
            double rays = double(size.x) * double(size.y) / (m * 1e-3);
            std::string name = concat(mode.name, " ", size.x, "x", size.y);
            glm::uvec2 queue = renderer.readTileQueueCounts();
            rows.push_back({"render", name, m, "ms",
                            concat(rays / 1e9, " G primary rays/s; ", 1000.0 / m, " fps; ", iterations, " iterations/pixel; ",
                                   median(beamMs) > 0.0 ? concat("start passes ", median(beamMs), " ms; ") : std::string(),
                                   queue.x + queue.y > 0 ? concat("tile queue ", queue.x, " traced, ", queue.y, " sky; ") : std::string(), label,
                                   "; median of ", frames, mode.octree && plainMs > 0 ? concat("; ", plainMs / m, "x plain").c_str() : "")});
        }
        if (size == sizes.front()) {
            size_t bytes = renderer.worldStructureBytes(gpuWorld);
            rows.push_back({"memory", "renderer structures overhead", 100.0 * double(bytes) / double(volumeBytes), "%",
                            concat(subject.worldName, ", ", bytes, " bytes: beam pyramid, sun height map (", renderer.policy().sunMapTexel,
                                   "-voxel texels), build scratch, surface splat word list")});
        }
        if (size != sizes.back()) continue;
        // What a frame after an edit pays on top: the structures derived from the voxels and counts
        // (occupancy pyramid, then the beam pyramid and the sun height map from it) are rebuilt once.
        RenderSettings s;
        s.width = size.x;
        s.height = size.y;
        s.sunDirection = subject.sunDirection;
        std::vector<double> rebuild;
        for (int f = 0; f < frames; ++f) {
            gpuWorld.markVoxelsChanged();
            rebuild.push_back(renderer.render(gpuWorld, entities, camera, s).rebuildMs);
        }
        rows.push_back({"render", "rebuild after an edit", median(rebuild), "ms",
                        concat("occupancy pyramid from the voxels, beam pyramid from it, sun height map; ", label, "; median of ", frames)});
    }
}

// 512^3 thesis world plus N rotated entities scattered over the hills, shadows on. The fixed-coverage
// series keeps the entities' total screen area roughly constant (edge ~ 1/sqrt(count)) while their
// number grows, to show the cost of the BVH itself.
void benchEntities(gpu::Context& context, const BenchOptions& options, int frames, std::vector<BenchRow>& rows)
{
    int n = options.worldSize;
    Camera camera;
    std::unique_ptr<GpuWorld> world = thesisWorld(context, options, camera);
    GpuWorld& gpuWorld = *world;
    std::vector<glm::ivec2> sizes = {{1920, 1080}, {3840, 2160}};
    std::vector<int> counts = {10, 100, 1000, 10000};
    if (options.quick) {
        sizes = {{640, 360}};
        counts = {10, 100};
    }
    if (!options.entityCounts.empty()) counts = options.entityCounts;
    if (options.onlyLargest) sizes = {sizes.back()};
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (int series = 0; series < 2; ++series)
    for (int count : counts) {
        bool fixedCoverage = series == 1;
        GpuEntityPool pool(context, {512u << 20, 16u << 20, uint32_t(count) + 16, 8});
        for (int i = 0; i < count; ++i) {
            int edge = 16 << (i % 3); // 16, 32, 64
            if (count >= 1000) edge = 32;
            // Fixed coverage: count * edge^2 constant (100 entities of 32^3).
            if (fixedCoverage) edge = std::max(4, int(32.0 * std::sqrt(100.0 / count)));
            if (options.quick) edge = fixedCoverage ? std::max(2, int(8.0 * std::sqrt(10.0 / count))) : 8;
            VoxelVolume v = (i % 2) ? makeSphereVolume(edge * 0.5f, MaterialId(2 + i % 4)) : makeBoxVolume({edge, edge / 2, edge}, MaterialId(2 + i % 4));
            auto h = pool.add(v);
            glm::vec3 p(u(rng) * float(n), float(n) * (0.35f + 0.3f * u(rng)), u(rng) * float(n));
            pool.setTransform(h, p, glm::normalize(glm::quat(g(rng), g(rng), g(rng), g(rng))));
        }
        pool.commit();
        for (glm::ivec2 size : sizes) {
            Renderer renderer(context, size.x, size.y, benchPolicy(context, options, size));
            for (int reflections : {0, 1}) {
                RenderSettings s;
                s.width = size.x;
                s.height = size.y;
                s.reflections = reflections;
                s.sunDirection = glm::vec3(0.45f, 0.8f, 0.3f);
                warmUp([&] { return renderer.render(gpuWorld, &pool, camera, s).raycastMs; });
                if (std::string stats = renderer.lastRaycastStatistics(); !stats.empty() && size == sizes.front() && !fixedCoverage)
                    logInfo("raycast shader, ", count, " entities, ", reflections ? "shadows+reflection" : "shadows", ": ", stats);
                std::vector<double> ms, sunGridMs, beamMs, mainMs, mirrorMs;
                bool deferred = false;
                for (int f = 0; f < frames; ++f) {
                    FrameTimings timings = renderer.render(gpuWorld, &pool, camera, s);
                    deferred = timings.deferredMirrors;
                    ms.push_back(timings.raycastMs);
                    sunGridMs.push_back(timings.sunGridMs);
                    beamMs.push_back(timings.beamMs);
                    mainMs.push_back(timings.mainPassMs);
                    mirrorMs.push_back(timings.mirrorPassMs);
                }
                double m = median(ms);
                // The beam pass also collects the tiles' entity lists.
                std::string passes = concat("; sun grid ", median(sunGridMs), " ms, beam pass ", median(beamMs), " ms");
                if (deferred) passes += concat(", main pass ", median(mainMs), ", mirror pass ", median(mirrorMs), " ms");
                if (fixedCoverage && reflections) continue;
                rows.push_back({"entities", concat(count, " entities ", fixedCoverage ? "fixed coverage " : "", reflections ? "shadows+reflection " : "shadows ", size.x, "x", size.y), m, "ms",
                                concat(fixedCoverage ? "edge ~ 1/sqrt(count)" : count >= 1000 ? "32^3" : "16^3..64^3", " rotated entities, thesis world ", n, "^3; ",
                                       double(size.x) * size.y / (m * 1e-3) / 1e9, " G primary rays/s", passes)});
            }
        }
    }
}

void printTable(const std::vector<BenchRow>& rows, const std::string& device)
{
    std::printf("device: %s\n", device.c_str());
    std::printf("%-8s  %-44s  %12s  %-9s  %s\n", "suite", "benchmark", "value", "unit", "detail");
    for (const auto& r : rows) std::printf("%-8s  %-44s  %12.4f  %-9s  %s\n", r.suite.c_str(), r.name.c_str(), r.value, r.unit.c_str(), r.detail.c_str());
}

std::string jsonEscape(const std::string& s)
{
    std::string out;
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        if (static_cast<unsigned char>(c) < 0x20) continue;
        out += c;
    }
    return out;
}

void printJson(const std::vector<BenchRow>& rows, const std::string& device)
{
    std::printf("{\"device\": \"%s\", \"results\": [\n", jsonEscape(device).c_str());
    for (size_t i = 0; i < rows.size(); ++i) {
        const auto& r = rows[i];
        std::printf("  {\"suite\": \"%s\", \"name\": \"%s\", \"value\": %.6g, \"unit\": \"%s\", \"detail\": \"%s\"}%s\n", jsonEscape(r.suite).c_str(),
                    jsonEscape(r.name).c_str(), r.value, jsonEscape(r.unit).c_str(), jsonEscape(r.detail).c_str(), i + 1 < rows.size() ? "," : "");
    }
    std::printf("]}\n");
}

} // namespace

int runBench(const Args& args)
{
    if (hasFlag(args, "--help")) {
        std::fputs(kBenchUsage, stdout);
        return 0;
    }
    checkArgs(args, {"--help", "--json", "--quick", "--largest"},
              {"--only", "--world", "--frames", "--device", "--entities", "--modes", "--sizes", "--start", "--camera", "--scene"});
    BenchOptions options;
    options.quick = hasFlag(args, "--quick");
    options.worldSize = flagInt(args, "--world", options.quick ? 128 : 512);
    require(options.worldSize >= 16 && options.worldSize <= 2048, "--world: must be in 16..2048");
    int frames = flagInt(args, "--frames", options.quick ? 5 : 50);
    require(frames >= 1 && frames <= 100000, "--frames: must be in 1..100000");
    options.only = listFlag(args, "--only");
    const std::vector<std::string> suites(std::begin(kSuites), std::end(kSuites));
    for (const std::string& suite : options.only)
        require(std::find(suites.begin(), suites.end(), suite) != suites.end(),
                concat("--only: unknown suite '", suite, "' (the suites are ", joined(suites, " and "), ")"));
    for (const std::string& item : listFlag(args, "--entities")) {
        std::optional<long> count = parseInteger(item);
        require(count && *count >= 1 && *count <= 100000, concat("--entities: '", item, "' is not a count in 1..100000"));
        options.entityCounts.push_back(int(*count));
    }
    options.onlyLargest = hasFlag(args, "--largest");
    for (const std::string& mode : listFlag(args, "--modes")) {
        bool known = std::any_of(std::begin(kRenderModes), std::end(kRenderModes), [&](const RenderMode& m) { return modeFlagName(m) == mode; });
        if (!known) {
            std::string names;
            for (const RenderMode& m : kRenderModes) names += (names.empty() ? "" : ", ") + modeFlagName(m);
            throw Error(concat("--modes: '", mode, "' is not one of ", names));
        }
        options.renderModes.push_back(mode);
    }
    for (const std::string& size : listFlag(args, "--sizes")) {
        int w = 0, h = 0;
        char x = 0, extra = 0;
        bool parsed = std::sscanf(size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) == 3 && x == 'x';
        require(parsed && w >= 8 && h >= 8 && w <= 16384 && h <= 16384, concat("--sizes: '", size, "' is not WIDTHxHEIGHT with both in 8..16384"));
        options.renderSizes.push_back({w, h});
    }
    if (std::string start = flagValue(args, "--start"); !start.empty()) {
        require(start == "splat" || start == "beam", concat("--start: '", start, "' is not splat or beam"));
        options.start = start == "splat" ? BenchOptions::Start::Splat : BenchOptions::Start::Beam;
    }
    if (std::string camera = flagValue(args, "--camera"); !camera.empty() && camera != "thesis") {
        double eye = camera == "ground" ? 2.0 : camera.rfind("ground:", 0) == 0 ? parseNumber(camera.substr(7)).value_or(0.0) : 0.0;
        require(eye > 0.0 && eye <= 64.0, concat("--camera: '", camera, "' is not thesis, ground or ground:EYE with EYE in (0, 64]"));
        options.groundEye = float(eye);
    }
    // The scene file is read before any work, so a bad one is the only message. Alone, --scene runs the
    // render suite only.
    std::optional<Scene> scene;
    if (hasFlag(args, "--scene")) {
        options.scene = flagValue(args, "--scene");
        require(!options.scene.empty(), "--scene: expected a scene file");
        try {
            scene = loadScene(options.scene);
        } catch (const Error& e) {
            throw Error(concat("--scene: ", e.what()));
        }
        if (!hasFlag(args, "--only")) options.only = {"render"};
    }
    auto wanted = [&](const std::string& suite) { return options.only.empty() || std::find(options.only.begin(), options.only.end(), suite) != options.only.end(); };
    for (const FlagSuites& entry : kFlagSuites)
        if (hasFlag(args, entry.flag))
            require(std::any_of(entry.suites.begin(), entry.suites.end(), wanted),
                    concat(entry.flag, ": used by the ", joined(entry.suites, " and "), entry.suites.size() == 1 ? " suite" : " suites",
                           " only, which --only leaves out"));
    // With a scene the render suite takes its world and camera from the file.
    if (scene) {
        require(!hasFlag(args, "--camera") || wanted("entities"), "--camera: the scene file sets the render suite's camera");
        require(!hasFlag(args, "--world") || wanted("entities") || wanted("edit"), "--world: the scene file sets the render suite's world");
    }

    std::vector<BenchRow> rows;
    std::string device = "cpu";
    // One Vulkan context for all GPU suites, made only if one of them runs.
    std::unique_ptr<gpu::Context> context;
    auto gpuContext = [&]() -> gpu::Context& {
        if (!context) {
            gpu::ContextDesc desc;
            desc.device = flagValue(args, "--device");
            context = std::make_unique<gpu::Context>(desc);
            device = context->deviceName();
        }
        return *context;
    };
    if (wanted("render")) benchRender(gpuContext(), options, scene ? &*scene : nullptr, frames, rows);
    if (wanted("entities")) benchEntities(gpuContext(), options, frames, rows);
    if (wanted("edit")) benchEdit(gpuContext(), options, rows);
    if (wanted("import")) benchImport(options, rows);
    if (wanted("ecs")) benchEcs(options, rows);
    if (hasFlag(args, "--json")) printJson(rows, device);
    else printTable(rows, device);
    return 0;
}

} // namespace voxel::tools
