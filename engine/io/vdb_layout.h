// Structural check of a .vdb byte stream, done before any of its bytes reach OpenVDB. OpenVDB's reader
// trusts the counts, lengths and chunk sizes it reads (a bad one means a huge allocation, a heap
// overflow or a leak per loop turn), so this walks the same layout as OpenVDB 10's reader and checks
// every size against the bytes present. Internal to engine/io; no OpenVDB types here.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace voxel::vdb {

// File format versions whose layout the walker knows: 222 (OpenVDB 1.1, per-grid compression and
// node-mask compression) to 224 (OpenVDB 3.3 up to at least 11).
constexpr uint32_t kMinFileVersion = 222;
constexpr uint32_t kMaxFileVersion = 224;
constexpr int64_t kVdbMagic = 0x56444220;

struct MetaEntry {
    std::string name;
    std::string type;
    std::string_view value; // raw bytes, little endian
};

enum class TreeKind { Standard, Bool, Mask };

struct GridLayout {
    int index = 0;
    std::string uniqueName;      // as stored, may carry "\x1e<n>"
    std::string name;            // suffix stripped
    std::string storedType;      // as stored, may end in "_HalfFloat"
    std::string type;            // without the half suffix, e.g. "Tree_float_5_4_3"
    std::string valueType;       // "float", ... parsed from the type name (empty if unparsable)
    bool halfFloat = false;
    std::string instanceParent;  // unique name of the grid whose tree this one shares, or empty
    uint32_t compression = 0;    // io::COMPRESS_* flags
    std::vector<MetaEntry> metadata;
    std::string_view transform;  // map type string and map bytes, as stored
    std::string_view tree;       // topology and buffers as stored; empty for instances and skipped grids
    bool treeChecked = false;    // the tree's layout was walked and found sound
    bool pointGrid = false;
    std::string unsupported;     // why the tree cannot be read (point grids, unknown tree types)
    size_t begin = 0, end = 0;   // byte range of the descriptor and grid data
};

struct FileLayout {
    uint32_t fileVersion = 0;
    uint32_t libraryMajor = 0, libraryMinor = 0;
    bool hasGridOffsets = false;
    std::string_view header;     // magic through UUID
    std::vector<MetaEntry> metadata;
    std::vector<GridLayout> grids;
};

// True when bytes start with the VDB magic number.
bool hasVdbMagic(std::string_view bytes);

// Throws Error("<name>: ...") for anything that is not a well-formed VDB stream. The views in the
// result point into `bytes`.
FileLayout parseLayout(std::string_view bytes, const std::string& name);

// A minimal VDB stream with only grid `index` (and its instance parent): empty file metadata, and the
// grid's metadata reduced to the value types whose reading is plain (numbers, vectors, matrices,
// strings). Everything in it has passed parseLayout, so it is safe to hand to OpenVDB.
std::string isolateGrid(const FileLayout& layout, int index);

std::string compressionName(uint32_t flags);

std::optional<std::string> metaString(const std::vector<MetaEntry>& meta, std::string_view name);
std::optional<int64_t> metaInt64(const std::vector<MetaEntry>& meta, std::string_view name);
std::optional<glm::ivec3> metaVec3i(const std::vector<MetaEntry>& meta, std::string_view name);

} // namespace voxel::vdb
