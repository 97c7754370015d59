// GpuEntityPool: pool allocation, batched uploads, per-frame records, and the binned-SAH BVH build
// it runs every frame.
#include "world/gpu_entities.h"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstring>

#include "core/error.h"
#include "core/log.h"

namespace voxel {

namespace {

// SAH costs in units of one node visit (a 64-byte fetch and two slab tests). Testing an entity is
// an index and record fetch, a ray transform and a clip against its rotated box, about two node
// visits. (The DDA behind the clip is left out: a ray that enters an entity pays for it however
// the tree is built.) On lavapipe, costs 1, 2 and 4 rendered the entity bench within noise.
constexpr float kNodeCost = 1.0f;
constexpr float kEntityCost = 2.0f;
constexpr int kMaxBins = 16;
// Nodes up to this many boxes get the exact sorted sweep instead of bins.
constexpr uint32_t kSortedSplitMax = 8;
static_assert(kSortedSplitMax >= BVH_LEAF_SIZE, "leaf decisions are made by the sorted sweep");
static_assert(BVH_LEAF_SIZE < (1 << BVH_LEAF_COUNT_BITS), "a leaf's count must fit its bits of the link");

int leafLink(uint32_t first, uint32_t count) { return ~int(first << BVH_LEAF_COUNT_BITS | count); }

// Inner levels a median-split subtree over n boxes needs.
int medianDepth(uint32_t n)
{
    int levels = 0;
    for (; n > BVH_LEAF_SIZE; n = (n + 1) / 2) ++levels;
    return levels;
}

// The build touches every entity on every level, so its inner loops work on a box corner as one
// 4-float vector (GCC/Clang vector extension: one SSE/NEON register). Lane 3 means nothing.
using Float4 = float __attribute__((vector_size(16)));
static_assert(sizeof(EntityBox) == 32 && offsetof(EntityBox, hi) == 16, "EntityBox corners must load as vectors");

Float4 vmin(Float4 a, Float4 b) { return a < b ? a : b; }
Float4 vmax(Float4 a, Float4 b) { return a > b ? a : b; }
Float4 splat(float v) { return Float4{v, v, v, v}; }

Float4 lowCorner(const EntityBox& b)
{
    Float4 v;
    std::memcpy(&v, &b, sizeof(v));
    return v;
}

Float4 highCorner(const EntityBox& b)
{
    Float4 v;
    std::memcpy(&v, reinterpret_cast<const char*>(&b) + offsetof(EntityBox, hi), sizeof(v));
    return v;
}

// Doubled centre (lo + hi): only order and ratios of centres matter, so the halving is skipped.
Float4 centre(const EntityBox& b) { return lowCorner(b) + highCorner(b); }

struct Bounds {
    Float4 lo, hi;

    static Bounds empty() { return {splat(FLT_MAX), splat(-FLT_MAX)}; }
    void grow(Float4 l, Float4 h)
    {
        lo = vmin(lo, l);
        hi = vmax(hi, h);
    }
    void grow(const Bounds& b) { grow(b.lo, b.hi); }
    void grow(Float4 point) { grow(point, point); }
    float halfArea() const
    {
        Float4 e = vmax(hi - lo, splat(0.0f));
        return e[0] * e[1] + e[1] * e[2] + e[2] * e[0];
    }
    glm::vec3 min() const { return {lo[0], lo[1], lo[2]}; }
    glm::vec3 max() const { return {hi[0], hi[1], hi[2]}; }
    float extent(int axis) const { return hi[axis] - lo[axis]; }
    int widestAxis() const
    {
        float x = extent(0), y = extent(1), z = extent(2);
        return x >= y ? (x >= z ? 0 : 2) : (y >= z ? 1 : 2);
    }
};

struct Bin {
    Bounds bounds;
    uint32_t count;
};

// Maps box centres to bins along one axis of the node's centre bounds. The clamp comes before the
// conversion (NaN included), so every float converts in range. The binning pass and the partition
// both go through here, so they agree bit for bit.
struct Binner {
    int axis, bins;
    float origin, scale;

