// Walks a .vdb byte stream the way OpenVDB 10's io::Stream reads it (header, metadata, grid
// descriptors, transforms, tree topology, leaf buffers) and checks every count, length and chunk header
// against the bytes actually there, without allocating per node. Mirrors Archive::readHeader,
// GridDescriptor::read, MetaMap::readMeta, Transform::read, RootNode/InternalNode/LeafNode::readTopology
// and readBuffers, and io::readCompressedValues; see docs/vdb-import.md for why.
#include "io/vdb_layout.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <tuple>

#include <blosc.h>

#include "core/error.h"
#include "core/log.h"

namespace voxel::vdb {
namespace {

static_assert(std::endian::native == std::endian::little, "the VDB walker reads little-endian values in place");

// io::COMPRESS_* flags (openvdb/io/Compression.h).
constexpr uint32_t kCompressZip = 0x1, kCompressActiveMask = 0x2, kCompressBlosc = 0x4;

// The per-node flag io::readCompressedValues reads first (openvdb/io/Compression.h).
enum : int8_t {
    kNoMaskOrInactiveVals = 0,
    kNoMaskAndMinusBg = 1,
    kNoMaskAndOneInactiveVal = 2,
    kMaskAndNoInactiveVals = 3,
    kMaskAndOneInactiveVal = 4,
    kMaskAndTwoInactiveVals = 5,
    kNoMaskAndAllVals = 6,
};

// Node sizes of the only tree configuration OpenVDB registers: Root -> Internal<5> -> Internal<4> -> Leaf<3>.
constexpr uint32_t kLeafVoxels = 512, kNode4Slots = 4096, kNode5Slots = 32768;
constexpr size_t kLeafMaskBytes = kLeafVoxels / 8, kNode4MaskBytes = kNode4Slots / 8, kNode5MaskBytes = kNode5Slots / 8;
constexpr int kRootChildLog2 = 12; // a root child spans 4096 voxels per axis
// Root keys are kept well inside int32 so that OpenVDB's bounding-box arithmetic cannot overflow.
constexpr int64_t kMaxRootCoord = int64_t(1) << 30;

struct ValueCodec {
    const char* name;
    size_t size;     // sizeof(ValueType)
    size_t halfSize; // size when saved as half float; 0 if the type has no half form
    TreeKind kind;
};

constexpr std::array<ValueCodec, 9> kCodecs{{
    {"float", 4, 2, TreeKind::Standard},
    {"double", 8, 2, TreeKind::Standard},
    {"int32", 4, 0, TreeKind::Standard},
    {"int64", 8, 0, TreeKind::Standard},
    {"bool", 1, 0, TreeKind::Bool},
    {"mask", 1, 0, TreeKind::Mask},
    {"vec3s", 12, 6, TreeKind::Standard},
    {"vec3d", 24, 6, TreeKind::Standard},
    {"vec3i", 12, 0, TreeKind::Standard},
}};

const ValueCodec* findCodec(std::string_view valueType)
{
    for (const ValueCodec& codec : kCodecs)
        if (valueType == codec.name) return &codec;
    return nullptr;
}

bool isPointValueType(std::string_view valueType)
{
    return valueType.rfind("ptdataidx", 0) == 0 || valueType.rfind("ptidx", 0) == 0;
}

// "Tree_float_5_4_3" -> "float"; empty when the name has another shape.
std::string treeValueType(const std::string& type)
{
    const std::string prefix = "Tree_", suffix = "_5_4_3";
    if (type.size() <= prefix.size() + suffix.size() || type.compare(0, prefix.size(), prefix) != 0 ||
        type.compare(type.size() - suffix.size(), suffix.size(), suffix) != 0)
        return {};
    return type.substr(prefix.size(), type.size() - prefix.size() - suffix.size());
}

// Sizes of the metadata types whose readValue reads a fixed number of bytes (TypedMetadata<T>).
std::optional<uint32_t> fixedMetaSize(std::string_view type)
{
    static constexpr std::pair<std::string_view, uint32_t> sizes[] = {
        {"bool", 1},   {"int32", 4},  {"int64", 8},  {"float", 4},  {"double", 8}, {"vec2i", 8},
        {"vec2s", 8},  {"vec2d", 16}, {"vec3i", 12}, {"vec3s", 12}, {"vec3d", 24}, {"vec4i", 16},
        {"vec4s", 16}, {"vec4d", 32}, {"mat4s", 64}, {"mat4d", 128},
    };
    for (const auto& [name, size] : sizes)
        if (type == name) return size;
    return std::nullopt;
}

class Reader {
public:
    Reader(std::string_view bytes, const std::string& name) : bytes_(bytes), name_(name) {}

