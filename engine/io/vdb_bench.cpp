// `voxel bench` import figures: our grid-to-volume conversion against OpenVDB's tools::copyToDense on
// the same in-memory level set sphere, each on one and on two threads, plus a whole-file import
// (read, check, decode, convert) of the same sphere written as a .vdb file.
#include <algorithm>
#include <chrono>
#include <limits>
#include <thread>

#include <unistd.h>

#include <openvdb/io/File.h>
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <tbb/task_arena.h>

#include "core/log.h"
#include "io/vdb_internal.h"

namespace voxel {
namespace {

template <typename F>
double bestSeconds(int repeats, F&& f)
{
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < repeats; ++i) {
        const auto start = std::chrono::steady_clock::now();
        f();
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return best;
}

} // namespace

std::vector<VdbBenchFigure> benchVdbImport(bool quick)
{
    vdb::initializeOpenVdb();
    const float radius = quick ? 60.0f : 250.0f;
    const int repeats = quick ? 2 : 3;
    const openvdb::FloatGrid::Ptr sphere =
        openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(radius, openvdb::Vec3f(0.0f), 1.0f, 3.0f);
    sphere->setName("sphere");
    const openvdb::CoordBBox box = sphere->evalActiveVoxelBoundingBox();
    const double voxels = double(box.volume());
    const std::string shape = concat(box.dim().x(), "x", box.dim().y(), "x", box.dim().z(), " box of a level set sphere r=",
                                     radius, " (", sphere->activeVoxelCount(), " active voxels)");

    std::vector<VdbBenchFigure> figures;
    for (int threads : {1, 2}) {
        VdbImportOptions options;
        options.threads = threads;
        uint64_t solid = 0;
        const double ours = bestSeconds(repeats, [&] { solid = vdb::convertGrid(*sphere, options, "bench sphere").solidVoxels; });
        const double dense = bestSeconds(repeats, [&] {
            tbb::task_arena arena(threads);
            arena.execute([&] {
                openvdb::tools::Dense<float> values(box);
                openvdb::tools::copyToDense(*sphere, values);
            });
        });
        const std::string on = concat(threads, threads == 1 ? " thread" : " threads");
        figures.push_back({concat("vdb import, ", on), voxels / ours / 1e6, "Mvoxels/s",
                           concat(shape, ", ", solid, " solid; ", ours * 1e3, " ms")});
        figures.push_back({concat("openvdb copyToDense, ", on), voxels / dense / 1e6, "Mvoxels/s",
                           concat("same grid and box, float values; ", dense * 1e3, " ms")});
        figures.push_back({concat("vdb import / copyToDense, ", on), dense / ours, "x", "throughput ratio, higher is better"});
    }

    // The user-facing figure: a .vdb file on disk to a volume.
    const std::filesystem::path file =
        std::filesystem::temp_directory_path() / concat("voxel-bench-sphere-", ::getpid(), ".vdb");
    openvdb::io::File(file.string()).write({sphere});
    const auto fileBytes = std::filesystem::file_size(file);
    const int threads = int(std::max(1u, std::thread::hardware_concurrency()));
    try {
        VdbImportOptions options;
        options.threads = threads;
        const double seconds = bestSeconds(repeats, [&] { importVdb(file, options); });
        figures.push_back({concat("vdb file import, ", threads, " threads"), seconds * 1e3, "ms",
                           concat(shape, ", ", fileBytes, "-byte blosc file, read to cropped volume")});
    } catch (...) {
        std::filesystem::remove(file);
        throw;
    }
    std::filesystem::remove(file);
    return figures;
}

} // namespace voxel