    Binner(const Bounds& centres, int axis, int bins)
        : axis(axis), bins(bins), origin(centres.lo[axis]), scale(float(bins) / centres.extent(axis))
    {
    }
    int operator()(const EntityBox& b) const
    {
        float f = (b.lo[axis] + b.hi[axis] - origin) * scale;
        return int(f > 0.0f ? std::min(f, float(bins - 1)) : 0.0f);
    }
};

// A chosen split of a node's boxes into [begin, mid) and [mid, end).
struct Split {
    int axis = -1;        // -1: none found
    int bin = -1;         // binned splits: boxes whose centre falls in bins 0..bin go left
    uint32_t mid = 0;
    float cost = FLT_MAX; // sum over both sides of box count times half area
    Bounds left = Bounds::empty(), right = Bounds::empty();
};

// What a parent stores about one child.
struct ChildRef {
    Bounds bounds;
    int link;
};

class SahBuilder {
public:
    // Boxes move between the two buffers as they are partitioned; leaves read ids from wherever
    // their boxes ended up.
    SahBuilder(EntityBox* first, EntityBox* second, EntityBvh& bvh) : buffers_{first, second}, bvh_(bvh) {}

    // Subtree over boxes [begin, end) of buffer `in`, with these bounds, below `above` inner nodes.
    ChildRef build(uint32_t begin, uint32_t end, int in, const Bounds& bounds, int above)
    {
        uint32_t n = end - begin;
        EntityBox* boxes = buffers_[in];
        ChildRef leaf{bounds, leafLink(begin, n)};
        auto makeLeaf = [&] {
            for (uint32_t i = begin; i < end; ++i) bvh_.entities[i] = boxes[i].id;
            return leaf;
        };
        if (n == 1) return makeLeaf();
        // Near the stack limit only median splits, which bound the depth, are allowed.
        bool depthLimited = above + medianDepth(n) >= BVH_STACK_SIZE;
        if (depthLimited && n <= BVH_LEAF_SIZE) return makeLeaf();

        Bounds centres = Bounds::empty();
        for (uint32_t i = begin; i < end; ++i) centres.grow(centre(boxes[i]));
        Split split;
        int out = in;
        if (!depthLimited && n <= kSortedSplitMax) {
            split = sortedSplit(boxes, begin, end, centres.widestAxis());
            float splitCost = kNodeCost + kEntityCost * split.cost / std::max(bounds.halfArea(), FLT_MIN);
            if (n <= BVH_LEAF_SIZE && kEntityCost * float(n) <= splitCost) return makeLeaf();
        } else if (!depthLimited) {
            split = binnedSplit(boxes, begin, end, centres);
            if (split.axis >= 0) {
                out = 1 - in;
                split.mid = partition(boxes, buffers_[out], begin, end, centres, split);
            }
        }
        if (split.axis < 0) split = medianSplit(boxes, begin, end, centres);

        uint32_t index = uint32_t(bvh_.nodes.size());
        bvh_.nodes.emplace_back();
        bvh_.depth = std::max(bvh_.depth, above + 1);
        ChildRef c0 = build(begin, split.mid, out, split.left, above + 1);
        ChildRef c1 = build(split.mid, end, out, split.right, above + 1);
        bvh_.nodes[index] = {glm::vec4(c0.bounds.min(), std::bit_cast<float>(c0.link)), glm::vec4(c0.bounds.max(), 0.0f),
                             glm::vec4(c1.bounds.min(), std::bit_cast<float>(c1.link)), glm::vec4(c1.bounds.max(), 0.0f)};
        return {bounds, int(index)};
    }

private:
    // 16 bins, fewer for nodes of fewer boxes, where more bins only add sweep work (nodes are
    // about as many as entities, so per-node work counts as much as per-entity work).
    static int binCount(uint32_t n) { return int(std::min<uint32_t>(kMaxBins, n)); }

