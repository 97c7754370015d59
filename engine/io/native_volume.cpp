// Native volume files: encoding, strict decoding and atomic writing (format in docs/native-format.md).
#include "io/native_volume.h"

#include "io/image_io.h"

#include <atomic>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>

#include <fcntl.h>
#include <unistd.h>
#include <zstd.h>

#include "core/error.h"
#include "core/log.h"

namespace voxel {
namespace {

static_assert(std::endian::native == std::endian::little, "the native format is little endian and read in place");

constexpr unsigned char kMagic[8] = {0x89, 'V', 'V', 'O', 'L', '\r', '\n', 0x1A};
constexpr uint32_t kFlagPalette = 1u;
constexpr uint32_t kCodecZstd = 1u;
constexpr size_t kMaterialRecordBytes = 17; // r, g, b, reflect as float32, falling as one byte
constexpr size_t kPaletteBytes = 256 * kMaterialRecordBytes;
constexpr size_t kChecksumOffset = 56;

// Header fields at their byte offsets.
struct Header {
    uint32_t version = kNativeVolumeVersion;
    uint32_t flags = 0;
    int32_t size[3] = {0, 0, 0};
    uint32_t codec = kCodecZstd;
    uint64_t solid = 0;
    uint64_t rawBytes = 0;
    uint64_t packedBytes = 0;
    uint64_t checksum = 0;
};

template <typename T>
void store(unsigned char* at, T value)
{
    std::memcpy(at, &value, sizeof(T));
}
template <typename T>
T load(const unsigned char* at)
{
    T value;
    std::memcpy(&value, at, sizeof(T));
    return value;
}

void writeHeader(unsigned char* out, const Header& h)
{
    std::memcpy(out, kMagic, 8);
    store(out + 8, h.version);
    store(out + 12, h.flags);
    for (int i = 0; i < 3; ++i) store(out + 16 + 4 * i, h.size[i]);
    store(out + 28, h.codec);
    store(out + 32, h.solid);
    store(out + 40, h.rawBytes);
    store(out + 48, h.packedBytes);
    store(out + 56, h.checksum);
}

Header parseHeader(const unsigned char* in)
{
    Header h;
    h.version = load<uint32_t>(in + 8);
    h.flags = load<uint32_t>(in + 12);
    for (int i = 0; i < 3; ++i) h.size[i] = load<int32_t>(in + 16 + 4 * i);
    h.codec = load<uint32_t>(in + 28);
    h.solid = load<uint64_t>(in + 32);
    h.rawBytes = load<uint64_t>(in + 40);
    h.packedBytes = load<uint64_t>(in + 48);
    h.checksum = load<uint64_t>(in + 56);
    return h;
}

bool hasMagic(std::string_view bytes) { return bytes.size() >= 8 && std::memcmp(bytes.data(), kMagic, 8) == 0; }

// Checks everything the header alone can tell; `fileBytes` is the length of the whole file.
Header checkHeader(std::string_view bytes, uint64_t fileBytes, const std::string& name)
{
    if (fileBytes == 0) throw Error(concat(name, ": empty file, not a native volume file"));
    if (!hasMagic(bytes)) throw Error(concat(name, ": not a native volume file (wrong magic bytes)"));
    if (bytes.size() < kNativeVolumeHeaderBytes)
        throw Error(concat(name, ": truncated: the header needs ", kNativeVolumeHeaderBytes, " bytes, the file has ", fileBytes));
    const Header h = parseHeader(reinterpret_cast<const unsigned char*>(bytes.data()));
    if (h.version == 0) throw Error(concat(name, ": corrupt: format version 0"));
    if (h.version > kNativeVolumeVersion)
        throw Error(concat(name, ": format version ", h.version, " is newer than this build reads (", kNativeVolumeVersion, ")"));
    if (h.flags & ~kFlagPalette) throw Error(concat(name, ": corrupt: unknown flags 0x", std::hex, h.flags));
    if (h.codec != kCodecZstd) throw Error(concat(name, ": corrupt: unknown compression codec ", h.codec));
    const glm::ivec3 size(h.size[0], h.size[1], h.size[2]);
    checkVolumeSize(size, name.c_str());
    const uint64_t voxels = uint64_t(size.x) * uint64_t(size.y) * uint64_t(size.z);
    const uint64_t expectedRaw = voxels + ((h.flags & kFlagPalette) ? kPaletteBytes : 0);
    if (h.rawBytes != expectedRaw)
        throw Error(concat(name, ": corrupt: payload of ", h.rawBytes, " bytes for a ", size.x, "x", size.y, "x", size.z,
                           " volume (expected ", expectedRaw, ")"));
    if (h.solid > voxels) throw Error(concat(name, ": corrupt: ", h.solid, " solid voxels in ", voxels));
    if (h.packedBytes == 0 || h.packedBytes > ZSTD_compressBound(size_t(h.rawBytes)))
        throw Error(concat(name, ": corrupt: compressed size ", h.packedBytes, " is impossible for ", h.rawBytes, " bytes"));
    const uint64_t expectedFile = kNativeVolumeHeaderBytes + h.packedBytes;
    if (fileBytes < expectedFile)
        throw Error(concat(name, ": truncated: needs ", expectedFile, " bytes, the file has ", fileBytes));
    if (fileBytes > expectedFile)
        throw Error(concat(name, ": corrupt: ", fileBytes - expectedFile, " unexpected bytes after the volume"));
    return h;
}

uint64_t payloadChecksum(std::string_view bytes, const Header& h)
{
    const uint64_t headerHash = checksum64(bytes.data(), kChecksumOffset, 0);
    return checksum64(bytes.data() + kNativeVolumeHeaderBytes, size_t(h.packedBytes), headerHash);
}


uint64_t fileSize(const std::filesystem::path& file)
{
    std::error_code ec;
    const uintmax_t size = std::filesystem::file_size(file, ec);
    if (ec) throw Error(concat(file.string(), ": cannot open: ", ec.message()));
    return size;
}

void writeAll(int fd, const char* data, size_t size)
{
    while (size > 0) {
        const ssize_t n = ::write(fd, data, size);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw std::system_error(errno, std::generic_category());
        }
        data += n;
        size -= size_t(n);
    }
}

// Temp file in the target's folder (so the rename stays on one file system), fsync, then rename.
void writeFileAtomically(const std::filesystem::path& file, std::string_view bytes)
{
    static std::atomic<unsigned> counter{0};
    const std::string name = file.string();
    const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
    const std::filesystem::path temp =
        dir / concat(".", file.filename().string(), ".tmp-", ::getpid(), "-", counter.fetch_add(1));
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) throw Error(concat(name, ": cannot create a file in ", dir.string(), ": ", std::strerror(errno)));
    try {
        writeAll(fd, bytes.data(), bytes.size());
        if (::fsync(fd) != 0) throw std::system_error(errno, std::generic_category());
        if (::close(fd) != 0) throw std::system_error(errno, std::generic_category());
    } catch (const std::system_error& e) {
        ::close(fd);
        std::error_code ignored;
        std::filesystem::remove(temp, ignored);
        throw Error(concat(name, ": cannot write: ", e.code().message()));
    }
    std::error_code ec;
    std::filesystem::rename(temp, file, ec);
    if (ec) {
        std::error_code ignored;
        std::filesystem::remove(temp, ignored);
        throw Error(concat(name, ": cannot replace it: ", ec.message()));
    }
}

