// CPU reference traversal in double precision (Amanatides & Woo over every voxel, no acceleration
// structure): the ground truth the GPU raycaster and picks are tested against, and the CPU pick.
#pragma once
#include <limits>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "grid/camera.h"
#include "grid/volume.h"

namespace voxel {

struct CpuHit {
    bool hit = false;
    double t = std::numeric_limits<double>::infinity(); // distance along the unit direction
    glm::ivec3 voxel{0};
    glm::ivec3 normal{0};     // face the ray entered through (outward), or from the direction if it started inside
    MaterialId material = kEmpty;
};

// First solid voxel along o + t*d (d need not be unit; t is then in units of |d|) for t in [0, tMax].
CpuHit traceCpu(const VoxelVolume& volume, glm::dvec3 o, glm::dvec3 d,
                double tMax = std::numeric_limits<double>::infinity());

// An entity volume placed in the world (DESIGN.md: position is where the local AABB centre lands,
// rotation turns about it).
struct CpuEntity {
    const VoxelVolume* volume = nullptr;
    glm::dvec3 position{0.0};
    glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
};

// Closest hit among the world and the entities; `entity` gets the entity index or -1 for the world.
// Each entity is traced in its own local space, in double precision.
CpuHit traceSceneCpu(const VoxelVolume& world, const std::vector<CpuEntity>& entities, glm::dvec3 o, glm::dvec3 d,
                     int* entity = nullptr, double tMax = std::numeric_limits<double>::infinity());

// Per-pixel primary-ray depth for the camera (DESIGN.md convention), +inf on a miss; top row first.
std::vector<double> referenceDepth(const VoxelVolume& volume, const Camera& camera, int width, int height);
std::vector<double> referenceDepth(const VoxelVolume& world, const std::vector<CpuEntity>& entities, const Camera& camera,
                                   int width, int height);

// Exact distance at which the ray enters the axis-aligned box [lo, hi), or +inf if it misses
// (0 if it starts inside). For analytic box-scene tests.
double rayBoxDistance(glm::dvec3 o, glm::dvec3 d, glm::dvec3 lo, glm::dvec3 hi);

} // namespace voxel