    // The exact SAH split of a small node: boxes sorted in place by centre on `axis`, every split
    // between neighbours tried. Cheaper than binning where boxes are few, and it also separates
    // boxes whose centres coincide.
    static Split sortedSplit(EntityBox* boxes, uint32_t begin, uint32_t end, int axis)
    {
        auto key = [axis](const EntityBox& b) { return b.lo[axis] + b.hi[axis]; };
        for (uint32_t i = begin + 1; i < end; ++i) {
            EntityBox b = boxes[i];
            uint32_t j = i;
            for (; j > begin && key(boxes[j - 1]) > key(b); --j) boxes[j] = boxes[j - 1];
            boxes[j] = b;
        }
        uint32_t n = end - begin;
        float rightArea[kSortedSplitMax]; // rightArea[i]: boxes begin + i .. end - 1
        Bounds r = Bounds::empty();
        for (uint32_t i = n - 1; i > 0; --i) {
            r.grow(lowCorner(boxes[begin + i]), highCorner(boxes[begin + i]));
            rightArea[i] = r.halfArea();
        }
        Split best;
        best.axis = axis;
        best.mid = begin + n / 2; // kept only if every cost overflows
        Bounds l = Bounds::empty();
        for (uint32_t i = 1; i < n; ++i) {
            l.grow(lowCorner(boxes[begin + i - 1]), highCorner(boxes[begin + i - 1]));
            float cost = float(i) * l.halfArea() + float(n - i) * rightArea[i];
            if (cost < best.cost) {
                best.cost = cost;
                best.mid = begin + i;
            }
        }
        for (uint32_t i = begin; i < end; ++i) (i < best.mid ? best.left : best.right).grow(lowCorner(boxes[i]), highCorner(boxes[i]));
        return best;
    }

    // The cheapest binned-SAH plane of [begin, end) across the widest axis of the centres; axis -1
    // when all centres coincide. (Binning all three axes was measured: 25% more build time and no
    // faster rendering.)
    static Split binnedSplit(const EntityBox* boxes, uint32_t begin, uint32_t end, const Bounds& centres)
    {
        Split best;
        int axis = centres.widestAxis();
        if (!(centres.extent(axis) > 0.0f)) return best;
        int bins = binCount(end - begin);
        Binner binner(centres, axis, bins);
        Bin bin[kMaxBins];
        for (int j = 0; j < bins; ++j) bin[j] = Bin{Bounds::empty(), 0};
        for (uint32_t i = begin; i < end; ++i) {
            Bin& target = bin[binner(boxes[i])];
            target.bounds.grow(lowCorner(boxes[i]), highCorner(boxes[i]));
            ++target.count;
        }
        // rightArea[j], rightCount[j]: all bins above j (the plane after bin j).
        float rightArea[kMaxBins];
        uint32_t rightCount[kMaxBins];
        Bounds r = Bounds::empty();
        uint32_t rc = 0;
        for (int j = bins - 1; j > 0; --j) {
            r.grow(bin[j].bounds);
            rc += bin[j].count;
            rightArea[j - 1] = r.halfArea();
            rightCount[j - 1] = rc;
        }
        Bounds l = Bounds::empty();
        uint32_t lc = 0;
        for (int j = 0; j < bins - 1; ++j) {
            l.grow(bin[j].bounds);
            lc += bin[j].count;
            // A plane after an empty bin splits exactly as the one before it.
            if (bin[j].count == 0 || rightCount[j] == 0) continue;
            float cost = float(lc) * l.halfArea() + float(rightCount[j]) * rightArea[j];
            if (cost < best.cost) {
                best.cost = cost;
                best.bin = j;
            }
        }
        if (best.bin < 0) return best;
        best.axis = axis;
        for (int j = 0; j < bins; ++j) (j <= best.bin ? best.left : best.right).grow(bin[j].bounds);
        return best;
    }