    size_t pos() const { return pos_; }
    size_t left() const { return bytes_.size() - pos_; }
    std::string_view bytes() const { return bytes_; }
    void seek(size_t pos) { pos_ = pos; }

    std::string_view take(uint64_t count, const char* what)
    {
        if (count > left())
            throw Error(concat(name_, ": truncated or corrupt VDB data: ", what, " needs ", count, " bytes at offset ",
                               pos_, ", only ", left(), " left", where()));
        std::string_view view = bytes_.substr(pos_, size_t(count));
        pos_ += size_t(count);
        return view;
    }
    void skip(uint64_t count, const char* what) { take(count, what); }

    template <typename T>
    T get(const char* what)
    {
        T value;
        std::memcpy(&value, take(sizeof(T), what).data(), sizeof(T));
        return value;
    }

    std::string str(const char* what)
    {
        const uint32_t size = get<uint32_t>(what);
        return std::string(take(size, what));
    }

    // A count read from the file that the remaining bytes cannot hold: a cut-off file or a bad count.
    void requireRoom(uint64_t count, uint64_t minBytesEach, const char* what)
    {
        const uint64_t needed = count * minBytesEach; // counts are 32-bit, sizes small: no overflow
        if (needed > left())
            throw Error(concat(name_, ": truncated or corrupt VDB data: ", count, " ", what, " need at least ", needed,
                               " bytes at offset ", pos_, ", only ", left(), " left", where()));
    }

    [[noreturn]] void corrupt(const std::string& why) const
    {
        throw Error(concat(name_, ": corrupt VDB data: ", why, where()));
    }

    const std::string& name() const { return name_; }
    std::string context;

private:
    std::string where() const { return context.empty() ? std::string() : " (" + context + ")"; }

    std::string_view bytes_;
    const std::string& name_;
    size_t pos_ = 0;
};

uint64_t popcount(std::string_view mask)
{
    uint64_t count = 0;
    for (size_t i = 0; i + 8 <= mask.size(); i += 8) {
        uint64_t word;
        std::memcpy(&word, mask.data() + i, 8);
        count += uint64_t(std::popcount(word));
    }
    return count;
}

// Calls f(bitIndex) for every set bit in ascending order, as NodeMask::beginOn() visits them.
template <typename F>
void forEachSetBit(std::string_view mask, F&& f)
{
    for (size_t i = 0; i + 8 <= mask.size(); i += 8) {
        uint64_t word;
        std::memcpy(&word, mask.data() + i, 8);
        while (word) {
            const int bit = std::countr_zero(word);
            f(uint32_t(i * 8 + size_t(bit)));
            word &= word - 1;
        }
    }
}

std::vector<MetaEntry> readMetaMap(Reader& r)
{
    const uint32_t count = r.get<uint32_t>("metadata count");
    // Each entry takes at least its three 4-byte length fields.
    r.requireRoom(count, 12, "metadata entries");
    std::vector<MetaEntry> entries;
    entries.reserve(count);
    for (uint32_t i = 0; i < count; ++i) {
        MetaEntry entry;
        entry.name = r.str("metadata name");
        entry.type = r.str("metadata type name");
        const uint32_t size = r.get<uint32_t>("metadata size");
        entry.value = r.take(size, "metadata value");
        if (const auto expected = fixedMetaSize(entry.type); expected && *expected != size)
            r.corrupt(concat("metadata '", entry.name, "' of type ", entry.type, " holds ", size, " bytes, expected ",
                             *expected));
        entries.push_back(std::move(entry));
    }
    return entries;
}

// Byte sizes of math::MapBase::read for the linear maps (openvdb/math/Maps.h).
std::optional<size_t> linearMapSize(std::string_view type)
{
    if (type == "AffineMap" || type == "UnitaryMap") return 128;                         // Mat4d
    if (type == "ScaleMap" || type == "UniformScaleMap") return 5 * 24;                  // five Vec3d
    if (type == "TranslationMap") return 24;                                             // Vec3d
    if (type == "ScaleTranslateMap" || type == "UniformScaleTranslateMap") return 6 * 24; // six Vec3d
    return std::nullopt;
}

std::string_view readTransform(Reader& r)
{
    const size_t start = r.pos();
    const std::string type = r.str("transform map type");
    if (const auto size = linearMapSize(type)) {
        r.skip(*size, "transform map");
    } else if (type == "NonlinearFrustumMap") {
        r.skip(6 * 8 + 8 + 8, "frustum map"); // BBoxd, taper, depth
        const std::string second = r.str("frustum second map type");
        const auto secondSize = linearMapSize(second);
        if (!secondSize) r.corrupt(concat("frustum map with unknown second map '", second, "'"));
        r.skip(*secondSize, "frustum second map");
    } else {
        r.corrupt(concat("unknown transform map type '", type, "'"));
    }
    return r.bytes().substr(start, r.pos() - start);
}

// Checks one tree (Tree::readTopology then Tree::readBuffers) and leaves the reader after it.
class TreeWalker {
public:
    TreeWalker(Reader& r, uint32_t compression, const ValueCodec& codec, bool halfFloat)
        : r_(r), compression_(compression), codec_(codec), half_(halfFloat && codec.halfSize != 0)
    {
    }