constexpr uint64_t kPrime1 = 11400714785074694791ULL;
constexpr uint64_t kPrime2 = 14029467366897019727ULL;
constexpr uint64_t kPrime3 = 1609587929392839161ULL;
constexpr uint64_t kPrime4 = 9650029242287828579ULL;
constexpr uint64_t kPrime5 = 2870177450012600261ULL;

inline uint64_t hashRound(uint64_t acc, uint64_t lane)
{
    acc += lane * kPrime2;
    acc = std::rotl(acc, 31);
    return acc * kPrime1;
}

inline uint64_t hashMerge(uint64_t acc, uint64_t lane)
{
    acc ^= hashRound(0, lane);
    return acc * kPrime1 + kPrime4;
}

} // namespace

uint64_t checksum64(const void* data, size_t size, uint64_t seed)
{
    const unsigned char* p = static_cast<const unsigned char*>(data);
    const unsigned char* const end = p + size;
    uint64_t h;
    if (size >= 32) {
        uint64_t v1 = seed + kPrime1 + kPrime2, v2 = seed + kPrime2, v3 = seed, v4 = seed - kPrime1;
        for (; end - p >= 32; p += 32) {
            v1 = hashRound(v1, load<uint64_t>(p));
            v2 = hashRound(v2, load<uint64_t>(p + 8));
            v3 = hashRound(v3, load<uint64_t>(p + 16));
            v4 = hashRound(v4, load<uint64_t>(p + 24));
        }
        h = std::rotl(v1, 1) + std::rotl(v2, 7) + std::rotl(v3, 12) + std::rotl(v4, 18);
        h = hashMerge(h, v1);
        h = hashMerge(h, v2);
        h = hashMerge(h, v3);
        h = hashMerge(h, v4);
    } else {
        h = seed + kPrime5;
    }
    h += uint64_t(size);
    for (; end - p >= 8; p += 8) {
        h ^= hashRound(0, load<uint64_t>(p));
        h = std::rotl(h, 27) * kPrime1 + kPrime4;
    }
    if (end - p >= 4) {
        h ^= uint64_t(load<uint32_t>(p)) * kPrime1;
        h = std::rotl(h, 23) * kPrime2 + kPrime3;
        p += 4;
    }
    for (; p < end; ++p) {
        h ^= uint64_t(*p) * kPrime5;
        h = std::rotl(h, 11) * kPrime1;
    }
    h ^= h >> 33;
    h *= kPrime2;
    h ^= h >> 29;
    h *= kPrime3;
    h ^= h >> 32;
    return h;
}