    // Copies [begin, end) of `from` to `to`, the split's left boxes first. Branch-free (every box
    // is written to both ends and the wrong copy overwritten later): which side a box goes to is
    // a coin toss the branch predictor would lose half the time.
    static uint32_t partition(const EntityBox* from, EntityBox* to, uint32_t begin, uint32_t end, const Bounds& centres, const Split& split)
    {
        Binner binner(centres, split.axis, binCount(end - begin));
        size_t left = begin, right = end - 1;
        for (uint32_t i = begin; i < end; ++i) {
            const EntityBox& b = from[i];
            bool isLeft = binner(b) <= split.bin;
            to[left] = b;
            to[right] = b;
            left += isLeft;
            right -= !isLeft;
        }
        return uint32_t(left);
    }

    // Halves [begin, end) in place by centre on the widest centre axis (any order when all coincide).
    static Split medianSplit(EntityBox* boxes, uint32_t begin, uint32_t end, const Bounds& centres)
    {
        Split split;
        split.axis = centres.widestAxis();
        split.mid = begin + (end - begin) / 2;
        int axis = split.axis;
        std::nth_element(boxes + begin, boxes + split.mid, boxes + end,
                         [axis](const EntityBox& p, const EntityBox& q) { return p.lo[axis] + p.hi[axis] < q.lo[axis] + q.hi[axis]; });
        for (uint32_t i = begin; i < end; ++i) (i < split.mid ? split.left : split.right).grow(lowCorner(boxes[i]), highCorner(boxes[i]));
        return split;
    }

    EntityBox* buffers_[2];
    EntityBvh& bvh_;
};

} // namespace

// A 32^3 sphere or box in leaves of 8 has no empty leaf and starts at its voxels (faster than
// starting from the root: docs/benchmark-history.md, the entity suite); a 64^3 sphere's corner
// leaves are empty, so it starts at its leaves.
int entityStartLevel(const CountOctree& octree)
{
    const CountOctreeLayout& layout = octree.layout();
    const std::vector<uint32_t>& counts = octree.counts();
    for (int level = 0; level < layout.levelCount(); ++level) {
        glm::ivec3 dims = layout.levelDims(level);
        auto first = counts.begin() + layout.levelOffset(level), last = first + ptrdiff_t(dims.x) * dims.y * dims.z;
        if (std::find(first, last, 0u) == last) return level - 1;
    }
    return layout.levelCount() - 1;
}

EntitySolidBounds entitySolidBounds(const VoxelVolume& volume)
{
    // Per row of x, its first and last solid voxel: the box needs no more, and a row's farthest
    // voxel corner from any centre is on one of those two voxels.
    struct Row {
        int y, z, first, last;
    };
    std::vector<Row> rows;
    const glm::ivec3 size = volume.size();
    const std::vector<MaterialId>& voxels = volume.data();
    EntitySolidBounds bounds;
    bounds.lo = size;
    bounds.hi = glm::ivec3(0);
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y) {
            const MaterialId* row = voxels.data() + volume.index({0, y, z});
            int first = 0, last = size.x - 1;
            while (first < size.x && row[first] == kEmpty) ++first;
            if (first == size.x) continue;
            while (row[last] == kEmpty) --last;
            rows.push_back({y, z, first, last});
            bounds.lo = glm::min(bounds.lo, glm::ivec3(first, y, z));
            bounds.hi = glm::max(bounds.hi, glm::ivec3(last + 1, y + 1, z + 1));
        }
    if (rows.empty()) return EntitySolidBounds{};
    glm::dvec3 centre = glm::dvec3(bounds.lo + bounds.hi) * 0.5;
    auto farthest = [](int v, double c) { return std::max(std::abs(double(v) - c), std::abs(double(v + 1) - c)); };
    double radius2 = 0.0;
    for (const Row& row : rows) {
        double dx = std::max(farthest(row.first, centre.x), farthest(row.last, centre.x));
        double dy = farthest(row.y, centre.y), dz = farthest(row.z, centre.z);
        radius2 = std::max(radius2, dx * dx + dy * dy + dz * dz);
    }
    bounds.centre = glm::vec3(centre);
    // Slack for the shader's float test (entity_traversal.glsl): with it, a ray that can hit a voxel
    // passes at least 0.04 r voxels^2 inside the sphere's squared radius r^2, far above the rounding of its
    // miss distance, so its chord is accurate to the margin the shader adds along the ray.
    bounds.radius = float(std::sqrt(radius2) * (1.0 + 1e-5) + 0.02);
    return bounds;
}

