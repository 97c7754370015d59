// One voxel edit (set, fill/carve sphere, box, capsule, paint) with the exact coverage rules of
// DESIGN.md. The same struct feeds the CPU reference (applyEdit) and the GPU edit passes.
#pragma once
#include <string>

#include <glm/glm.hpp>

#include "grid/volume.h"

namespace voxel {

// An edit at a frame of a scene's timeline, of the world or of an entity.
struct EditDesc {
    int frame = 0;
    std::string target;                    // empty: the world; else an entity name
    EditCommand command;
};

// Voxels the edit may touch, clipped to [0, volumeSize); empty box (min >= max) if none.
struct VoxelBox {
    glm::ivec3 min{0}, max{0};
    bool empty() const { return min.x >= max.x || min.y >= max.y || min.z >= max.z; }
};
VoxelBox editBounds(const EditCommand& edit, glm::ivec3 volumeSize);

// Whether the edit covers voxel p (ignoring volume bounds).
bool editCovers(const EditCommand& edit, glm::ivec3 p);

// The material voxel p holds after the edit, given what it held before.
MaterialId editResult(const EditCommand& edit, MaterialId before, glm::ivec3 p);

// CPU reference: applies the edit to the volume, clipped; returns the change in solid voxel count.
int64_t applyEdit(VoxelVolume& volume, const EditCommand& edit);

const char* editOpName(EditOp op);

// Commands of one shape, for code that builds edits (tools, tests, generators).
EditCommand boxEdit(EditOp op, glm::ivec3 min, glm::ivec3 max, MaterialId material = 0);
EditCommand sphereEdit(EditOp op, glm::vec3 center, float radius, MaterialId material = 0);
EditCommand capsuleEdit(EditOp op, glm::vec3 from, glm::vec3 to, float radius, MaterialId material = 0);

} // namespace voxel
