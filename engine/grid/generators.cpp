// Procedural world generators. Shapes are defined in coordinates normalised to the volume size so
// a 32^3 and a 1024^3 world look alike; heavy per-voxel filling is split over threads by z slabs.
#include "grid/generators.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/log.h"
#include "grid/edit_command.h"

namespace voxel {
namespace {

uint32_t hash32(uint32_t x)
{
    // Murmur3 finaliser: cheap, well mixed, and identical on every platform.
    x ^= x >> 16;
    x *= 0x85EBCA6Bu;
    x ^= x >> 13;
    x *= 0xC2B2AE35u;
    x ^= x >> 16;
    return x;
}

// Lattice value in [0, 1] for integer point (ix, iz) of one octave.
double latticeValue(int ix, int iz, uint32_t seed, uint32_t octave)
{
    uint32_t h = hash32(seed * 0x9E3779B1u + octave * 0x7F4A7C15u);
    h = hash32(h ^ (uint32_t(ix) * 0x27D4EB2Fu));
    h = hash32(h ^ (uint32_t(iz) * 0x165667B1u));
    return double(h >> 8) / double((1u << 24) - 1);
}

double smooth(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

// Fractal value noise in [0, 1] (a convex blend of lattice values, so never outside).
double valueNoise(double u, double w, uint32_t seed, int octaves)
{
    double sum = 0.0, weightSum = 0.0, weight = 1.0, frequency = 1.0;
    for (int octave = 0; octave < octaves; ++octave) {
        const double fu = u * frequency, fw = w * frequency;
        const double cu = std::floor(fu), cw = std::floor(fw);
        const int iu = int(cu), iw = int(cw);
        const double tu = smooth(fu - cu), tw = smooth(fw - cw);
        const uint32_t o = uint32_t(octave);
        const double v00 = latticeValue(iu, iw, seed, o), v10 = latticeValue(iu + 1, iw, seed, o);
        const double v01 = latticeValue(iu, iw + 1, seed, o), v11 = latticeValue(iu + 1, iw + 1, seed, o);
        const double v0 = v00 + (v10 - v00) * tu, v1 = v01 + (v11 - v01) * tu;
        sum += weight * (v0 + (v1 - v0) * tw);
        weightSum += weight;
        weight *= 0.5;
        frequency *= 2.0;
    }
    return sum / weightSum;
}

int workerCount(int slabs)
{
    const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
    return std::clamp(int(hardware), 1, std::min(8, std::max(1, slabs)));
}

// Runs body(zBegin, zEnd) over [0, depth) split into one contiguous z range per worker.
template <typename Body>
void forEachZSlab(int depth, const Body& body)
{
    const int workers = workerCount(depth);
    if (workers == 1) {
        body(0, depth);
        return;
    }
    std::vector<std::thread> threads;
    threads.reserve(size_t(workers));
    for (int w = 0; w < workers; ++w) {
        const int begin = int(int64_t(depth) * w / workers), end = int(int64_t(depth) * (w + 1) / workers);
        threads.emplace_back([&body, begin, end] { body(begin, end); });
    }
    for (std::thread& thread : threads) thread.join();
}

// Writes the whole volume from a height field: voxel (x,y,z) = y < heights[x + sx*z] ? ground : empty.
// Rows wholly below or above every column of their z slice are block fills; only the band between
// the slice's lowest and highest column is decided voxel by voxel.
void fillFromHeights(VoxelVolume& volume, const std::vector<int>& heights, MaterialId ground)
{
    const glm::ivec3 size = volume.size();
    MaterialId* voxels = volume.data().data();
    forEachZSlab(size.z, [&](int zBegin, int zEnd) {
        for (int z = zBegin; z < zEnd; ++z) {
            const int* columnHeights = heights.data() + size_t(size.x) * size_t(z);
            const auto [lowest, highest] = std::minmax_element(columnHeights, columnHeights + size.x);
            MaterialId* slice = voxels + volume.index({0, 0, z});
            const size_t rowBytes = size_t(size.x);
            std::fill(slice, slice + rowBytes * size_t(*lowest), ground);
            for (int y = *lowest; y < *highest; ++y) {
                MaterialId* row = slice + rowBytes * size_t(y);
                for (int x = 0; x < size.x; ++x) row[x] = y < columnHeights[x] ? ground : kEmpty;
            }
            std::fill(slice + rowBytes * size_t(*highest), slice + rowBytes * size_t(size.y), kEmpty);
        }
    });
}

// Normalised horizontal coordinates of column (x,z): the larger of the two edges spans [0,1], so
// hills stay round in non-square worlds.
struct ColumnCoords {
    double scale;
    double u(int x) const { return (double(x) + 0.5) * scale; }
    double w(int z) const { return (double(z) + 0.5) * scale; }
};

ColumnCoords columnCoords(glm::ivec3 size) { return {1.0 / double(std::max(size.x, size.z))}; }

// Maps a field of raw values linearly onto voxel heights [low * sy, high * sy].
std::vector<int> heightsFromField(const std::vector<double>& field, int sizeY, double low, double high)
{
    const auto [minIt, maxIt] = std::minmax_element(field.begin(), field.end());
    const double minValue = *minIt, range = *maxIt - *minIt;
    std::vector<int> heights(field.size());
    for (size_t i = 0; i < field.size(); ++i) {
        const double t = range > 0.0 ? (field[i] - minValue) / range : 0.5;
        heights[i] = std::clamp(int(std::lround((low + (high - low) * t) * sizeY)), 0, sizeY);
    }
    return heights;
}

} // namespace

void generateTerrain(VoxelVolume& volume, uint32_t seed, MaterialId ground)
{
    const glm::ivec3 size = volume.size();
    if (volume.voxelCount() == 0) return;
    const ColumnCoords coords = columnCoords(size);
    // Four base cells across the largest edge: a handful of hills and valleys at any resolution.
    constexpr double kBaseCells = 4.0;
    constexpr int kOctaves = 5;
    std::vector<double> field(size_t(size.x) * size_t(size.z));
    forEachZSlab(size.z, [&](int zBegin, int zEnd) {
        for (int z = zBegin; z < zEnd; ++z)
            for (int x = 0; x < size.x; ++x)
                field[size_t(x) + size_t(size.x) * size_t(z)] =
                    valueNoise(coords.u(x) * kBaseCells, coords.w(z) * kBaseCells, seed, kOctaves);
    });
    fillFromHeights(volume, heightsFromField(field, size.y, 0.10, 0.60), ground);
}

void generateThesisScene(VoxelVolume& volume)
{
    constexpr MaterialId kGround = 1, kStone = 2, kMirror = 3, kRed = 4;
    const glm::ivec3 size = volume.size();
    if (volume.voxelCount() == 0) return;
    const ColumnCoords coords = columnCoords(size);

    // Hills: Gaussian bumps around the rim (the middle stays a valley the sphere floats over) plus
    // a little value noise for texture; the highest point lands at 321/512 of the height as in the
    // thesis's 512^3 volume, the valley floor near 6%.
    struct Hill {
        double u, w, height, sigma;
    };
    constexpr Hill kHills[] = {
        {0.12, 0.18, 0.80, 0.13}, {0.86, 0.14, 0.65, 0.12}, {0.20, 0.88, 0.90, 0.15},
        {0.80, 0.86, 1.00, 0.16}, {0.50, 1.02, 0.70, 0.12}, {-0.02, 0.55, 0.55, 0.10},
    };
    std::vector<double> field(size_t(size.x) * size_t(size.z));
    forEachZSlab(size.z, [&](int zBegin, int zEnd) {
        for (int z = zBegin; z < zEnd; ++z) {
            for (int x = 0; x < size.x; ++x) {
                const double u = coords.u(x), w = coords.w(z);
                double value = 0.06 * valueNoise(u * 8.0, w * 8.0, 0x7E515u, 3);
                for (const Hill& hill : kHills) {
                    const double du = u - hill.u, dw = w - hill.w;
                    value += hill.height * std::exp(-(du * du + dw * dw) / (2.0 * hill.sigma * hill.sigma));
                }
                field[size_t(x) + size_t(size.x) * size_t(z)] = value;
            }
        }
    });
    std::vector<int> heights = heightsFromField(field, size.y, 0.06, 321.0 / 512.0);
    auto heightAt = [&](int x, int z) { return heights[size_t(x) + size_t(size.x) * size_t(z)]; };
    fillFromHeights(volume, heights, kGround);

    auto sx = [&](double f) { return std::clamp(int(std::lround(f * size.x)), 0, size.x); };
    auto sy = [&](double f) { return std::clamp(int(std::lround(f * size.y)), 0, size.y); };
    auto sz = [&](double f) { return std::clamp(int(std::lround(f * size.z)), 0, size.z); };
    const int thickness = std::max(1, int(std::lround(0.016 * std::max(size.x, size.z))));

    // Stone wall on the left, standing on the ground (its foot buried in the terrain).
    const int wallX = sx(0.20);
    applyEdit(volume, boxEdit(EditOp::FillBox, {wallX, 0, sz(0.30)}, {std::min(size.x, wallX + thickness), sy(0.50), sz(0.70)}, kStone));

    // Silver wall on the right facing the sphere: it reflects the sphere and its shadow (fig. 5.5a).
    const int mirrorX = sx(0.82);
    applyEdit(volume, boxEdit(EditOp::FillBox, {std::max(0, mirrorX - thickness), 0, sz(0.22)}, {mirrorX, sy(0.58), sz(0.78)}, kMirror));

    // Flat mirror slab in front of the sphere: a level reflecting pool cut into the ground at the
    // lowest terrain height of its footprint.
    const glm::ivec3 slabMin{sx(0.36), 0, sz(0.10)}, slabMax{sx(0.64), 0, sz(0.30)};
    int slabTop = size.y;
    for (int z = slabMin.z; z < slabMax.z; ++z)
        for (int x = slabMin.x; x < slabMax.x; ++x) slabTop = std::min(slabTop, heightAt(x, z));
    slabTop = std::max(slabTop, 1);
    applyEdit(volume, boxEdit(EditOp::CarveBox, {slabMin.x, slabTop, slabMin.z}, {slabMax.x, size.y, slabMax.z}, kEmpty));
    applyEdit(volume, boxEdit(EditOp::FillBox, slabMin, {slabMax.x, slabTop, slabMax.z}, kMirror));

    // Red sphere in the middle, floating well above the valley so its shadow falls on open ground.
    const double radius = std::max(1.5, 0.09 * std::min({size.x, size.y, size.z}));
    const glm::vec3 centreXZ{0.5f * float(size.x), 0.0f, 0.5f * float(size.z)};
    int groundUnder = 0;
    for (int z = std::max(0, int(centreXZ.z - radius)); z < std::min(size.z, int(centreXZ.z + radius) + 1); ++z)
        for (int x = std::max(0, int(centreXZ.x - radius)); x < std::min(size.x, int(centreXZ.x + radius) + 1); ++x)
            groundUnder = std::max(groundUnder, heightAt(x, z));
    const double gap = std::max(2.0, 0.10 * size.y);
    const double centreY = std::min(std::max(0.42 * size.y, groundUnder + gap + radius), size.y - radius - 1.0);
    EditCommand sphere;
    sphere.op = EditOp::FillSphere;
    sphere.center = {centreXZ.x, float(centreY), centreXZ.z};
    sphere.radius = float(radius);
    sphere.material = kRed;
    applyEdit(volume, sphere);
}

VoxelVolume makeWorld(const WorldDesc& world)
{
    checkVolumeSize(world.size, "world.size");
    if (world.generator == "file")
        throw Error(concat("world: generator \"file\" (", world.source.string(), ") needs the importer"));
    require(world.generator == "empty" || world.generator == "terrain" || world.generator == "thesis",
            concat("world.generator: unknown generator \"", world.generator, "\" (expected empty, terrain, thesis or file)"));
    VoxelVolume volume(world.size);
    if (world.generator == "terrain") generateTerrain(volume, world.seed, world.material);
    else if (world.generator == "thesis") generateThesisScene(volume);
    return volume;
}

} // namespace voxel