void EntityBvhBuilder::build(std::vector<EntityBox>& boxes, EntityBvh& bvh)
{
    require(boxes.size() < (size_t(1) << (31 - BVH_LEAF_COUNT_BITS)), "entity BVH: too many entities for a leaf link");
    bvh.nodes.clear();
    bvh.depth = 0;
    bvh.entities.resize(boxes.size());
    if (boxes.empty()) return;
    bvh.nodes.reserve(boxes.size());
    scratch_.resize(boxes.size());
    Bounds all = Bounds::empty();
    for (const EntityBox& b : boxes) all.grow(lowCorner(b), highCorner(b));
    SahBuilder builder(boxes.data(), scratch_.data(), bvh);
    ChildRef root = builder.build(0, uint32_t(boxes.size()), 0, all, 0);
    if (root.link < 0) {
        // Everything fits one leaf: a root holding it and an empty slot (count 0) with the same box.
        float empty = std::bit_cast<float>(leafLink(0, 0));
        bvh.nodes.push_back({glm::vec4(all.min(), std::bit_cast<float>(root.link)), glm::vec4(all.max(), 0.0f),
                             glm::vec4(all.min(), empty), glm::vec4(all.max(), 0.0f)});
        bvh.depth = 1;
    }
}

GpuEntityPool::GpuEntityPool(gpu::Context& context, const GpuEntityPoolDesc& desc)
    : context_(context), desc_(desc), voxelAllocator_(desc.voxelBytes / kVoxelUnit), countAllocator_(desc.countCapacity)
{
    require(desc.maxEntities > 0 && desc.voxelBytes >= kVoxelUnit && desc.countCapacity > 0, "entity pool: empty capacity");
    records_ = gpu::Buffer(context, {VkDeviceSize(desc.maxEntities) * sizeof(gpu::EntityRecord)});
    // n entities need at most max(1, n - 1) nodes: each inner node holds both children.
    bvhNodes_ = gpu::Buffer(context, {VkDeviceSize(desc.maxEntities) * sizeof(gpu::BvhNode)});
    bvhEntities_ = gpu::Buffer(context, {VkDeviceSize(desc.maxEntities) * sizeof(int)});
    voxels_ = gpu::Buffer(context, {VkDeviceSize(desc.voxelBytes)});
    counts_ = gpu::Buffer(context, {VkDeviceSize(desc.countCapacity) * sizeof(uint32_t)});
}

namespace {

// Half extent of the world box of a box with half size `half` turned by r: |R| applied to it.
glm::vec3 rotatedHalfExtent(const glm::mat3& r, glm::vec3 half)
{
    glm::vec3 extent(0.0f);
    for (int col = 0; col < 3; ++col) extent += glm::abs(r[col]) * half[col];
    return extent;
}

} // namespace

void GpuEntityPool::worldBounds(glm::ivec3 size, glm::vec3 position, glm::quat rotation, glm::vec3& lo, glm::vec3& hi)
{
    glm::vec3 extent = rotatedHalfExtent(glm::mat3_cast(rotation), glm::vec3(size) * 0.5f);
    // A hair of slack so float error in the shader's box test never culls a touching ray.
    extent += glm::vec3(1e-3f) + 1e-5f * glm::abs(position);
    lo = position - extent;
    hi = position + extent;
}