    void walk()
    {
        topology();
        buffers();
    }

    // Rough bytes OpenVDB will allocate for the nodes (each internal slot is a union of a child pointer
    // and a value).
    uint64_t memoryEstimate() const
    {
        const uint64_t slot = std::max<uint64_t>(8, codec_.size);
        uint64_t bytes = 0;
        for (const Node5& n5 : roots_) {
            bytes += kNode5Slots * slot + 2 * kNode5MaskBytes;
            for (const Node4& n4 : n5.children)
                bytes += kNode4Slots * slot + 2 * kNode4MaskBytes + n4.leaves.size() * (kLeafVoxels * codec_.size + 128);
        }
        return bytes;
    }

private:
    struct Node4 {
        uint32_t slot = 0;
        std::vector<uint16_t> leaves;
    };
    struct Node5 {
        std::array<int32_t, 3> origin{};
        std::vector<Node4> children;
    };

    void topology()
    {
        r_.context = context_ + ", tree topology";
        // Every writer since OpenVDB 1.0 stores 1; OpenVDB itself only prints a warning for other values.
        const int32_t bufferCount = r_.get<int32_t>("buffer count");
        if (bufferCount != 1) r_.corrupt(concat("tree buffer count ", bufferCount, " (always 1)"));
        values(r_.take(codec_.size, "background value"));
        const uint32_t numTiles = r_.get<uint32_t>("root tile count");
        const uint32_t numChildren = r_.get<uint32_t>("root child count");
        if (numTiles == 0 && numChildren == 0) return;
        r_.requireRoom(numTiles, 12 + codec_.size + 1, "root tiles");
        r_.requireRoom(numChildren, 12 + 2 * kNode5MaskBytes + 1, "root children");

        std::vector<std::array<int32_t, 3>> keys;
        keys.reserve(size_t(numTiles) + numChildren);
        for (uint32_t i = 0; i < numTiles; ++i) {
            keys.push_back(rootKey());
            values(r_.take(codec_.size, "root tile value"));
            // Read by OpenVDB straight into a bool: any byte but 0 or 1 is undefined behaviour.
            if (uint8_t(r_.take(1, "root tile state")[0]) > 1) r_.corrupt("root tile active flag is neither 0 nor 1");
        }
        roots_.reserve(numChildren);
        for (uint32_t i = 0; i < numChildren; ++i) {
            Node5 n5;
            n5.origin = rootKey();
            keys.push_back(n5.origin);
            const std::string_view childMask = r_.take(kNode5MaskBytes, "internal node child mask");
            const std::string_view valueMask = r_.take(kNode5MaskBytes, "internal node value mask");
            compressedValues(kNode5Slots, popcount(valueMask), kNode5MaskBytes);
            forEachSetBit(childMask, [&](uint32_t slot) {
                Node4 n4;
                n4.slot = slot;
                const std::string_view childMask4 = r_.take(kNode4MaskBytes, "internal node child mask");
                const std::string_view valueMask4 = r_.take(kNode4MaskBytes, "internal node value mask");
                compressedValues(kNode4Slots, popcount(valueMask4), kNode4MaskBytes);
                forEachSetBit(childMask4, [&](uint32_t leafSlot) {
                    r_.skip(kLeafMaskBytes, "leaf topology");
                    n4.leaves.push_back(uint16_t(leafSlot));
                });
                n5.children.push_back(std::move(n4));
            });
            roots_.push_back(std::move(n5));
        }
        // RootNode keeps its table in a std::map: a repeated key would silently replace (and leak) a node.
        std::sort(keys.begin(), keys.end());
        if (std::adjacent_find(keys.begin(), keys.end()) != keys.end())
            r_.corrupt("two root nodes share one coordinate");
        // RootNode::readBuffers visits children in map (coordinate) order, not file order.
        std::sort(roots_.begin(), roots_.end(), [](const Node5& a, const Node5& b) { return a.origin < b.origin; });
    }

