// Grid to dense volume. When the grid's voxels are the engine's voxels (uniform scale plus translation,
// same voxel size) the tree's tiles and leaves are copied straight into the volume; otherwise every
// engine voxel centre is mapped into the grid's index space and sampled. Both run on std::threads over
// z-slabs of the output, so no two threads ever write the same voxel, then the result is cropped to
// its solid voxels.
#include <algorithm>
#include <atomic>
#include <bit>
#include <climits>
#include <cmath>
#include <cstring>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <type_traits>

#include <openvdb/tools/Interpolation.h>
#include <tbb/task_arena.h>

#include "core/error.h"
#include "core/log.h"
#include "io/vdb_internal.h"

namespace voxel::vdb {
namespace {

using openvdb::Coord;
using openvdb::CoordBBox;
using openvdb::Vec3d;

inline float scalarOf(float v) { return v; }
inline float scalarOf(double v) { return float(v); }
inline float scalarOf(int32_t v) { return float(v); }
inline float scalarOf(int64_t v) { return float(v); }
inline float scalarOf(bool v) { return v ? 1.0f : 0.0f; }
template <typename T>
inline float scalarOf(const openvdb::math::Vec3<T>& v)
{
    return float(v.length());
}

template <typename T>
constexpr bool kFloatingScalar = std::is_floating_point_v<T>;
template <typename T>
constexpr bool kFloatingValue =
    std::is_floating_point_v<T> ||
    (openvdb::VecTraits<T>::IsVec && std::is_floating_point_v<typename openvdb::VecTraits<T>::ElementType>);

// Material of a solid voxel from its value (see VdbImportOptions::materialRanges).
struct MaterialMap {
    MaterialId base = 1;
    std::vector<float> keys; // ascending
    std::vector<MaterialId> materials;

    MaterialId operator()(float value) const
    {
        if (keys.empty()) return base;
        const auto it = std::upper_bound(keys.begin(), keys.end(), value);
        return it == keys.begin() ? base : materials[size_t(it - keys.begin() - 1)];
    }
};

template <VdbSolidRule Rule, typename ValueT>
struct Classify {
    float threshold = 0.0f;
    const MaterialMap* materials = nullptr;