std::string encodeNativeVolume(const VoxelVolume& volume, const Palette* palette)
{
    checkVolumeSize(volume.size(), "native volume");
    const size_t voxels = size_t(volume.voxelCount());
    std::string raw;
    raw.reserve((palette ? kPaletteBytes : 0) + voxels);
    if (palette) {
        for (const Material& m : palette->materials) {
            unsigned char record[kMaterialRecordBytes];
            store(record, m.color.r);
            store(record + 4, m.color.g);
            store(record + 8, m.color.b);
            store(record + 12, m.reflect);
            record[16] = m.falling ? 1 : 0;
            raw.append(reinterpret_cast<const char*>(record), kMaterialRecordBytes);
        }
    }
    raw.append(reinterpret_cast<const char*>(volume.data().data()), voxels);

    std::unique_ptr<ZSTD_CCtx, size_t (*)(ZSTD_CCtx*)> cctx(ZSTD_createCCtx(), ZSTD_freeCCtx);
    if (!cctx) throw Error("native volume: out of memory for the compressor");
    ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_compressionLevel, 3);
    ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_checksumFlag, 1);
    // Large volumes compress on worker threads when the library was built with them; otherwise the
    // call fails harmlessly and compression stays single-threaded.
    if (raw.size() > (size_t(8) << 20)) ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_nbWorkers, 2);

    std::string file(kNativeVolumeHeaderBytes + ZSTD_compressBound(raw.size()), '\0');
    const size_t packed = ZSTD_compress2(cctx.get(), file.data() + kNativeVolumeHeaderBytes,
                                         file.size() - kNativeVolumeHeaderBytes, raw.data(), raw.size());
    if (ZSTD_isError(packed)) throw Error(concat("native volume: compression failed: ", ZSTD_getErrorName(packed)));
    file.resize(kNativeVolumeHeaderBytes + packed);

    Header h;
    h.flags = palette ? kFlagPalette : 0;
    h.size[0] = volume.size().x;
    h.size[1] = volume.size().y;
    h.size[2] = volume.size().z;
    h.solid = volume.solidCount();
    h.rawBytes = raw.size();
    h.packedBytes = packed;
    unsigned char* header = reinterpret_cast<unsigned char*>(file.data());
    writeHeader(header, h);
    h.checksum = payloadChecksum(file, h);
    store(header + kChecksumOffset, h.checksum);
    return file;
}

