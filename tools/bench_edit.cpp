// `voxel bench` suite "edit": GPU time (timestamps) of the edit pass including the octree update,
// edit throughput with many edits per frame, and one moving-voxel tick against the number of
// moving voxels. Sizes follow options.worldSize (512 for the figures; --quick: small, for lavapipe).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "core/error.h"
#include "core/log.h"
#include "edit/falling_voxels.h"
#include "edit/gpu_editor.h"
#include "gpu/context.h"
#include "world/gpu_world.h"
#include "tools/bench.h"
#include "grid/generators.h"

namespace voxel::tools {
namespace {

double medianOf(std::vector<double> v)
{
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

struct Timed {
    double gpuMs = 0.0;
    EditStats stats;
};

// One edit batch, timed on the GPU from before the dispatch to after it (octree atomics included).
Timed timedApply(gpu::Context& context, GpuEditor& editor, gpu::TimestampQueries& queries, std::span<const EditCommand> edits)
{
    context.submitAndWait([&](VkCommandBuffer cmd) {
        queries.reset(cmd);
        queries.write(cmd, 0, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
        editor.recordApply(cmd, edits);
        queries.write(cmd, 1, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    });
    return {queries.elapsedMs(0, 1), editor.lastStats()};
}

// A point inside the thesis scene's hills, deep enough for a sphere of `radius` to be mostly solid.
glm::vec3 solidSpot(const VoxelVolume& world, float radius)
{
    const glm::ivec3 size = world.size();
    glm::vec3 best(size / 2);
    int bestDepth = -1;
    for (int z = size.z / 8; z < size.z * 7 / 8; z += std::max(1, size.z / 32))
        for (int x = size.x / 8; x < size.x * 7 / 8; x += std::max(1, size.x / 32)) {
            int top = 0;
            for (int y = 0; y < size.y; ++y)
                if (world.at({x, y, z}) != kEmpty) top = y;
            if (top > bestDepth) {
                bestDepth = top;
                best = glm::vec3(x + 0.5f, std::max(radius + 1.0f, float(top) - radius - 2.0f), z + 0.5f);
            }
        }
    return best;
}

void benchCarves(gpu::Context& context, const BenchOptions& options, std::vector<BenchRow>& rows)
{
    const int n = options.worldSize;
    const int reps = options.quick ? 5 : 30;
    VoxelVolume world({n, n, n});
    generateThesisScene(world);
    GpuWorld gpuWorld(context, {world.size(), 8, true});
    gpuWorld.upload(world);
    FallingVoxels falling(context, gpuWorld);
    GpuEditor editor(context, gpuWorld, &falling.pendingMask());
    gpu::TimestampQueries queries(context, 2);

    rows.push_back({"edit", "device bytes per voxel (old+new+octree+moving-voxel lists)",
                    double(gpuWorld.deviceBytes() + falling.deviceBytes()) / double(world.voxelCount()), "B/voxel",
                    concat(n, "^3 world, leaf 8, double buffered")});

    // Carve a sphere of radius 32 in the thesis scene, then put it back (not timed).
    {
        const float radius = std::min(32.0f, float(n) * 0.2f);
        const glm::vec3 centre = solidSpot(world, radius);
        std::vector<double> ms;
        EditStats stats;
        double cpuMs = 0.0;
        for (int r = 0; r < reps + 1; ++r) {
            EditCommand carve = sphereEdit(EditOp::CarveSphere, centre, radius, 0);
            auto t0 = std::chrono::steady_clock::now();
            Timed timed = timedApply(context, editor, queries, std::span<const EditCommand>(&carve, 1));
            cpuMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            if (r > 0) ms.push_back(timed.gpuMs); // the first run warms caches and pipelines
            stats = timed.stats;
            EditCommand refill = sphereEdit(EditOp::FillSphere, centre, radius, 1);
            editor.apply(std::span<const EditCommand>(&refill, 1));
        }
        const double m = medianOf(ms);
        rows.push_back({"edit", concat("carve sphere r=", radius, " (thesis ", n, "^3, octree incl.)"), m, "ms",
                        concat(stats.changedVoxels, " voxels changed, ", stats.bricks, " bricks; ", double(stats.changedVoxels) / (m * 1e-3) / 1e9,
                               " Gvoxels/s; median of ", reps, "; submit+wait wall ", cpuMs / (reps + 1), " ms")});
    }

    // A carve of about a million voxels (radius 62) in a block made solid first.
    {
        const float radius = options.quick ? std::min(62.0f, float(n) * 0.3f) : 62.0f;
        const glm::vec3 centre = glm::vec3(float(n) * 0.5f);
        EditCommand block;
        block.op = EditOp::FillBox;
        block.min = glm::ivec3(glm::floor(centre - radius - 1.0f));
        block.max = glm::ivec3(glm::ceil(centre + radius + 1.0f));
        block.material = 2;
        editor.apply(std::span<const EditCommand>(&block, 1));
        std::vector<double> ms;
        EditStats stats;
        for (int r = 0; r < reps + 1; ++r) {
            EditCommand carve = sphereEdit(EditOp::CarveSphere, centre, radius, 0);
            Timed timed = timedApply(context, editor, queries, std::span<const EditCommand>(&carve, 1));
            if (r > 0) ms.push_back(timed.gpuMs);
            stats = timed.stats;
            EditCommand refill = sphereEdit(EditOp::FillSphere, centre, radius, 2);
            editor.apply(std::span<const EditCommand>(&refill, 1));
        }
        const double m = medianOf(ms);
        rows.push_back({"edit", concat("carve ", stats.changedVoxels, " voxels (sphere r=", radius, ", octree incl.)"), m, "ms",
                        concat(double(stats.changedVoxels) / (m * 1e-3) / 1e9, " Gvoxels/s; ", stats.bricks, " bricks; median of ", reps)});
    }

    // Throughput: many edits per frame. The same set of spheres filled, then carved: every covered
    // voxel changes each batch.
    for (auto [count, radius] : {std::pair<int, float>{options.quick ? 200 : 2000, 8.0f}, std::pair<int, float>{options.quick ? 2000 : 20000, 3.0f}}) {
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        std::vector<EditCommand> fills, carves;
        for (int i = 0; i < count; ++i) {
            // In the air above the hills, so fills and carves both change what they cover.
            glm::vec3 c(u(rng) * n, n * (0.7f + 0.25f * u(rng)), u(rng) * n);
            fills.push_back(sphereEdit(EditOp::FillSphere, c, radius, 3));
            carves.push_back(sphereEdit(EditOp::CarveSphere, c, radius, 0));
        }
        std::vector<double> rates, ms;
        uint64_t changed = 0;
        double cpuPrepMs = 0.0;
        for (int r = 0; r < reps + 1; ++r) {
            for (const auto* batch : {&fills, &carves}) {
                auto t0 = std::chrono::steady_clock::now();
                Timed timed = timedApply(context, editor, queries, *batch);
                cpuPrepMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() - timed.gpuMs;
                if (r == 0) continue;
                ms.push_back(timed.gpuMs);
                rates.push_back(double(timed.stats.changedVoxels) / (timed.gpuMs * 1e-3));
                changed = timed.stats.changedVoxels;
            }
        }
        const double rate = medianOf(rates);
        rows.push_back({"edit", concat("throughput: ", count, " spheres r=", radius, " per batch"), rate / 1e9, "Gvoxels/s",
                        concat(changed, " voxels changed per batch in ", medianOf(ms), " ms GPU; CPU batch prep+submit ~", cpuPrepMs / (2 * (reps + 1)),
                               " ms; median of ", 2 * reps)});
    }
}

// One moving-voxel tick with `moving` loose voxels all in free fall: layers with an empty row
// between them, high above an empty world's floor.
void benchFallingTick(gpu::Context& context, const BenchOptions& options, uint64_t moving, std::vector<BenchRow>& rows)
{
    const int n = options.worldSize;
    const int reps = options.quick ? 5 : 20;
    const int side = int(std::min<uint64_t>(uint64_t(n - 8), uint64_t(std::ceil(std::sqrt(double(moving))))));
    const uint64_t perLayer = uint64_t(side) * uint64_t(side);
    const int layers = int((moving + perLayer - 1) / perLayer);
    if (2 * layers + 8 + reps + 4 > n) {
        rows.push_back({"edit", concat("moving-voxel tick, ", moving, " moving"), 0.0, "ms", concat("skipped: does not fit a ", n, "^3 world")});
        return;
    }
    VoxelVolume world({n, n, n});
    uint64_t placed = 0;
    const int offset = (n - side) / 2;
    for (int l = 0; l < layers && placed < moving; ++l)
        for (int z = 0; z < side && placed < moving; ++z)
            for (int x = 0; x < side && placed < moving; ++x, ++placed) world.set({offset + x, n - 2 - 2 * l, offset + z}, 5);
    for (int z = 0; z < n; ++z)
        for (int x = 0; x < n; ++x) world.set({x, 0, z}, 1);
    Palette palette;
    palette.materials[5].falling = true;
    GpuWorld gpuWorld(context, {world.size(), 8, true});
    gpuWorld.upload(world);
    FallingVoxels falling(context, gpuWorld);
    falling.setFallingMaterials(palette);
    gpu::TimestampQueries queries(context, 2);
    for (int warm = 0; warm < 2; ++warm) falling.tick(); // the first wakes every brick holding sand
    std::vector<double> ms;
    FallingStats stats;
    for (int r = 0; r < reps; ++r) {
        context.submitAndWait([&](VkCommandBuffer cmd) {
            queries.reset(cmd);
            queries.write(cmd, 0, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
            falling.recordTick(cmd);
            queries.write(cmd, 1, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
        });
        ms.push_back(queries.elapsedMs(0, 1));
        stats = falling.lastStats();
    }
    const double m = medianOf(ms);
    rows.push_back({"edit", concat("moving-voxel tick, ", moving, " moving"), m, "ms",
                    concat(stats.movedVoxels, " moved, ", stats.scheduledBricks, " bricks scheduled; ", double(stats.movedVoxels) / (m * 1e-3) / 1e9,
                           " Gmoves/s; ", n, "^3; median of ", reps)});
}

} // namespace

void benchEdit(gpu::Context& context, const BenchOptions& options, std::vector<BenchRow>& rows)
{
    benchCarves(context, options, rows);
    const std::vector<uint64_t> counts = options.quick ? std::vector<uint64_t>{1000, 10000, 100000} : std::vector<uint64_t>{10000, 100000, 1000000};
    for (uint64_t moving : counts) benchFallingTick(context, options, moving, rows);
}

} // namespace voxel::tools