    void buffers()
    {
        r_.context = context_ + ", leaf buffers";
        for (const Node5& n5 : roots_) {
            for (const Node4& n4 : n5.children) {
                for (uint16_t leafSlot : n4.leaves) {
                    switch (codec_.kind) {
                    case TreeKind::Standard: {
                        const std::string_view mask = r_.take(kLeafMaskBytes, "leaf value mask");
                        compressedValues(kLeafVoxels, popcount(mask), kLeafMaskBytes);
                        break;
                    }
                    case TreeKind::Bool:
                        r_.skip(kLeafMaskBytes, "leaf value mask");
                        checkLeafOrigin(n5, n4.slot, leafSlot);
                        r_.skip(kLeafMaskBytes, "leaf values");
                        break;
                    case TreeKind::Mask:
                        r_.skip(kLeafMaskBytes, "leaf mask");
                        checkLeafOrigin(n5, n4.slot, leafSlot);
                        break;
                    }
                }
            }
        }
    }

    std::array<int32_t, 3> rootKey()
    {
        std::array<int32_t, 3> key{};
        for (int32_t& c : key) {
            c = r_.get<int32_t>("root node coordinate");
            if ((c & ((1 << kRootChildLog2) - 1)) != 0 || c < -kMaxRootCoord || c >= kMaxRootCoord)
                r_.corrupt(concat("root node coordinate ", c, " is not a multiple of 4096 within +-2^30"));
        }
        return key;
    }

    // Bool and mask leaves store their origin again; OpenVDB believes it, so it must match the slot.
    void checkLeafOrigin(const Node5& n5, uint32_t slot4, uint32_t leafSlot)
    {
        const std::array<int32_t, 3> expected{
            n5.origin[0] + int32_t((slot4 >> 10) << 7) + int32_t((leafSlot >> 8) << 3),
            n5.origin[1] + int32_t(((slot4 >> 5) & 31) << 7) + int32_t(((leafSlot >> 4) & 15) << 3),
            n5.origin[2] + int32_t((slot4 & 31) << 7) + int32_t((leafSlot & 15) << 3),
        };
        for (int axis = 0; axis < 3; ++axis) {
            const int32_t stored = r_.get<int32_t>("leaf origin");
            if (stored != expected[size_t(axis)])
                r_.corrupt(concat("leaf origin ", stored, " does not match its place in the tree (", expected[size_t(axis)],
                                  ")"));
        }
    }

    // io::readCompressedValues for `count` values of which `activeCount` are active.
    void compressedValues(uint32_t count, uint64_t activeCount, size_t maskBytes)
    {
        const int8_t meta = r_.get<int8_t>("node compression flag");
        if (meta == kNoMaskAndOneInactiveVal || meta == kMaskAndOneInactiveVal || meta == kMaskAndTwoInactiveVals) {
            values(r_.take(codec_.size, "inactive value")); // stored at full precision even for half grids
            if (meta == kMaskAndTwoInactiveVals) values(r_.take(codec_.size, "inactive value"));
        }
        if (meta == kMaskAndNoInactiveVals || meta == kMaskAndOneInactiveVal || meta == kMaskAndTwoInactiveVals)
            r_.skip(maskBytes, "selection mask");
        uint64_t stored = count;
        if ((compression_ & kCompressActiveMask) && meta != kNoMaskAndAllVals) stored = activeCount;
        if (half_ && stored == 0) return; // io::HalfReader reads nothing for an empty array
        data(stored * (half_ ? codec_.halfSize : codec_.size));
    }

