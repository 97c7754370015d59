// CPU reference traversal.
#include "grid/cpu_raycaster.h"

#include <algorithm>
#include <cmath>
#include <thread>

namespace voxel {

double rayBoxDistance(glm::dvec3 o, glm::dvec3 d, glm::dvec3 lo, glm::dvec3 hi)
{
    double tEnter = 0.0, tExit = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (o[a] < lo[a] || o[a] >= hi[a]) return std::numeric_limits<double>::infinity();
            continue;
        }
        double t0 = (lo[a] - o[a]) / d[a], t1 = (hi[a] - o[a]) / d[a];
        if (t0 > t1) std::swap(t0, t1);
        tEnter = std::max(tEnter, t0);
        tExit = std::min(tExit, t1);
    }
    return tEnter <= tExit ? tEnter : std::numeric_limits<double>::infinity();
}

CpuHit traceCpu(const VoxelVolume& volume, glm::dvec3 o, glm::dvec3 d, double tMax)
{
    CpuHit result;
    const glm::ivec3 size = volume.size();
    // Clip to the volume.
    double tEnter = 0.0, tExit = tMax;
    int entryAxis = -1;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (o[a] < 0.0 || o[a] > double(size[a])) return result;
            continue;
        }
        double t0 = (0.0 - o[a]) / d[a], t1 = (double(size[a]) - o[a]) / d[a];
        if (t0 > t1) std::swap(t0, t1);
        if (t0 > tEnter) {
            tEnter = t0;
            entryAxis = a;
        }
        tExit = std::min(tExit, t1);
    }
    if (tEnter > tExit) return result;

    glm::ivec3 step, voxel;
    glm::dvec3 p = o + d * tEnter;
    for (int a = 0; a < 3; ++a) {
        step[a] = d[a] < 0.0 ? -1 : 1;
        voxel[a] = std::clamp(int(std::floor(p[a])), 0, size[a] - 1);
    }
    if (entryAxis >= 0) voxel[entryAxis] = step[entryAxis] > 0 ? 0 : size[entryAxis] - 1;

    double t = tEnter;
    int axis = entryAxis;
    for (;;) {
        MaterialId m = volume.at(voxel);
        if (m != kEmpty) {
            result.hit = true;
            result.t = t;
            result.voxel = voxel;
            result.material = m;
            if (axis >= 0) {
                result.normal[axis] = -step[axis];
            } else {
                glm::dvec3 a = glm::abs(d);
                int k = a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
                result.normal[k] = d[k] < 0.0 ? 1 : -1;
            }
            return result;
        }
        // Exit distance of this voxel on each axis, from its integer faces (no accumulation).
        double best = std::numeric_limits<double>::infinity();
        int bestAxis = -1;
        for (int a = 0; a < 3; ++a) {
            if (d[a] == 0.0) continue;
            double face = double(voxel[a] + (step[a] > 0 ? 1 : 0));
            double ta = (face - o[a]) / d[a];
            if (ta < best) {
                best = ta;
                bestAxis = a;
            }
        }
        if (bestAxis < 0 || best > tExit) return result;
        t = std::max(t, best);
        axis = bestAxis;
        voxel[axis] += step[axis];
        if (voxel[axis] < 0 || voxel[axis] >= size[axis]) return result;
    }
}

CpuHit traceSceneCpu(const VoxelVolume& world, const std::vector<CpuEntity>& entities, glm::dvec3 o, glm::dvec3 d, int* entity, double tMax)
{
    CpuHit best = traceCpu(world, o, d, tMax);
    int bestEntity = -1;
    for (size_t i = 0; i < entities.size(); ++i) {
        const CpuEntity& e = entities[i];
        glm::dmat3 toLocal = glm::transpose(glm::mat3_cast(glm::normalize(e.rotation)));
        glm::dvec3 localO = toLocal * (o - e.position) + glm::dvec3(e.volume->size()) * 0.5;
        CpuHit hit = traceCpu(*e.volume, localO, toLocal * d, std::min(best.t, tMax));
        if (hit.hit && hit.t < best.t) {
            best = hit;
            bestEntity = int(i);
        }
    }
    if (entity) *entity = bestEntity;
    return best;
}

std::vector<double> referenceDepth(const VoxelVolume& volume, const Camera& camera, int width, int height)
{
    return referenceDepth(volume, {}, camera, width, height);
}

std::vector<double> referenceDepth(const VoxelVolume& world, const std::vector<CpuEntity>& entities, const Camera& camera,
                                   int width, int height)
{
    std::vector<double> depth(size_t(width) * size_t(height));
    CameraBasis basis = cameraBasis(camera);
    glm::dvec3 o(camera.position);
    auto rows = [&](int begin, int end) {
        for (int y = begin; y < end; ++y)
            for (int x = 0; x < width; ++x)
                depth[size_t(y) * size_t(width) + size_t(x)] = traceSceneCpu(world, entities, o, pixelRay(basis, x, y, width, height)).t;
    };
    unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> pool;
    int per = (height + int(threads) - 1) / int(threads);
    for (unsigned i = 0; i < threads; ++i) {
        int b = int(i) * per, e = std::min(height, b + per);
        if (b < e) pool.emplace_back(rows, b, e);
    }
    for (auto& t : pool) t.join();
    return depth;
}

} // namespace voxel
