// CPU reference of the voxel edit commands: which voxels an edit covers and what they hold after it.
// GPU edit passes must reproduce these formulas bit for bit (see "Coverage formulas" below), so that
// the CPU reference and the GPU agree on every voxel, boundary voxels included.
#include "grid/edit_command.h"

// The coverage tests below must round exactly as specified: no fused multiply-add, whatever -march.
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include <algorithm>
#include <cmath>

namespace voxel {

// Coverage formulas (the contract for every implementation, CPU or GPU)
// --------------------------------------------------------------------
// All tests run in IEEE double precision, without fused multiply-add (GLSL: `precise double`, or
// an exactly equivalent integer form), on the float inputs widened to double:
//
//   voxel centre      pc = (double(i) + 0.5, double(j) + 0.5, double(k) + 0.5)
//   dot(a, b)         = (a.x * b.x + a.y * b.y) + a.z * b.z          (this order of additions)
//   radius            r = double(edit.radius); r < 0 (or NaN) covers nothing
//
//   set               (i,j,k) == at
//   box               min <= (i,j,k) < max on every axis (half-open, integers)
//   sphere, paint     d = pc - double(center);  covered iff dot(d, d) <= r * r
//   capsule           a = double(from), b = double(to), ab = b - a, len2 = dot(ab, ab)
//                     t = len2 > 0 ? clamp(dot(pc - a, ab) / len2, 0, 1) : 0
//                     d = pc - (a + t * ab);  covered iff dot(d, d) <= r * r
//
// Results: set writes `material` (0 clears); fills write `material` over whatever was there;
// carves write 0; paint writes `material` only where the voxel was already solid.
// Every edit is clipped to the volume: voxels outside [0, size) are never touched.

namespace {

struct DVec3 {
    double x, y, z;
};

DVec3 widen(glm::vec3 v) { return {double(v.x), double(v.y), double(v.z)}; }
DVec3 voxelCentre(glm::ivec3 p) { return {double(p.x) + 0.5, double(p.y) + 0.5, double(p.z) + 0.5}; }
DVec3 sub(DVec3 a, DVec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double dot(DVec3 a, DVec3 b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }

bool validRadius(double r) { return r >= 0.0 && std::isfinite(r); }

bool sphereCovers(glm::vec3 center, float radius, glm::ivec3 p)
{
    const double r = double(radius);
    if (!validRadius(r)) return false;
    const DVec3 d = sub(voxelCentre(p), widen(center));
    return dot(d, d) <= r * r;
}

bool capsuleCovers(glm::vec3 from, glm::vec3 to, float radius, glm::ivec3 p)
{
    const double r = double(radius);
    if (!validRadius(r)) return false;
    const DVec3 a = widen(from);
    const DVec3 ab = sub(widen(to), a);
    const DVec3 pc = voxelCentre(p);
    const double len2 = dot(ab, ab);
    const double t = len2 > 0.0 ? std::clamp(dot(sub(pc, a), ab) / len2, 0.0, 1.0) : 0.0;
    const DVec3 closest{a.x + t * ab.x, a.y + t * ab.y, a.z + t * ab.z};
    const DVec3 d = sub(pc, closest);
    return dot(d, d) <= r * r;
}

// Voxel index range [lo, hi) on one axis whose centres may lie within [low, high], clamped to
// [0, size). Padded by one voxel each side: the exact test decides, the bounds only have to
// contain every voxel it can accept despite rounding.
void axisRange(double low, double high, int size, int& lo, int& hi)
{
    const double first = std::floor(low - 0.5) - 1.0;
    const double last = std::ceil(high - 0.5) + 2.0;
    lo = int(std::clamp(first, 0.0, double(size)));
    hi = int(std::clamp(last, 0.0, double(size)));
}

VoxelBox clipBox(glm::ivec3 min, glm::ivec3 max, glm::ivec3 size)
{
    return {glm::clamp(min, glm::ivec3(0), size), glm::clamp(max, glm::ivec3(0), size)};
}

} // namespace

VoxelBox editBounds(const EditCommand& edit, glm::ivec3 volumeSize)
{
    switch (edit.op) {
    case EditOp::SetVoxel: {
        if (!glm::all(glm::greaterThanEqual(edit.at, glm::ivec3(0))) || !glm::all(glm::lessThan(edit.at, volumeSize)))
            return {};
        return {edit.at, edit.at + 1};
    }
    case EditOp::FillBox:
    case EditOp::CarveBox:
        return clipBox(edit.min, edit.max, volumeSize);
    case EditOp::FillSphere:
    case EditOp::CarveSphere:
    case EditOp::Paint:
    case EditOp::FillCapsule:
    case EditOp::CarveCapsule: {
        const double r = double(edit.radius);
        if (!validRadius(r)) return {};
        const bool capsule = edit.op == EditOp::FillCapsule || edit.op == EditOp::CarveCapsule;
        const glm::vec3 a = capsule ? edit.from : edit.center;
        const glm::vec3 b = capsule ? edit.to : edit.center;
        VoxelBox box;
        for (int axis = 0; axis < 3; ++axis) {
            const double low = std::min(double(a[axis]), double(b[axis])) - r;
            const double high = std::max(double(a[axis]), double(b[axis])) + r;
            if (!std::isfinite(low) || !std::isfinite(high)) return {};
            axisRange(low, high, volumeSize[axis], box.min[axis], box.max[axis]);
        }
        return box;
    }
    }
    return {};
}

bool editCovers(const EditCommand& edit, glm::ivec3 p)
{
    switch (edit.op) {
    case EditOp::SetVoxel:
        return p == edit.at;
    case EditOp::FillBox:
    case EditOp::CarveBox:
        return glm::all(glm::greaterThanEqual(p, edit.min)) && glm::all(glm::lessThan(p, edit.max));
    case EditOp::FillSphere:
    case EditOp::CarveSphere:
    case EditOp::Paint:
        return sphereCovers(edit.center, edit.radius, p);
    case EditOp::FillCapsule:
    case EditOp::CarveCapsule:
        return capsuleCovers(edit.from, edit.to, edit.radius, p);
    }
    return false;
}

MaterialId editResult(const EditCommand& edit, MaterialId before, glm::ivec3 p)
{
    if (!editCovers(edit, p)) return before;
    switch (edit.op) {
    case EditOp::SetVoxel:
    case EditOp::FillSphere:
    case EditOp::FillBox:
    case EditOp::FillCapsule:
        return edit.material;
    case EditOp::CarveSphere:
    case EditOp::CarveBox:
    case EditOp::CarveCapsule:
        return kEmpty;
    case EditOp::Paint:
        return before == kEmpty ? kEmpty : edit.material;
    }
    return before;
}

int64_t applyEdit(VoxelVolume& volume, const EditCommand& edit)
{
    const VoxelBox box = editBounds(edit, volume.size());
    if (box.empty()) return 0;
    int64_t delta = 0;
    std::vector<MaterialId>& voxels = volume.data();
    if (edit.op == EditOp::FillBox || edit.op == EditOp::CarveBox) {
        // Every voxel in the clipped box gets the same value: fill whole rows.
        const MaterialId value = edit.op == EditOp::FillBox ? edit.material : kEmpty;
        const int64_t rowLength = box.max.x - box.min.x;
        for (int z = box.min.z; z < box.max.z; ++z) {
            for (int y = box.min.y; y < box.max.y; ++y) {
                const auto row = voxels.begin() + ptrdiff_t(volume.index({box.min.x, y, z}));
                const int64_t solidBefore = rowLength - int64_t(std::count(row, row + rowLength, kEmpty));
                delta += (value != kEmpty ? rowLength : 0) - solidBefore;
                std::fill(row, row + rowLength, value);
            }
        }
        return delta;
    }
    for (int z = box.min.z; z < box.max.z; ++z) {
        for (int y = box.min.y; y < box.max.y; ++y) {
            size_t index = volume.index({box.min.x, y, z});
            for (int x = box.min.x; x < box.max.x; ++x, ++index) {
                const MaterialId before = voxels[index];
                const MaterialId after = editResult(edit, before, {x, y, z});
                delta += int64_t(after != kEmpty) - int64_t(before != kEmpty);
                voxels[index] = after;
            }
        }
    }
    return delta;
}

const char* editOpName(EditOp op)
{
    switch (op) {
    case EditOp::SetVoxel: return "set";
    case EditOp::FillSphere: return "fill_sphere";
    case EditOp::CarveSphere: return "carve_sphere";
    case EditOp::FillBox: return "fill_box";
    case EditOp::CarveBox: return "carve_box";
    case EditOp::FillCapsule: return "fill_capsule";
    case EditOp::CarveCapsule: return "carve_capsule";
    case EditOp::Paint: return "paint";
    }
    return "?";
}

EditCommand boxEdit(EditOp op, glm::ivec3 min, glm::ivec3 max, MaterialId material)
{
    EditCommand edit;
    edit.op = op;
    edit.min = min;
    edit.max = max;
    edit.material = material;
    return edit;
}

EditCommand sphereEdit(EditOp op, glm::vec3 center, float radius, MaterialId material)
{
    EditCommand edit;
    edit.op = op;
    edit.center = center;
    edit.radius = radius;
    edit.material = material;
    return edit;
}

EditCommand capsuleEdit(EditOp op, glm::vec3 from, glm::vec3 to, float radius, MaterialId material)
{
    EditCommand edit;
    edit.op = op;
    edit.from = from;
    edit.to = to;
    edit.radius = radius;
    edit.material = material;
    return edit;
}

} // namespace voxel