    MaterialId operator()(const ValueT& value, bool active) const
    {
        if constexpr (Rule == VdbSolidRule::LevelSet) {
            const float s = scalarOf(value);
            return s < 0.0f ? (*materials)(s) : kEmpty;
        } else if constexpr (Rule == VdbSolidRule::Fog) {
            const float s = scalarOf(value);
            return s > threshold ? (*materials)(s) : kEmpty;
        } else {
            return active ? (*materials)(scalarOf(value)) : kEmpty;
        }
    }
};

// Runs work(chunk) for every chunk in [0, chunks) on up to `threads` threads. The calling thread takes
// part and is the only one that reports progress, mapped into [from, to].
void runChunks(int threads, size_t chunks, const std::function<void(size_t)>& work,
               const std::function<void(float)>& progress, float from, float to)
{
    std::atomic<size_t> next{0}, done{0};
    std::atomic<bool> failed{false};
    std::exception_ptr error;
    std::mutex errorMutex;
    auto worker = [&](bool reports) {
        while (!failed.load(std::memory_order_relaxed)) {
            const size_t chunk = next.fetch_add(1);
            if (chunk >= chunks) return;
            try {
                work(chunk);
                const size_t finished = done.fetch_add(1) + 1;
                if (reports && progress) progress(from + (to - from) * float(finished) / float(chunks));
            } catch (...) {
                std::lock_guard<std::mutex> lock(errorMutex);
                if (!error) error = std::current_exception();
                failed = true;
            }
        }
    };
    std::vector<std::thread> pool;
    const size_t helpers = std::min<size_t>(size_t(std::max(threads, 1)), chunks) - (chunks ? 1 : 0);
    for (size_t i = 0; i < helpers; ++i) pool.emplace_back(worker, false);
    worker(true);
    for (std::thread& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

std::string sizeText(uint64_t bytes)
{
    if (bytes >= (uint64_t(1) << 30)) return concat(double(bytes) / double(uint64_t(1) << 30), " GiB");
    if (bytes >= (uint64_t(1) << 20)) return concat(double(bytes) / double(uint64_t(1) << 20), " MiB");
    return concat(bytes, " bytes");
}

void checkDenseSize(const glm::i64vec3& dims, const VdbImportOptions& options, const std::string& what)
{
    const uint64_t voxels = uint64_t(dims.x) * uint64_t(dims.y) * uint64_t(dims.z);
    const std::string size = concat(dims.x, "x", dims.y, "x", dims.z, " = ", voxels, " voxels (", sizeText(voxels), ")");
    if (voxels > options.maxVoxels)
        throw Error(concat(what, ": the dense volume would need ", size, ", over the limit of ", options.maxVoxels,
                           " voxels; raise the limit (--max-voxels) or use a larger voxel size"));
    if (dims.x > kMaxVolumeEdge || dims.y > kMaxVolumeEdge || dims.z > kMaxVolumeEdge || voxels > kMaxVolumeVoxels)
        throw Error(concat(what, ": the dense volume would need ", size, ", beyond the engine's volume limits (edge ",
                           kMaxVolumeEdge, ", ", kMaxVolumeVoxels, " voxels)"));
}

int chunkCountFor(int threads, int64_t extent, int granularity)
{
    const int64_t units = (extent + granularity - 1) / granularity;
    return int(std::clamp<int64_t>(int64_t(threads) * 8, 1, std::max<int64_t>(units, 1)));
}

std::string ruleText(VdbSolidRule rule, float threshold)
{
    switch (rule) {
    case VdbSolidRule::LevelSet: return "level set rule (value < 0)";
    case VdbSolidRule::Fog: return concat("fog rule (value > ", threshold, "); lower the threshold or use the active rule");
    default: return "active rule";
    }
}

// Fills `width` bytes; rows of 8 (the tiles inside the leaves' parents, the most common) as one store.
inline void fillRow(MaterialId* dst, MaterialId material, size_t width)
{
    if (width == 8) {
        const uint64_t pattern = uint64_t(material) * 0x0101010101010101ULL;
        std::memcpy(dst, &pattern, 8);
    } else {
        std::memset(dst, material, width);
    }
}

// The direct path: engine voxel (x,y,z) is grid voxel origin + (x,y,z). The solid voxels' bounds are
// found from the tree first, so the volume is allocated once at its final size (on machines where a
// page fault is slow, a second full-size buffer for cropping costs more than the whole copy), and the
// solid count is kept while filling.
template <VdbSolidRule Rule, typename GridT>
VoxelVolume importDirect(const GridT& grid, const CoordBBox& active, Coord& origin, uint64_t& solidCount,
                         const Classify<Rule, typename GridT::ValueType>& classify, const VdbImportOptions& options,
                         int threads, const std::string& what)
{
    using ValueT = typename GridT::ValueType;
    using RootT = typename GridT::TreeType::RootNodeType;
    using Node5 = typename RootT::ChildNodeType;
    using Node4 = typename Node5::ChildNodeType;
    using LeafT = typename Node4::ChildNodeType;
    static_assert(LeafT::DIM == 8, "the direct copy assumes 8^3 leaves");

    const RootT& root = grid.tree().root();
    const MaterialId background = classify(root.background(), false);

    // Tiles at every level whose material differs from the background, and the leaves, both limited to
    // the active box. Together with the background they cover every voxel of the box once.
    struct Tile {
        CoordBBox box;
        MaterialId material;
    };
    std::vector<Tile> tiles;
    std::vector<const LeafT*> leaves;
    auto addTile = [&](const Coord& tileOrigin, int dim, const ValueT& value, bool isActive) {
        CoordBBox tileBox(tileOrigin, tileOrigin.offsetBy(dim - 1));
        tileBox.intersect(active);
        if (tileBox.empty()) return;
        const MaterialId material = classify(value, isActive);
        if (material != background) tiles.push_back({tileBox, material});
    };
    // An internal node's tiles within the box only: a top-level node spans 4096^3 voxels in 32768
    // slots, of which a typical grid's box touches a few dozen.
    auto addTilesOf = [&](const auto& node) {
        using NodeT = std::decay_t<decltype(node)>;
        constexpr int childLog2 = int(NodeT::ChildNodeType::TOTAL), log2 = int(NodeT::LOG2DIM);
        CoordBBox b = node.getNodeBoundingBox();
        b.intersect(active);
        if (b.empty()) return;
        const Coord lo = (b.min() - node.origin()) >> childLog2, hi = (b.max() - node.origin()) >> childLog2;
        for (int i = lo.x(); i <= hi.x(); ++i)
            for (int j = lo.y(); j <= hi.y(); ++j)
                for (int k = lo.z(); k <= hi.z(); ++k) {
                    const openvdb::Index n = openvdb::Index((i << (2 * log2)) | (j << log2) | k);
                    if (node.isChildMaskOn(n)) continue;
                    addTile(node.origin() + Coord(i << childLog2, j << childLog2, k << childLog2), 1 << childLog2,
                            node.getTable()[n].getValue(), node.isValueMaskOn(n));
                }
    };
    for (auto it = root.cbeginValueAll(); it; ++it) addTile(it.getCoord(), int(Node5::DIM), *it, it.isValueOn());
    for (auto c5 = root.cbeginChildOn(); c5; ++c5) {
        const Node5& n5 = *c5;
        if (!active.hasOverlap(n5.getNodeBoundingBox())) continue;
        addTilesOf(n5);
        for (auto c4 = n5.cbeginChildOn(); c4; ++c4) {
            const Node4& n4 = *c4;
            if (!active.hasOverlap(n4.getNodeBoundingBox())) continue;
            addTilesOf(n4);
            for (auto leaf = n4.cbeginChildOn(); leaf; ++leaf)
                if (active.hasOverlap(leaf->getNodeBoundingBox())) leaves.push_back(&*leaf);
        }
    }

    // A leaf's 512 materials in the leaf's own order (offset = x << 6 | y << 3 | z): one pass over
    // contiguous values, which the compiler can vectorise; rows are gathered from it afterwards.
    auto classifyLeaf = [&](const LeafT& leaf, MaterialId* out) {
        const auto& mask = leaf.getValueMask();
        if constexpr (std::is_same_v<ValueT, bool>) {
            for (openvdb::Index i = 0; i < LeafT::SIZE; ++i) out[i] = classify(leaf.getValue(i), mask.isOn(i));
        } else {
            const ValueT* values = leaf.buffer().data();
            for (openvdb::Index i = 0; i < LeafT::SIZE; ++i) out[i] = classify(values[i], mask.isOn(i));
        }
    };

    // Bounds of the solid voxels: the whole box when the background itself is solid. Leaves inside the
    // tiles' bounds cannot widen them and are skipped.
    CoordBBox solid;
    if (background != kEmpty) {
        solid = active;
    } else {
        for (const Tile& tile : tiles) solid.expand(tile.box);
        const CoordBBox tileBounds = solid;
        const size_t parts = size_t(std::max(1, threads)) * 4;
        std::vector<CoordBBox> partBounds(parts);
        runChunks(threads, parts, [&](size_t part) {
            CoordBBox& bounds = partBounds[part];
            MaterialId m[LeafT::SIZE];
            for (size_t i = part; i < leaves.size(); i += parts) {
                CoordBBox leafBox = leaves[i]->getNodeBoundingBox();
                leafBox.intersect(active);
                if (tileBounds.isInside(leafBox) || bounds.isInside(leafBox)) continue;
                classifyLeaf(*leaves[i], m);
                const Coord o = leaves[i]->origin();
                for (int x = leafBox.min().x(); x <= leafBox.max().x(); ++x)
                    for (int y = leafBox.min().y(); y <= leafBox.max().y(); ++y)
                        for (int z = leafBox.min().z(); z <= leafBox.max().z(); ++z)
                            if (m[((x - o.x()) << 6) | ((y - o.y()) << 3) | (z - o.z())] != kEmpty)
                                bounds.expand(Coord(x, y, z));
            }
        }, options.progress, 0.3f, 0.4f);
        for (const CoordBBox& b : partBounds) solid.expand(b);
    }
    if (solid.empty()) throw Error(concat(what, ": no voxel is solid under the ", ruleText(Rule, classify.threshold)));

    const glm::i64vec3 dims(solid.dim().x(), solid.dim().y(), solid.dim().z());
    checkDenseSize(dims, options, what);
    VoxelVolume out(glm::ivec3(dims), background);
    origin = solid.min();

    // Z-slabs whose bounds are multiples of the leaf size, so that each leaf belongs to one slab.
    const int z0 = solid.min().z() & ~7;
    const int64_t extent = int64_t(solid.max().z()) + 1 - z0;
    const int chunks = chunkCountFor(threads, extent, 8);
    const int slab = int((extent / 8 + chunks - 1) / chunks) * 8;
    const int numChunks = int((extent + slab - 1) / slab);
    std::vector<std::vector<const LeafT*>> leavesPerChunk;
    leavesPerChunk.resize(size_t(numChunks));
    for (const LeafT* leaf : leaves)
        if (solid.hasOverlap(leaf->getNodeBoundingBox()))
            leavesPerChunk[size_t((leaf->origin().z() - z0) / slab)].push_back(leaf);

    const Coord lo = solid.min();
    const size_t sx = size_t(out.size().x), sxy = size_t(out.size().x) * size_t(out.size().y);
    MaterialId* data = out.data().data();
    auto at = [&](int x, int y, int z) { return size_t(x - lo.x()) + sx * size_t(y - lo.y()) + sxy * size_t(z - lo.z()); };

    // Each chunk counts the voxels it paints solid and, where the background is solid, those it empties.
    std::vector<int64_t> countChange(size_t(numChunks), 0);
    runChunks(threads, size_t(numChunks), [&](size_t chunk) {
        CoordBBox clip = solid;
        clip.min().z() = std::max(z0 + int(chunk) * slab, solid.min().z());
        clip.max().z() = std::min(z0 + int(chunk + 1) * slab - 1, solid.max().z());
        int64_t change = 0;
        for (const Tile& tile : tiles) {
            CoordBBox b = tile.box;
            b.intersect(clip);
            if (b.empty()) continue;
            const size_t width = size_t(b.max().x() - b.min().x() + 1);
            for (int z = b.min().z(); z <= b.max().z(); ++z)
                for (int y = b.min().y(); y <= b.max().y(); ++y) fillRow(&data[at(b.min().x(), y, z)], tile.material, width);
            change += (int64_t(tile.material != kEmpty) - int64_t(background != kEmpty)) * int64_t(b.volume());
        }
        MaterialId m[LeafT::SIZE];
        for (const LeafT* leaf : leavesPerChunk[chunk]) {
            CoordBBox b = leaf->getNodeBoundingBox();
            b.intersect(clip);
            if (b.empty()) continue;
            classifyLeaf(*leaf, m);
            const Coord o = leaf->origin();
            int64_t solidHere = 0;
            for (int z = b.min().z(); z <= b.max().z(); ++z) {
                for (int y = b.min().y(); y <= b.max().y(); ++y) {
                    MaterialId* row = &data[at(b.min().x(), y, z)];
                    const int base = ((y - o.y()) << 3) | (z - o.z());
                    for (int x = b.min().x(); x <= b.max().x(); ++x) {
                        const MaterialId material = m[((x - o.x()) << 6) | base];
                        row[x - b.min().x()] = material;
                        solidHere += material != kEmpty;
                    }
                }
            }
            change += background == kEmpty ? solidHere : solidHere - int64_t(b.volume());
        }
        countChange[chunk] = change;
    }, options.progress, 0.4f, 0.9f);

    int64_t count = background == kEmpty ? 0 : int64_t(solid.volume());
    for (int64_t change : countChange) count += change;
    solidCount = uint64_t(count);
    return out;
}

// Where resampled voxels lie: voxel n of the lattice has its centre at origin + spacing * n (world).
struct Lattice {
    Vec3d origin;
    double spacing = 1.0;
    glm::i64vec3 first{0}; // lattice index of output voxel (0,0,0)
};

template <VdbSolidRule Rule, typename GridT>
void fillResampled(const GridT& grid, const Lattice& lattice, VoxelVolume& out,
                   const Classify<Rule, typename GridT::ValueType>& classify, const VdbImportOptions& options,
                   int threads)
{
    using ValueT = typename GridT::ValueType;
    const openvdb::math::Transform& xf = grid.constTransform();
    const glm::ivec3 size = out.size();
    auto worldOf = [&](int64_t x, int64_t y, int64_t z) {
        return lattice.origin + lattice.spacing * Vec3d(double(lattice.first.x + x), double(lattice.first.y + y),
                                                        double(lattice.first.z + z));
    };
    // For linear maps the index-space position is affine in the output index: step instead of mapping.
    const bool linear = xf.isLinear();
    const Vec3d p0 = xf.worldToIndex(worldOf(0, 0, 0));
    const Vec3d dx = xf.worldToIndex(worldOf(1, 0, 0)) - p0;
    const Vec3d dy = xf.worldToIndex(worldOf(0, 1, 0)) - p0;
    const Vec3d dz = xf.worldToIndex(worldOf(0, 0, 1)) - p0;
    std::vector<MaterialId>& data = out.data();

    runChunks(threads, size_t(size.z), [&](size_t zi) {
        auto accessor = grid.getConstUnsafeAccessor();
        const int z = int(zi);
        for (int y = 0; y < size.y; ++y) {
            MaterialId* row = &data[out.index({0, y, z})];
            for (int x = 0; x < size.x; ++x) {
                const Vec3d p = linear ? p0 + dx * double(x) + dy * double(y) + dz * double(z)
                                       : xf.worldToIndex(worldOf(x, y, z));
                if constexpr (Rule == VdbSolidRule::Active) {
                    // Nearest voxel: masks and active states do not interpolate.
                    const Coord ijk = Coord::round(p);
                    row[x] = classify(accessor.getValue(ijk), accessor.isValueOn(ijk));
                } else {
                    const ValueT value = openvdb::tools::BoxSampler::sample(accessor, p);
                    row[x] = classify(value, true);
                }
            }
        }
    }, options.progress, 0.3f, 0.85f);
}

// Number of non-zero bytes in [p, p + n).
inline uint64_t countNonZero(const MaterialId* p, size_t n)
{
    uint64_t count = 0;
    size_t i = 0;
    constexpr uint64_t low7 = 0x7F7F7F7F7F7F7F7FULL;
    for (; i + 8 <= n; i += 8) {
        uint64_t w;
        std::memcpy(&w, p + i, 8);
        // High bit of each byte of t is set exactly for the zero bytes of w.
        const uint64_t t = ~(((w & low7) + low7) | w | low7);
        count += 8 - uint64_t(std::popcount(t));
    }
    for (; i < n; ++i) count += p[i] != kEmpty;
    return count;
}

struct SolidBounds {
    uint64_t count = 0;
    glm::ivec3 min{INT_MAX}, max{INT_MIN};
};

SolidBounds solidBounds(const VoxelVolume& volume, int threads)
{
    const glm::ivec3 size = volume.size();
    std::vector<SolidBounds> perSlice(size_t(size.z));
    const MaterialId* data = volume.data().data();
    runChunks(threads, size_t(size.z), [&](size_t z) {
        SolidBounds& s = perSlice[z];
        for (int y = 0; y < size.y; ++y) {
            const MaterialId* row = data + volume.index({0, y, int(z)});
            const uint64_t n = countNonZero(row, size_t(size.x));
            if (n == 0) continue;
            int first = 0, last = size.x - 1;
            while (row[first] == kEmpty) ++first;
            while (row[last] == kEmpty) --last;
            s.count += n;
            s.min = glm::min(s.min, glm::ivec3(first, y, int(z)));
            s.max = glm::max(s.max, glm::ivec3(last, y, int(z)));
        }
    }, {}, 0.0f, 0.0f);
    SolidBounds total;
    for (const SolidBounds& s : perSlice) {
        if (s.count == 0) continue;
        total.count += s.count;
        total.min = glm::min(total.min, s.min);
        total.max = glm::max(total.max, s.max);
    }
    return total;
}

VoxelVolume cropVolume(const VoxelVolume& volume, glm::ivec3 min, glm::ivec3 max, int threads)
{
    VoxelVolume cropped(max - min + 1);
    const glm::ivec3 size = cropped.size();
    runChunks(threads, size_t(size.z), [&](size_t z) {
        for (int y = 0; y < size.y; ++y)
            std::memcpy(&cropped.data()[cropped.index({0, y, int(z)})],
                        &volume.data()[volume.index(min + glm::ivec3(0, y, int(z)))], size_t(size.x));
    }, {}, 0.0f, 0.0f);
    return cropped;
}

// True when index-to-world is world = v * ijk + t with v > 0: then the grid's voxels can be the
// engine's voxels one to one.
bool uniformScaleTranslate(const openvdb::math::Transform& xf, double& scale)
{
    if (!xf.isLinear()) return false;
    const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
    const double v = m(0, 0);
    if (!(v > 0.0) || !std::isfinite(v)) return false;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            if (std::abs(m(i, j) - (i == j ? v : 0.0)) > 1e-6 * v) return false;
    scale = v;
    return true;
}


template <VdbSolidRule Rule, typename GridT>
MaterialId background(const GridT& grid, const Classify<Rule, typename GridT::ValueType>& classify)
{
    return classify(grid.tree().background(), false);
}

template <VdbSolidRule Rule, typename GridT>
VdbImportResult convertWithRule(const GridT& grid, const VdbImportOptions& options, const std::string& what,
                                float threshold, int threads)
{
    using ValueT = typename GridT::ValueType;
    MaterialMap materials;
    materials.base = options.material;
    std::vector<std::pair<float, MaterialId>> ranges = options.materialRanges;
    std::sort(ranges.begin(), ranges.end());
    for (const auto& [key, material] : ranges) {
        materials.keys.push_back(key);
        materials.materials.push_back(material);
    }
    const Classify<Rule, ValueT> classify{threshold, &materials};

    const CoordBBox active = grid.evalActiveVoxelBoundingBox();
    if (active.empty()) throw Error(concat(what, ": the grid is empty (no active voxels)"));

    const openvdb::math::Transform& xf = grid.constTransform();
    const Vec3d gridVoxel = xf.voxelSize();
    if (!std::isfinite(gridVoxel.x()) || !std::isfinite(gridVoxel.y()) || !std::isfinite(gridVoxel.z()) ||
        !(gridVoxel.x() > 0.0) || !(gridVoxel.y() > 0.0) || !(gridVoxel.z() > 0.0))
        throw Error(concat(what, ": the grid's transform has no usable voxel size"));
    if (xf.isLinear()) {
        const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
        const double det = m.getMat3().det();
        bool finite = true;
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) finite = finite && std::isfinite(m(i, j));
        if (!finite || !(std::abs(det) > 0.0))
            throw Error(concat(what, ": the grid's transform is not invertible"));
    }

    VdbImportResult result;
    result.rule = Rule;
    double gridScale = 0.0;
    const bool uniform = uniformScaleTranslate(xf, gridScale);
    const double spacing = options.voxelSize > 0.0 ? options.voxelSize : std::min({gridVoxel.x(), gridVoxel.y(), gridVoxel.z()});
    result.voxelSize = spacing;

    VoxelVolume full;
    glm::i64vec3 first(0);
    uint64_t solidCount = 0;
    bool bounded = false; // the volume already spans exactly its solid voxels
    if (uniform && std::abs(spacing - gridScale) <= 1e-6 * gridScale) {
        Coord origin;
        full = importDirect<Rule>(grid, active, origin, solidCount, classify, options, threads, what);
        first = glm::i64vec3(origin.x(), origin.y(), origin.z());
        bounded = background(grid, classify) == kEmpty;
    } else {
        // World bounds of the active voxels' extent (voxel centres sit at integer index coordinates).
        Vec3d wmin(std::numeric_limits<double>::infinity()), wmax(-std::numeric_limits<double>::infinity());
        for (int corner = 0; corner < 8; ++corner) {
            const Vec3d ijk((corner & 1) ? active.max().x() + 0.5 : active.min().x() - 0.5,
                            (corner & 2) ? active.max().y() + 0.5 : active.min().y() - 0.5,
                            (corner & 4) ? active.max().z() + 0.5 : active.min().z() - 0.5);
            const Vec3d w = xf.indexToWorld(ijk);
            wmin = openvdb::math::minComponent(wmin, w);
            wmax = openvdb::math::maxComponent(wmax, w);
        }
        Lattice lattice;
        lattice.origin = xf.indexToWorld(Vec3d(0.0));
        lattice.spacing = spacing;
        glm::i64vec3 last(0);
        for (int axis = 0; axis < 3; ++axis) {
            const double a = std::ceil((wmin[axis] - lattice.origin[axis]) / spacing);
            const double b = std::floor((wmax[axis] - lattice.origin[axis]) / spacing);
            if (!std::isfinite(a) || !std::isfinite(b) || std::abs(a) > 1e15 || std::abs(b) > 1e15)
                throw Error(concat(what, ": the grid's world bounds are not finite"));
            lattice.first[axis] = int64_t(a);
            last[axis] = int64_t(b);
            if (last[axis] < lattice.first[axis])
                throw Error(concat(what, ": the grid is smaller than one engine voxel of size ", spacing));
        }
        const glm::i64vec3 dims = last - lattice.first + int64_t(1);
        checkDenseSize(dims, options, what);
        if (glm::any(glm::greaterThan(glm::abs(lattice.first), glm::i64vec3(INT_MAX / 2))))
            throw Error(concat(what, ": the grid lies too far from the origin for voxels of size ", spacing));
        full = VoxelVolume(glm::ivec3(dims));
        fillResampled<Rule>(grid, lattice, full, classify, options, threads);
        first = lattice.first;
        result.resampled = true;
    }

    SolidBounds bounds;
    if (bounded) {
        bounds.count = solidCount;
        bounds.min = glm::ivec3(0);
        bounds.max = full.size() - 1;
    } else {
        bounds = solidBounds(full, threads);
    }
    if (bounds.count == 0)
        throw Error(concat(what, ": no voxel is solid under the ", ruleText(Rule, threshold)));
    if (options.progress) options.progress(0.95f);
    if (bounds.min == glm::ivec3(0) && bounds.max == full.size() - 1)
        result.volume = std::move(full);
    else
        result.volume = cropVolume(full, bounds.min, bounds.max, threads);
    result.solidVoxels = bounds.count;
    result.indexOffset = glm::ivec3(first + glm::i64vec3(bounds.min));
    const Vec3d corner = Vec3d(result.indexOffset.x, result.indexOffset.y, result.indexOffset.z) - Vec3d(0.5);
    const Vec3d origin = result.resampled ? xf.indexToWorld(Vec3d(0.0)) + spacing * corner : xf.indexToWorld(corner);
    result.worldOrigin = glm::dvec3(origin.x(), origin.y(), origin.z());
    if (options.progress) options.progress(1.0f);
    return result;
}

template <typename GridT>
VdbImportResult convertTyped(const GridT& grid, const VdbImportOptions& options, const std::string& what, int threads)
{
    using ValueT = typename GridT::ValueType;
    constexpr bool isVector = openvdb::VecTraits<ValueT>::IsVec;
    VdbSolidRule rule = options.rule;
    float threshold = options.fogThreshold;
    if (isVector && options.vectorThreshold >= 0.0f) threshold = options.vectorThreshold;
    if (rule == VdbSolidRule::Auto) {
        const openvdb::GridClass gridClass = grid.getGridClass();
        if (kFloatingScalar<ValueT> && gridClass == openvdb::GRID_LEVEL_SET)
            rule = VdbSolidRule::LevelSet;
        else if (kFloatingScalar<ValueT> && gridClass == openvdb::GRID_FOG_VOLUME)
            rule = VdbSolidRule::Fog;
        else if (kFloatingValue<ValueT> && isVector && options.vectorThreshold >= 0.0f)
            rule = VdbSolidRule::Fog;
        else
            rule = VdbSolidRule::Active;
    }
    switch (rule) {
    case VdbSolidRule::LevelSet:
        if constexpr (kFloatingScalar<ValueT>)
            return convertWithRule<VdbSolidRule::LevelSet>(grid, options, what, threshold, threads);
        break;
    case VdbSolidRule::Fog:
        if constexpr (kFloatingValue<ValueT>)
            return convertWithRule<VdbSolidRule::Fog>(grid, options, what, threshold, threads);
        break;
    default:
        return convertWithRule<VdbSolidRule::Active>(grid, options, what, threshold, threads);
    }
    throw Error(concat(what, ": the ", vdbSolidRuleName(rule), " rule does not apply to ", grid.valueType(), " values"));
}

template <typename... Grids>
VdbImportResult dispatch(const openvdb::GridBase& grid, const VdbImportOptions& options, const std::string& what,
                         int threads)
{
    std::optional<VdbImportResult> result;
    const bool matched = ((dynamic_cast<const Grids*>(&grid) != nullptr &&
                           (result = convertTyped(static_cast<const Grids&>(grid), options, what, threads), true)) ||
                          ...);
    if (!matched) throw Error(concat(what, ": ", grid.type(), " grids cannot be imported"));
    return std::move(*result);
}

} // namespace

VdbImportResult convertGrid(const openvdb::GridBase& grid, const VdbImportOptions& options, const std::string& what)
{
    require(options.material != kEmpty, concat(what, ": the import material must not be 0 (empty)"));
    for (const auto& [key, material] : options.materialRanges) {
        require(std::isfinite(key), concat(what, ": material range keys must be finite"));
        require(material != kEmpty, concat(what, ": material ranges must not map to material 0 (empty)"));
    }
    require(std::isfinite(options.voxelSize) && options.voxelSize >= 0.0,
            concat(what, ": the voxel size must be a positive number (or 0 for the grid's own)"));
    require(std::isfinite(options.fogThreshold), concat(what, ": the fog threshold must be finite"));
    require(options.maxVoxels > 0, concat(what, ": the voxel limit must be positive"));

    const int threads = options.threads > 0 ? options.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    // OpenVDB's own parallel algorithms (bounding boxes, counts) run in TBB; keep them to `threads` too.
    tbb::task_arena arena(threads);
    return arena.execute([&] {
        return dispatch<openvdb::FloatGrid, openvdb::DoubleGrid, openvdb::Int32Grid, openvdb::Int64Grid,
                        openvdb::BoolGrid, openvdb::MaskGrid, openvdb::Vec3SGrid, openvdb::Vec3DGrid,
                        openvdb::Vec3IGrid>(grid, options, what, threads);
    });
}

} // namespace voxel::vdb
