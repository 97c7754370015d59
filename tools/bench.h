// Benchmark rows shared by the parts of `voxel bench`: each suite appends rows; the command prints
// them as a table for people or as JSON for machines.
#pragma once
#include <string>
#include <vector>

namespace voxel::gpu {
class Context;
}

namespace voxel::tools {

struct BenchRow {
    std::string suite;     // "render", "edit", "import", "ecs", ...
    std::string name;      // e.g. "octree+shadows 1920x1088"
    double value = 0.0;    // the headline figure
    std::string unit;      // "ms", "Grays/s", "Mvoxels/s", ...
    std::string detail;    // free text: resolution, scene, counts
};

struct BenchOptions {
    bool quick = false;            // small sizes (lavapipe / CI smoke runs)
    std::vector<std::string> only; // suite names to run; empty = all
    int worldSize = 512;
    std::vector<int> entityCounts; // the entities suite's counts; empty = 10, 100, 1,000, 10,000
    bool onlyLargest = false;      // render at the largest image size only (3840x2160; 640x360 with quick)
    std::vector<std::string> renderModes; // the render suite's modes by name; empty = all
    std::vector<std::pair<int, int>> renderSizes; // the render suite's image sizes; empty = the suite's own
    float groundEye = 0.0f; // > 0: the render and entity suites' camera is a player's this many voxels above the valley floor, not the thesis scene's
    // Where primary rays start in the render and entity suites: the device's choice, the surface
    // splat's bound or the beam pass's (--start; RenderPolicy's surfaceSplat and beamPass).
    enum class Start { Device, Splat, Beam } start = Start::Device;
    std::string scene; // --scene: the render suite draws this scene file instead of the thesis scene
};

// Suites implemented in their own files.
void benchImport(const BenchOptions& options, std::vector<BenchRow>& rows); // tools/bench_import.cpp
void benchEcs(const BenchOptions& options, std::vector<BenchRow>& rows);    // tools/bench_ecs.cpp
void benchEdit(gpu::Context& context, const BenchOptions& options, std::vector<BenchRow>& rows); // tools/bench_edit.cpp

} // namespace voxel::tools
