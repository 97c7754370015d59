// OpenVDB import: inspect the grids of a .vdb file and turn one of them into a dense VoxelVolume.
// No OpenVDB type appears here, so every part of the engine (and builds without OpenVDB, where each
// call throws) can use it. Semantics, limits and fragilities: docs/vdb-import.md.
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "core/error.h"
#include "grid/volume.h"

namespace voxel {

// What one grid of a .vdb file holds. The figures are the ones `vdb_print -l -m` prints.
struct VdbGridInfo {
    int index = 0;               // position in the file (what --grid INDEX selects)
    std::string name;            // grid name; OpenVDB's "\x1e<n>" de-duplication suffix removed
    std::string uniqueName;      // name as `vdb_print` would address a duplicate: "density[1]"
    std::string treeType;        // stored type, e.g. "Tree_float_5_4_3"
    std::string valueType;       // "float", "double", "int32", "bool", "mask", "vec3s", "ptdataidx32", ...
    std::string gridClass;       // "level set", "fog volume", "staggered" or "unknown"
    bool halfFloat = false;      // values stored as 16-bit halves
    std::string compression;     // "blosc + active values", "zip + active values", "none", ...
    bool empty = true;           // no active voxels (bbox fields are then 0)
    glm::ivec3 bboxMin{0};       // inclusive index-space bounds of the active voxels
    glm::ivec3 bboxMax{0};
    uint64_t activeVoxels = 0;   // active voxels, tiles counted by the voxels they cover
    uint64_t activeTiles = 0;
    bool countsFromMetadata = false; // point grids: figures from the file_* metadata, tree not read
    glm::dvec3 voxelSize{1.0};   // world units per voxel along each index axis
    bool linearTransform = true; // false for frustum maps (indexToWorld is then the map's linear part)
    glm::dmat4 indexToWorld{1.0};// column-vector convention: world = indexToWorld * (i, j, k, 1)
    std::string transform;       // map type and matrix in words
    bool importable = false;
    std::string skipReason;      // why not, when importable is false
};

struct VdbFileInfo {
    uint32_t fileVersion = 0;        // VDB file format version (222 = OpenVDB 1.x ... 224 = 3.3 and later)
    std::string libraryVersion;      // library that wrote the file, "10.0"
    std::string creator;             // the file's "creator" metadata, if any
    std::vector<VdbGridInfo> grids;
};

// How voxels of the grid become solid.
enum class VdbSolidRule {
    Auto,     // level set class -> LevelSet, fog volume class -> Fog, vectors with a threshold -> Fog, else Active
    LevelSet, // value < 0, whether active or not (inactive interior tiles included)
    Fog,      // value (vector: its length) > threshold, whether active or not
    Active,   // the voxel (or the tile covering it) is active
};

struct VdbImportOptions {
    std::string grid;            // grid name, unique name ("density[1]") or index; empty = first importable
    double voxelSize = 0.0;      // engine voxel edge in the file's world units; 0 = the grid's own (smallest axis)
    VdbSolidRule rule = VdbSolidRule::Auto;
    float fogThreshold = 0.01f;  // Fog rule: solid where value > threshold
    float vectorThreshold = -1.0f; // vector grids under Auto: >= 0 means Fog with this threshold, < 0 Active
    MaterialId material = 1;     // material of every solid voxel ...
    // ... unless ranges are given: a solid voxel whose value v satisfies v >= key gets the material of the
    // largest such key (values below every key keep `material`). Vectors use their length, bools 1.
    std::vector<std::pair<float, MaterialId>> materialRanges;
    uint64_t maxVoxels = uint64_t(1) << 30; // refuse dense results bigger than this many voxels (bytes)
    int threads = 0;             // 0 = all hardware threads
    std::function<void(float)> progress; // fraction done in [0,1], called from the calling thread
};

struct VdbImportResult {
    VoxelVolume volume;          // cropped to the solid voxels
    glm::ivec3 indexOffset{0};   // lattice index of volume voxel (0,0,0): the grid's own index space when
                                 // copied directly, else the resampling lattice (centres at origin + s * n)
    glm::dvec3 worldOrigin{0.0}; // world position (file units) of the minimum corner of voxel (0,0,0)
    double voxelSize = 1.0;      // world units per engine voxel
    std::string gridName;
    int gridIndex = 0;
    VdbSolidRule rule = VdbSolidRule::Auto; // the rule actually applied
    bool resampled = false;      // false when the grid's voxels were copied one to one
    uint64_t solidVoxels = 0;
};

// True when OpenVDB support is compiled in.
bool vdbSupported();
// True when the file starts with the VDB magic number (works in every build).
bool isVdbFile(const std::filesystem::path& file);

// Inspect every grid. Throws Error("<file>: <reason>") for anything that is not a readable VDB file.
VdbFileInfo inspectVdbFile(const std::filesystem::path& file);
std::vector<VdbGridInfo> inspectVdb(const std::filesystem::path& file);

// Import one grid. Throws Error for bad files, unknown or unimportable grids, empty results and
// results over options.maxVoxels (the message names the size it would need).
VdbImportResult importVdb(const std::filesystem::path& file, const VdbImportOptions& options = {});

// The same on bytes already in memory; `name` is what error messages call them.
VdbFileInfo inspectVdbBytes(std::string_view bytes, const std::string& name);
VdbImportResult importVdbBytes(std::string_view bytes, const std::string& name, const VdbImportOptions& options = {});

inline const char* vdbSolidRuleName(VdbSolidRule rule)
{
    switch (rule) {
    case VdbSolidRule::LevelSet: return "levelset";
    case VdbSolidRule::Fog: return "fog";
    case VdbSolidRule::Active: return "active";
    default: return "auto";
    }
}

// Parses "auto", "levelset", "fog" or "active"; throws Error naming the bad value.
inline VdbSolidRule parseVdbSolidRule(const std::string& text)
{
    for (VdbSolidRule rule : {VdbSolidRule::Auto, VdbSolidRule::LevelSet, VdbSolidRule::Fog, VdbSolidRule::Active})
        if (text == vdbSolidRuleName(rule)) return rule;
    throw Error("unknown solid rule '" + text + "' (expected auto, levelset, fog or active)");
}

// Import throughput against OpenVDB's tools::copyToDense on the same in-memory level set sphere, on one
// and two threads, plus the whole file-to-volume import (see tools/bench_import.cpp).
struct VdbBenchFigure {
    std::string name;
    double value = 0.0;
    std::string unit;
    std::string detail;
};
std::vector<VdbBenchFigure> benchVdbImport(bool quick);

} // namespace voxel