    // Bool and mask trees hold their tile values as C++ bools, copied from the file byte for byte: a
    // byte other than 0 or 1 would be undefined behaviour in OpenVDB and here, so those are checked.
    void values(std::string_view raw)
    {
        if (codec_.kind == TreeKind::Standard) return;
        for (char c : raw)
            if (uint8_t(c) > 1) r_.corrupt(concat("bool value ", int(uint8_t(c)), " is neither 0 nor 1"));
    }

    // io::readData: blosc wins over zip when both flags are set, as in OpenVDB.
    void data(uint64_t bytes)
    {
        if (!(compression_ & (kCompressBlosc | kCompressZip))) {
            values(r_.take(bytes, "uncompressed values"));
            return;
        }
        const bool blosc = compression_ & kCompressBlosc;
        const int64_t chunk = r_.get<int64_t>("compressed chunk size");
        if (chunk <= 0) {
            // A negative size marks values stored uncompressed; OpenVDB 10 reads -chunk bytes into a
            // buffer of `bytes` before comparing the two.
            const uint64_t stored = uint64_t(0) - uint64_t(chunk); // -chunk without overflow
            if (stored != bytes)
                r_.corrupt(concat("uncompressed chunk of ", stored, " bytes where ", bytes, " are expected"));
            values(r_.take(bytes, "uncompressed values"));
            return;
        }
        const std::string_view payload = r_.take(uint64_t(chunk), blosc ? "blosc chunk" : "zip chunk");
        if (blosc) {
            // Blosc trusts the sizes in its own 16-byte header; they must agree with the chunk.
            if (payload.size() < 16) r_.corrupt("blosc chunk shorter than its header");
            uint32_t nbytes, blocksize, cbytes;
            std::memcpy(&nbytes, payload.data() + 4, 4);
            std::memcpy(&blocksize, payload.data() + 8, 4);
            std::memcpy(&cbytes, payload.data() + 12, 4);
            if (nbytes != bytes || cbytes != payload.size() || (nbytes > 0 && (blocksize == 0 || blocksize > nbytes)))
                r_.corrupt(concat("blosc chunk header (", nbytes, " bytes in ", cbytes, ") disagrees with the ", bytes,
                                  " bytes expected in ", payload.size()));
        }
        if (codec_.kind != TreeKind::Standard && bytes > 0) {
            // Tile values of bool and mask trees (small: at most one byte per internal node slot) are
            // decoded here to be checked. Only blosc is linked into the engine, not zlib.
            if (!blosc) r_.corrupt("zip-compressed bool or mask tiles cannot be checked (only blosc and uncompressed)");
            std::string decoded(size_t(bytes), '\0');
            if (blosc_decompress_ctx(payload.data(), decoded.data(), decoded.size(), 1) != int(bytes))
                r_.corrupt("blosc chunk does not decompress");
            values(decoded);
        }
    }

public:
    std::string context_;

private:
    Reader& r_;
    uint32_t compression_;
    const ValueCodec& codec_;
    bool half_;
    std::vector<Node5> roots_;
};

// Tree memory above which a file is refused before OpenVDB allocates it.
constexpr uint64_t kMaxTreeMemory = uint64_t(16) << 30;

void put(std::string& out, const void* data, size_t size) { out.append(static_cast<const char*>(data), size); }
template <typename T>
void put(std::string& out, T value)
{
    put(out, &value, sizeof(T));
}
void putString(std::string& out, std::string_view s)
{
    put<uint32_t>(out, uint32_t(s.size()));
    out.append(s);
}

} // namespace

bool hasVdbMagic(std::string_view bytes)
{
    if (bytes.size() < 8) return false;
    int64_t magic;
    std::memcpy(&magic, bytes.data(), 8);
    return magic == kVdbMagic;
}

std::string compressionName(uint32_t flags)
{
    std::string name;
    if (flags & kCompressZip) name += "zip + ";
    if (flags & kCompressBlosc) name += "blosc + ";
    if (flags & kCompressActiveMask) name += "active values + ";
    return name.empty() ? "none" : name.substr(0, name.size() - 3);
}

FileLayout parseLayout(std::string_view bytes, const std::string& name)
{
    if (bytes.empty()) throw Error(concat(name, ": empty file, not a VDB file"));
    if (!hasVdbMagic(bytes)) throw Error(concat(name, ": not a VDB file (no VDB magic number at the start)"));

    Reader r(bytes, name);
    FileLayout layout;
    r.context = "file header";
    r.skip(8, "magic number");
    layout.fileVersion = r.get<uint32_t>("file format version");
    if (layout.fileVersion < kMinFileVersion)
        throw Error(concat(name, ": VDB file format ", layout.fileVersion, " predates OpenVDB 1.1 (format ",
                           kMinFileVersion, ") and is not supported"));
    if (layout.fileVersion > kMaxFileVersion)
        throw Error(concat(name, ": VDB file format ", layout.fileVersion, " is newer than this reader (up to ",
                           kMaxFileVersion, ")"));
    layout.libraryMajor = r.get<uint32_t>("library version");
    layout.libraryMinor = r.get<uint32_t>("library version");
    layout.hasGridOffsets = r.get<uint8_t>("grid offsets flag") != 0;
    r.skip(36, "file UUID");
    layout.header = bytes.substr(0, r.pos());

    r.context = "file metadata";
    layout.metadata = readMetaMap(r);

    r.context = "grid count";
    const int32_t gridCount = r.get<int32_t>("grid count");
    // A grid descriptor takes at least three length fields and three offsets.
    if (gridCount < 0) r.corrupt(concat("negative grid count ", gridCount));
    r.requireRoom(uint64_t(gridCount), 36, "grid descriptors");

    for (int32_t i = 0; i < gridCount; ++i) {
        GridLayout g;
        g.index = i;
        g.begin = r.pos();
        r.context = concat("grid ", i, " of ", gridCount, ", descriptor");
        g.uniqueName = r.str("grid name");
        g.name = g.uniqueName.substr(0, g.uniqueName.find('\x1e'));
        g.storedType = r.str("grid type");
        g.type = g.storedType;
        const std::string halfSuffix = "_HalfFloat";
        if (g.type.size() > halfSuffix.size() &&
            g.type.compare(g.type.size() - halfSuffix.size(), halfSuffix.size(), halfSuffix) == 0) {
            g.halfFloat = true;
            g.type.resize(g.type.size() - halfSuffix.size());
        }
        g.valueType = treeValueType(g.type);
        g.instanceParent = r.str("instance parent name");
        r.get<int64_t>("grid position");
        r.get<int64_t>("grid block position");
        const int64_t endPos = r.get<int64_t>("grid end position");

        const std::string context = concat("grid ", i, " '", g.name, "'");
        r.context = context;
        g.compression = r.get<uint32_t>("grid compression flags");
        r.context = context + ", metadata";
        g.metadata = readMetaMap(r);
        r.context = context + ", transform";
        g.transform = readTransform(r);

        const ValueCodec* codec = findCodec(g.valueType);
        g.pointGrid = isPointValueType(g.valueType);
        if (!g.instanceParent.empty()) {
            // An instance shares the tree of an earlier grid (Archive::connectInstance).
            const auto parent = std::find_if(layout.grids.begin(), layout.grids.end(),
                                             [&](const GridLayout& p) { return p.uniqueName == g.instanceParent; });
            if (parent == layout.grids.end() || !parent->instanceParent.empty() || parent->type != g.type)
                r.corrupt(concat("instance parent '", g.instanceParent, "' missing or of another type"));
            g.treeChecked = parent->treeChecked;
            g.unsupported = parent->unsupported;
        } else if (codec) {
            TreeWalker walker(r, g.compression, *codec, g.halfFloat);
            walker.context_ = context;
            const size_t treeStart = r.pos();
            walker.walk();
            g.tree = bytes.substr(treeStart, r.pos() - treeStart);
            const uint64_t memory = walker.memoryEstimate();
            if (memory > kMaxTreeMemory)
                throw Error(concat(name, ": grid '", g.name, "' would need about ", memory >> 20,
                                   " MiB to read, over the limit of ", kMaxTreeMemory >> 20, " MiB"));
            g.treeChecked = true;
        } else {
            g.unsupported = g.pointGrid ? "point grid: it holds particles, not voxels"
                                        : concat("grid type ", g.type, " is not supported");
            // Its contents are never parsed, so it can only be stepped over by its stored end offset.
            if (!layout.hasGridOffsets)
                throw Error(concat(name, ": grid '", g.name, "' has type ", g.type,
                                   ", which cannot be skipped in a file written without grid offsets"));
            if (endPos < int64_t(r.pos()) || uint64_t(endPos) > bytes.size())
                r.corrupt(concat("grid end offset ", endPos, " lies outside the file"));
            r.seek(size_t(endPos));
        }
        g.end = r.pos();
        layout.grids.push_back(std::move(g));
    }
    return layout;
}

std::string isolateGrid(const FileLayout& layout, int index)
{
    const GridLayout& grid = layout.grids.at(size_t(index));
    std::vector<const GridLayout*> parts;
    if (!grid.instanceParent.empty()) {
        for (const GridLayout& g : layout.grids)
            if (g.uniqueName == grid.instanceParent) parts.push_back(&g);
    }
    parts.push_back(&grid);

    std::string out(layout.header);
    put<uint32_t>(out, 0); // no file metadata
    put<int32_t>(out, int32_t(parts.size()));
    for (const GridLayout* g : parts) {
        putString(out, g->uniqueName);
        putString(out, g->storedType);
        putString(out, g->instanceParent);
        for (int i = 0; i < 3; ++i) put<int64_t>(out, 0); // stream offsets: io::Stream does not use them
        put<uint32_t>(out, g->compression);
        // Only metadata whose OpenVDB reader is a plain copy goes through; "__delayedload" and unknown
        // types (sizes and counts of their own inside) are dropped. OpenVDB takes a grid's half-float
        // flag from its "is_saved_as_half_float" metadata once that is read, not from the type name the
        // walker went by: the entry is rewritten from the type name so that both read the same layout.
        const std::string halfKey = "is_saved_as_half_float";
        std::vector<const MetaEntry*> kept;
        for (const MetaEntry& entry : g->metadata)
            if ((entry.type == "string" || fixedMetaSize(entry.type)) && entry.name != halfKey) kept.push_back(&entry);
        put<uint32_t>(out, uint32_t(kept.size() + 1));
        for (const MetaEntry* entry : kept) {
            putString(out, entry->name);
            putString(out, entry->type);
            putString(out, entry->value);
        }
        putString(out, halfKey);
        putString(out, "bool");
        putString(out, g->halfFloat ? std::string_view("\1", 1) : std::string_view("\0", 1));
        out.append(g->transform);
        out.append(g->tree);
    }
    return out;
}

std::optional<std::string> metaString(const std::vector<MetaEntry>& meta, std::string_view name)
{
    for (const MetaEntry& entry : meta)
        if (entry.name == name && entry.type == "string") return std::string(entry.value);
    return std::nullopt;
}

std::optional<int64_t> metaInt64(const std::vector<MetaEntry>& meta, std::string_view name)
{
    for (const MetaEntry& entry : meta) {
        if (entry.name != name) continue;
        if (entry.type == "int64") {
            int64_t v;
            std::memcpy(&v, entry.value.data(), 8);
            return v;
        }
        if (entry.type == "int32") {
            int32_t v;
            std::memcpy(&v, entry.value.data(), 4);
            return v;
        }
    }
    return std::nullopt;
}

std::optional<glm::ivec3> metaVec3i(const std::vector<MetaEntry>& meta, std::string_view name)
{
    for (const MetaEntry& entry : meta) {
        if (entry.name == name && entry.type == "vec3i") {
            int32_t v[3];
            std::memcpy(v, entry.value.data(), 12);
            return glm::ivec3(v[0], v[1], v[2]);
        }
    }
    return std::nullopt;
}

} // namespace voxel::vdb
