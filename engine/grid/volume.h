// The CPU voxel volume: a dense grid of one material byte per voxel (0 = empty) and the material
// palette. Voxel (x,y,z) is stored at x + size.x * (y + size.y * z), the same order as a Vulkan 3D
// image, so uploads and readbacks are plain copies.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "voxel/types.h"

namespace voxel {

struct Palette {
    std::array<Material, 256> materials{};
};

class VoxelVolume {
public:
    VoxelVolume() = default;
    explicit VoxelVolume(glm::ivec3 size, MaterialId fill = kEmpty);

    glm::ivec3 size() const { return size_; }
    uint64_t voxelCount() const { return uint64_t(size_.x) * uint64_t(size_.y) * uint64_t(size_.z); }
    bool contains(glm::ivec3 p) const
    {
        return p.x >= 0 && p.y >= 0 && p.z >= 0 && p.x < size_.x && p.y < size_.y && p.z < size_.z;
    }
    size_t index(glm::ivec3 p) const { return size_t(p.x) + size_t(size_.x) * (size_t(p.y) + size_t(size_.y) * size_t(p.z)); }

    MaterialId at(glm::ivec3 p) const { return voxels_[index(p)]; }
    // Out-of-volume reads are empty: lets traversal and neighbourhood code skip bounds checks.
    MaterialId atOrEmpty(glm::ivec3 p) const { return contains(p) ? voxels_[index(p)] : kEmpty; }
    void set(glm::ivec3 p, MaterialId m) { voxels_[index(p)] = m; }

    uint64_t solidCount() const;

    const std::vector<MaterialId>& data() const { return voxels_; }
    std::vector<MaterialId>& data() { return voxels_; }

private:
    glm::ivec3 size_{0};
    std::vector<MaterialId> voxels_;
};

// Largest edge and total voxel count a volume may have before we refuse it as absurd input.
constexpr int kMaxVolumeEdge = 16384;
constexpr uint64_t kMaxVolumeVoxels = uint64_t(4) << 30; // 4 Gi voxels = 4 GiB of materials

// Throws voxel::Error naming `what` if size is not a sane volume size.
void checkVolumeSize(glm::ivec3 size, const char* what);

} // namespace voxel