VoxelVolume decodeNativeVolume(std::string_view bytes, const std::string& name, Palette* paletteOut,
                               NativeVolumeHeader* headerOut)
{
    const Header h = checkHeader(bytes, bytes.size(), name);
    if (payloadChecksum(bytes, h) != h.checksum) throw Error(concat(name, ": checksum mismatch: the file is corrupted"));

    const char* packed = bytes.data() + kNativeVolumeHeaderBytes;
    const unsigned long long content = ZSTD_getFrameContentSize(packed, size_t(h.packedBytes));
    if (content != h.rawBytes || ZSTD_findFrameCompressedSize(packed, size_t(h.packedBytes)) != h.packedBytes)
        throw Error(concat(name, ": corrupt: the compressed payload does not match the header"));

    const glm::ivec3 size(h.size[0], h.size[1], h.size[2]);
    VoxelVolume volume(size);
    const bool hasPalette = h.flags & kFlagPalette;
    std::string paletteBytes(hasPalette ? kPaletteBytes : 0, '\0');
    std::unique_ptr<ZSTD_DCtx, size_t (*)(ZSTD_DCtx*)> dctx(ZSTD_createDCtx(), ZSTD_freeDCtx);
    if (!dctx) throw Error(concat(name, ": out of memory for the decompressor"));
    // Stream into the palette and the voxels separately so the voxels need no second copy.
    ZSTD_inBuffer in{packed, size_t(h.packedBytes), 0};
    size_t lastResult = 1; // 0 once the frame, content checksum included, has been read
    auto decompressInto = [&](char* dst, size_t n) {
        ZSTD_outBuffer out{dst, n, 0};
        while (out.pos < out.size) {
            const size_t inBefore = in.pos, outBefore = out.pos;
            lastResult = ZSTD_decompressStream(dctx.get(), &out, &in);
            if (ZSTD_isError(lastResult)) throw Error(concat(name, ": corrupt: ", ZSTD_getErrorName(lastResult)));
            if (out.pos < out.size && (lastResult == 0 || (in.pos == inBefore && out.pos == outBefore)))
                throw Error(concat(name, ": corrupt: the payload ends early"));
        }
    };
    decompressInto(paletteBytes.data(), paletteBytes.size());
    decompressInto(reinterpret_cast<char*>(volume.data().data()), volume.data().size());
    if (lastResult != 0) {
        // The frame epilogue (zstd's own content checksum) is still unread: it must yield no more data.
        char spare = 0;
        ZSTD_outBuffer out{&spare, 1, 0};
        lastResult = ZSTD_decompressStream(dctx.get(), &out, &in);
        if (ZSTD_isError(lastResult)) throw Error(concat(name, ": corrupt: ", ZSTD_getErrorName(lastResult)));
        if (out.pos != 0) lastResult = 1;
    }
    if (lastResult != 0 || in.pos != in.size)
        throw Error(concat(name, ": corrupt: the compressed payload does not end where it should"));

    if (hasPalette) {
        Palette palette;
        for (size_t i = 0; i < 256; ++i) {
            const unsigned char* record = reinterpret_cast<const unsigned char*>(paletteBytes.data()) + i * kMaterialRecordBytes;
            Material& m = palette.materials[i];
            m.color = glm::vec3(load<float>(record), load<float>(record + 4), load<float>(record + 8));
            m.reflect = load<float>(record + 12);
            if (record[16] > 1) throw Error(concat(name, ": corrupt: material ", i, " has falling flag ", int(record[16])));
            m.falling = record[16] == 1;
            const bool colorOk = std::isfinite(m.color.r) && std::isfinite(m.color.g) && std::isfinite(m.color.b) &&
                                 m.color.r >= 0.0f && m.color.g >= 0.0f && m.color.b >= 0.0f;
            if (!colorOk || !(m.reflect >= 0.0f && m.reflect <= 1.0f))
                throw Error(concat(name, ": corrupt: material ", i, " has a colour or reflectivity out of range"));
        }
        if (paletteOut) *paletteOut = palette;
    }
    if (volume.solidCount() != h.solid)
        throw Error(concat(name, ": corrupt: ", volume.solidCount(), " solid voxels where the header says ", h.solid));
    if (headerOut) {
        headerOut->version = h.version;
        headerOut->size = size;
        headerOut->solidVoxels = h.solid;
        headerOut->hasPalette = hasPalette;
        headerOut->compressedBytes = h.packedBytes;
    }
    return volume;
}

bool isNativeVolumeFile(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    char head[8];
    return in.read(head, 8) && hasMagic(std::string_view(head, 8));
}

NativeVolumeHeader readNativeVolumeHeader(const std::filesystem::path& file)
{
    const uint64_t size = fileSize(file);
    const std::string head = readFileBytes(file, kNativeVolumeHeaderBytes);
    const Header h = checkHeader(head, size, file.string());
    NativeVolumeHeader out;
    out.version = h.version;
    out.size = glm::ivec3(h.size[0], h.size[1], h.size[2]);
    out.solidVoxels = h.solid;
    out.hasPalette = h.flags & kFlagPalette;
    out.compressedBytes = h.packedBytes;
    return out;
}

VoxelVolume readNativeVolume(const std::filesystem::path& file, Palette* paletteOut, NativeVolumeHeader* headerOut)
{
    // The header is checked before the rest is read, so a huge foreign file is never loaded whole.
    readNativeVolumeHeader(file);
    return decodeNativeVolume(readFileBytes(file), file.string(), paletteOut, headerOut);
}

void writeNativeVolume(const std::filesystem::path& file, const VoxelVolume& volume, const Palette* palette)
{
    writeFileAtomically(file, encodeNativeVolume(volume, palette));
}

} // namespace voxel
