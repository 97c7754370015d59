// `voxel bench`: the benchmark suite. GPU figures come from timestamp queries (median over many
// frames); a table for people, --json for machines. Runs on lavapipe and on real GPUs alike; this
// binary needs only the Vulkan loader so it can be carried to a GPU machine.
#include <algorithm>
#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "gpu/context.h"
#include "render/gpu_world.h"
#include "render/renderer.h"
#include "tools/bench.h"
#include "tools/commands.h"
#include "voxel/generators.h"

namespace voxel::tools {
namespace {

const char* kBenchUsage =
    "usage: voxel bench [--json] [--quick] [--only render,edit,import,ecs] [--world N] [--frames N] [--device NAME]\n"
    "Runs the benchmark suites and prints a table (or JSON with --json).\n"
    "--quick uses small sizes (for lavapipe and CI smoke runs).\n";

double median(std::vector<double> v)
{
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

struct RenderMode {
    const char* name;
    bool octree, shadows;
    int reflections;
};

// The thesis scene camera (scenes/thesis.json), scaled to the world size.
Camera thesisCamera(int worldSize)
{
    float s = float(worldSize) / 512.0f;
    Camera c;
    c.position = glm::vec3(470.0f, 360.0f, -90.0f) * s;
    c.lookAt = glm::vec3(256.0f, 170.0f, 256.0f) * s;
    c.fovDeg = 60.0f;
    return c;
}

void benchRender(gpu::Context& context, const BenchOptions& options, int frames, std::vector<BenchRow>& rows)
{
    int n = options.worldSize;
    VoxelVolume world({n, n, n});
    generateThesisScene(world);
    Palette palette;
    for (auto& m : palette.materials) m.color = glm::vec3(0.7f);
    palette.materials[3].reflect = 0.8f;
    GpuWorld gpuWorld(context, {world.size(), 8, false});
    gpuWorld.upload(world);
    gpuWorld.uploadPalette(palette);

    size_t volumeBytes = world.voxelCount();
    rows.push_back({"memory", "octree overhead", 100.0 * double(gpuWorld.octreeCounts().size()) / double(volumeBytes), "%",
                    concat(n, "^3 world, leaf 8, ", gpuWorld.octreeCounts().size(), " bytes of counts")});
    GpuWorld doubled(context, {world.size(), 8, true});
    rows.push_back({"memory", "device bytes per voxel (old+new+octree)", double(doubled.deviceBytes()) / double(volumeBytes), "B/voxel",
                    concat(n, "^3 world")});

    const RenderMode modes[] = {{"plain", false, false, 0}, {"octree", true, false, 0}, {"octree+shadows", true, true, 0},
                                {"octree+shadows+reflections", true, true, 1}};
    std::vector<glm::ivec2> sizes = {{720, 416}, {1088, 720}, {1920, 1088}, {3840, 2160}};
    if (options.quick) sizes = {{640, 360}};
    Camera camera = thesisCamera(n);
    for (glm::ivec2 size : sizes) {
        Renderer renderer(context, size.x, size.y);
        double plainMs = 0.0;
        for (const RenderMode& mode : modes) {
            RenderSettings s;
            s.width = size.x;
            s.height = size.y;
            s.useOctree = mode.octree;
            s.shadows = mode.shadows;
            s.reflections = mode.reflections;
            s.sunDirection = glm::vec3(0.45f, 0.8f, 0.3f);
            renderer.render(gpuWorld, camera, s); // warm-up
            std::vector<double> ms;
            for (int f = 0; f < frames; ++f) ms.push_back(renderer.render(gpuWorld, camera, s).raycastMs);
            double m = median(ms);
            if (!mode.octree) plainMs = m;
            double rays = double(size.x) * double(size.y) / (m * 1e-3);
            std::string name = concat(mode.name, " ", size.x, "x", size.y);
            rows.push_back({"render", name, m, "ms",
                            concat(rays / 1e9, " G primary rays/s; ", 1000.0 / m, " fps; thesis scene ", n, "^3; median of ", frames,
                                   mode.octree && plainMs > 0 ? concat("; ", plainMs / m, "x plain").c_str() : "")});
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
    checkArgs(args, {"--help", "--json", "--quick"}, {"--only", "--world", "--frames", "--device"});
    BenchOptions options;
    options.quick = hasFlag(args, "--quick");
    options.worldSize = flagInt(args, "--world", options.quick ? 128 : 512);
    require(options.worldSize >= 16 && options.worldSize <= 2048, "--world: must be in 16..2048");
    int frames = flagInt(args, "--frames", options.quick ? 5 : 50);
    require(frames >= 1 && frames <= 100000, "--frames: must be in 1..100000");
    std::string only = flagValue(args, "--only");
    std::stringstream list(only);
    for (std::string item; std::getline(list, item, ',');)
        if (!item.empty()) options.only.push_back(item);
    auto wanted = [&](const char* suite) { return options.only.empty() || std::find(options.only.begin(), options.only.end(), suite) != options.only.end(); };

    std::vector<BenchRow> rows;
    std::string device = "cpu";
    if (wanted("render")) {
        gpu::ContextDesc desc;
        desc.device = flagValue(args, "--device");
        gpu::Context context(desc);
        device = context.deviceName();
        benchRender(context, options, frames, rows);
    }
    if (wanted("import")) benchImport(options, rows);
    if (wanted("ecs")) benchEcs(options, rows);
    if (hasFlag(args, "--json")) printJson(rows, device);
    else printTable(rows, device);
    return 0;
}

} // namespace voxel::tools