void GpuEntityPool::solidWorldBounds(glm::ivec3 size, const EntitySolidBounds& solid, glm::vec3 position, glm::quat rotation,
                                     glm::vec3& lo, glm::vec3& hi)
{
    if (solid.empty()) {
        worldBounds(size, position, rotation, lo, hi);
        return;
    }
    glm::mat3 r = glm::mat3_cast(rotation);
    // The solid box and the sphere share their centre.
    glm::vec3 centre = r * (solid.centre - glm::vec3(size) * 0.5f) + position;
    glm::vec3 extent = glm::min(rotatedHalfExtent(r, glm::vec3(solid.hi - solid.lo) * 0.5f), glm::vec3(solid.radius));
    extent += glm::vec3(1e-3f) + 1e-5f * (glm::abs(position) + glm::vec3(size));
    lo = centre - extent;
    hi = centre + extent;
}

GpuEntityPool::Handle GpuEntityPool::add(const VoxelVolume& volume)
{
    glm::ivec3 size = volume.size();
    require(size.x >= 1 && size.y >= 1 && size.z >= 1 && size.x <= 1024 && size.y <= 1024 && size.z <= 1024,
            concat("entity volume ", size.x, "x", size.y, "x", size.z, " outside 1..1024 per axis"));
    Handle handle;
    if (!freeHandles_.empty()) {
        handle = freeHandles_.back();
        freeHandles_.pop_back();
    } else {
        require(slots_.size() < desc_.maxEntities, concat("entity pool: more than ", desc_.maxEntities, " entities"));
        handle = Handle(slots_.size());
        slots_.emplace_back();
    }
    Slot& slot = slots_[handle];
    slot.layout = CountOctreeLayout(size, desc_.leafSize);
    require(slot.layout.levelCount() <= ENTITY_MAX_LEVELS, "entity volume: too many octree levels");
    uint64_t voxelUnits = (volume.voxelCount() + kVoxelUnit - 1) / kVoxelUnit;
    auto voxels = voxelAllocator_.allocate(uint32_t(voxelUnits));
    auto counts = voxels ? countAllocator_.allocate(uint32_t(slot.layout.totalCells())) : std::nullopt;
    if (!voxels || !counts) {
        if (voxels) voxelAllocator_.release(*voxels);
        freeHandles_.push_back(handle);
        throw Error(concat("entity pool full: no room for a ", size.x, "x", size.y, "x", size.z, " volume (",
                           voxelAllocator_.freeUnits() * kVoxelUnit, " voxel bytes free, largest block ",
                           voxelAllocator_.largestFreeBlock() * kVoxelUnit, ")"));
    }
    slot.used = true;
    slot.size = size;
    slot.voxels = *voxels;
    slot.counts = *counts;
    slot.position = glm::vec3(size) * 0.5f;
    slot.rotation = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
    ++liveCount_;
    queueVolume(handle, volume);
    return handle;
}

void GpuEntityPool::update(Handle handle, const VoxelVolume& volume)
{
    require(valid(handle), "entity pool: update of a removed entity");
    require(volume.size() == slots_[handle].size, "entity pool: update must keep the volume size");
    queueVolume(handle, volume);
}

void GpuEntityPool::remove(Handle handle)
{
    require(valid(handle), "entity pool: remove of a removed entity");
    Slot& slot = slots_[handle];
    voxelAllocator_.release(slot.voxels);
    countAllocator_.release(slot.counts);
    slot.used = false;
    freeHandles_.push_back(handle);
    --liveCount_;
}

void GpuEntityPool::setTransform(Handle handle, glm::vec3 position, glm::quat rotation)
{
    require(valid(handle), "entity pool: transform of a removed entity");
    slots_[handle].position = position;
    slots_[handle].rotation = glm::normalize(rotation);
}

void GpuEntityPool::queueVolume(Handle handle, const VoxelVolume& volume)
{
    Slot& slot = slots_[handle];
    PendingUpload voxels{&voxels_, VkDeviceSize(slot.voxels.offset) * kVoxelUnit, {}};
    voxels.bytes.assign(volume.data().begin(), volume.data().end());
    voxels.bytes.resize((voxels.bytes.size() + 3) & ~size_t(3), 0);
    pending_.push_back(std::move(voxels));
    CountOctree octree(volume.size(), desc_.leafSize);
    octree.build(volume);
    slot.startLevel = entityStartLevel(octree);
    slot.solid = entitySolidBounds(volume);
    PendingUpload counts{&counts_, VkDeviceSize(slot.counts.offset) * sizeof(uint32_t), {}};
    counts.bytes.resize(octree.memoryBytes());
    std::memcpy(counts.bytes.data(), octree.counts().data(), counts.bytes.size());
    pending_.push_back(std::move(counts));
}

