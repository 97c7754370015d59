// An imported OpenVDB level-set sphere, rendered by the GPU raycaster, against the analytic sphere:
// the silhouettes must agree (IoU >= 0.98), and the depth must match the CPU reference.
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "depth_compare.h"
#include "gpu_test_support.h"
#include "io/vdb_import.h"
#include "grid/cpu_raycaster.h"
#include "world/gpu_world.h"
#include "render/renderer.h"

namespace voxel {
namespace {

using test::GpuTest;

TEST_F(GpuTest, ImportedLevelSetSphereRendersAsTheAnalyticSphere)
{
#ifndef VOXEL_WITH_OPENVDB
    GTEST_SKIP() << "this build has no OpenVDB import (VOXEL_WITH_OPENVDB=OFF)";
#endif
    ASSERT_EQ(std::system("command -v vdb_tool > /dev/null 2>&1"), 0) << "vdb_tool (libopenvdb-tools) is required";
    namespace fs = std::filesystem;
    fs::path file = fs::temp_directory_path() / ("voxel-render-sphere-" + std::to_string(::getpid()) + ".vdb");
    // Radius 1 at voxel size 0.0125: 80 voxels, centred on lattice point 0. (The voxel silhouette
    // overhangs the true sphere by up to half a voxel; at 80 voxels that costs about 1% of IoU.)
    ASSERT_EQ(std::system(("vdb_tool -sphere r=1 voxel=0.0125 width=3 -write " + file.string() + " > /dev/null 2>&1").c_str()), 0);
    VdbImportResult imported = importVdb(file);
    fs::remove(file);
    const double radius = 1.0 / 0.0125;

    // Place the import in a world; lattice point i of the grid is engine voxel i - indexOffset
    // + placement, whose centre is +0.5: that is where the analytic sphere's centre lands.
    glm::ivec3 placement(20, 16, 24);
    VoxelVolume world({200, 192, 208});
    glm::ivec3 size = imported.volume.size();
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x)
                if (imported.volume.at({x, y, z}) != kEmpty) world.set(glm::ivec3(x, y, z) + placement, 1);
    glm::dvec3 centre = glm::dvec3(placement - imported.indexOffset) + 0.5;

    GpuWorld gpuWorld(context(), {world.size(), 8, false});
    gpuWorld.upload(world);
    gpuWorld.uploadPalette(Palette{});
    const int w = 160, h = 160;
    Renderer renderer(context(), w, h);
    Camera camera;
    camera.position = glm::vec3(centre + glm::dvec3(70.0, 120.0, -300.0));
    camera.lookAt = glm::vec3(centre);
    camera.fovDeg = 40.0f;
    RenderSettings s;
    s.width = w;
    s.height = h;
    renderer.render(gpuWorld, camera, s);
    std::vector<float> depth = renderer.readDepth();

    CameraBasis basis = cameraBasis(camera);
    size_t both = 0, either = 0, sphereHits = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            glm::dvec3 d = pixelRay(basis, x, y, w, h);
            glm::dvec3 oc = glm::dvec3(camera.position) - centre;
            double b = glm::dot(oc, d), c = glm::dot(oc, oc) - radius * radius;
            bool analytic = b * b - c >= 0.0 && -b + std::sqrt(std::max(0.0, b * b - c)) >= 0.0;
            bool rendered = !std::isinf(depth[size_t(y) * size_t(w) + size_t(x)]);
            both += analytic && rendered;
            either += analytic || rendered;
            sphereHits += analytic;
        }
    ASSERT_GT(sphereHits, size_t(w * h) / 10);
    double iou = double(both) / double(either);
    RecordProperty("silhouette_iou", std::to_string(iou));
    EXPECT_GE(iou, 0.98) << "silhouette IoU " << iou;

    std::vector<double> reference = referenceDepth(world, camera, w, h);
    EXPECT_LE(test::depthMismatches(depth, reference), size_t(w * h) / 2000);
}

} // namespace
} // namespace voxel