gpu::EntityRecord GpuEntityPool::record(const Slot& slot) const
{
    gpu::EntityRecord r{};
    glm::mat3 rot = glm::mat3_cast(slot.rotation); // column-major: rot[c][r]
    glm::mat3 inv = glm::transpose(rot);
    glm::vec3 t = -(inv * slot.position) + glm::vec3(slot.size) * 0.5f;
    for (int row = 0; row < 3; ++row) {
        r.worldToLocal[row] = glm::vec4(inv[0][row], inv[1][row], inv[2][row], t[row]);
        r.localToWorld[row] = glm::vec4(rot[0][row], rot[1][row], rot[2][row], 0.0f);
    }
    r.size = glm::ivec4(slot.size, slot.layout.levelCount());
    r.data = glm::ivec4(int(slot.voxels.offset * kVoxelUnit), int(slot.counts.offset), slot.layout.leafShift(), slot.startLevel);
    for (int l = 0; l < slot.layout.levelCount(); ++l) r.levelOffsets[l / 4][l % 4] = int(slot.layout.levelOffset(l));
    r.bounds = glm::vec4(slot.solid.centre, slot.solid.radius);
    return r;
}

void GpuEntityPool::commit()
{
    // Records for every slot (unused ones are never referenced), BVH over live entities.
    frameRecords_.assign(slots_.size(), gpu::EntityRecord{});
    bvhBoxes_.clear();
    for (size_t i = 0; i < slots_.size(); ++i) {
        if (!slots_[i].used) continue;
        frameRecords_[i] = record(slots_[i]);
        EntityBox box{};
        box.id = int(i);
        solidWorldBounds(slots_[i].size, slots_[i].solid, slots_[i].position, slots_[i].rotation, box.lo, box.hi);
        bvhBoxes_.push_back(box);
    }
    bvhBuilder_.build(bvhBoxes_, bvh_);
    require(bvh_.nodes.size() * sizeof(gpu::BvhNode) <= bvhNodes_.size(), "entity pool: BVH larger than its buffer");

    auto queue = [&](const gpu::Buffer& buffer, const void* data, size_t bytes) {
        if (bytes == 0) return;
        PendingUpload p{&buffer, 0, std::vector<uint8_t>(bytes)};
        std::memcpy(p.bytes.data(), data, bytes);
        pending_.push_back(std::move(p));
    };
    queue(records_, frameRecords_.data(), frameRecords_.size() * sizeof(gpu::EntityRecord));
    queue(bvhNodes_, bvh_.nodes.data(), bvh_.nodes.size() * sizeof(gpu::BvhNode));
    queue(bvhEntities_, bvh_.entities.data(), bvh_.entities.size() * sizeof(int));

    // One staging buffer and one submit for everything queued.
    size_t total = 0;
    for (const auto& p : pending_) total += p.bytes.size();
    if (total == 0) return;
    gpu::Buffer staging(context_, {total, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, gpu::MemoryUsage::HostVisible, "entity staging"});
    size_t at = 0;
    for (const auto& p : pending_) {
        std::memcpy(static_cast<uint8_t*>(staging.mapped()) + at, p.bytes.data(), p.bytes.size());
        at += p.bytes.size();
    }
    context_.submitAndWait([&](VkCommandBuffer cmd) {
        size_t from = 0;
        for (const auto& p : pending_) {
            VkBufferCopy copy{from, p.offset, p.bytes.size()};
            vkCmdCopyBuffer(cmd, staging.handle(), p.buffer->handle(), 1, &copy);
            from += p.bytes.size();
        }
    });
    pending_.clear();
}

} // namespace voxel
