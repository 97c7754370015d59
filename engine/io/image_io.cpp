// PNG and PFM files and atomic writes. Images are encoded in memory and written through
// writeFileAtomic, so an interrupted render never leaves a truncated image under the final name.
#include "io/image_io.h"

#include <atomic>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

#include "core/error.h"
#include "core/log.h"

// stb is compiled into this file only, with static linkage so another file of the project may
// carry its own copy without clashing symbols.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wpedantic"
#define STBI_WRITE_NO_STDIO
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#define STBI_NO_STDIO
#define STBI_ONLY_PNG
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

namespace voxel {
namespace fs = std::filesystem;

namespace {

// Largest image edge the writers and readers accept (matches the scene's render size limit).
constexpr int kMaxImageEdge = 16384;

void checkImageSize(const std::string& name, int width, int height, size_t have, size_t perPixel)
{
    require(width > 0 && height > 0 && width <= kMaxImageEdge && height <= kMaxImageEdge,
            concat(name, ": image size ", width, "x", height, " is outside 1..", kMaxImageEdge));
    require(have == size_t(width) * size_t(height) * perPixel,
            concat(name, ": ", have, " values given for a ", width, "x", height, " image (expected ",
                   size_t(width) * size_t(height) * perPixel, ")"));
}

uint32_t byteSwap(uint32_t v)
{
    return (v >> 24) | ((v >> 8) & 0xFF00u) | ((v << 8) & 0xFF0000u) | (v << 24);
}

std::string systemError(const char* what) { return concat(what, ": ", std::strerror(errno)); }

} // namespace

std::string readFileBytes(const fs::path& path, size_t maxBytes)
{
    const std::string name = path.string();
    std::error_code ec;
    require(!fs::is_directory(path, ec), concat(name, ": is a directory, not a file"));
    std::ifstream in(path, std::ios::binary);
    require(bool(in), concat(name, ": cannot open: ", std::strerror(errno)));
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(0, std::ios::beg);
    require(size >= 0, concat(name, ": cannot read its size"));
    std::string bytes(std::min<size_t>(size_t(size), maxBytes), '\0');
    require(bytes.empty() || bool(in.read(bytes.data(), std::streamsize(bytes.size()))), concat(name, ": read error"));
    return bytes;
}

fs::path writeTemporaryFile(const fs::path& path, const std::string& bytes)
{
    static std::atomic<uint64_t> counter{0};
    const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
    require(!path.filename().empty(), concat(path.string(), ": not a file name"));
    const fs::path temp =
        folder / concat(".", path.filename().string(), ".tmp-", ::getpid(), "-", counter.fetch_add(1));

    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    require(fd >= 0, concat(path.string(), ": cannot write: ", systemError("creating a temporary file")));
    std::string failure;
    size_t written = 0;
    while (failure.empty() && written < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) failure = n < 0 ? systemError("write") : "write: no progress";
        else written += size_t(n);
    }
    if (failure.empty() && ::fsync(fd) != 0) failure = systemError("fsync");
    if (::close(fd) != 0 && failure.empty()) failure = systemError("close");
    if (!failure.empty()) {
        ::unlink(temp.c_str());
        throw Error(concat(path.string(), ": cannot write: ", failure));
    }
    return temp;
}

void renameTemporaryFile(const fs::path& temporary, const fs::path& path)
{
    if (::rename(temporary.c_str(), path.c_str()) != 0) {
        const std::string failure = systemError("rename");
        ::unlink(temporary.c_str());
        throw Error(concat(path.string(), ": cannot write: ", failure));
    }
    // Make the rename itself durable; a failure here loses nothing already visible, so best effort.
    const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
    const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir >= 0) {
        ::fsync(dir);
        ::close(dir);
    }
}

void writeFileAtomic(const fs::path& path, const std::string& bytes)
{
    renameTemporaryFile(writeTemporaryFile(path, bytes), path);
}

std::string encodePng(int width, int height, const std::vector<uint8_t>& rgba, const std::string& name)
{
    checkImageSize(name, width, height, rgba.size(), 4);
    std::string encoded;
    auto append = [](void* context, void* data, int size) {
        static_cast<std::string*>(context)->append(static_cast<const char*>(data), size_t(size));
    };
    const int ok = stbi_write_png_to_func(append, &encoded, width, height, 4, rgba.data(), width * 4);
    require(ok != 0 && !encoded.empty(), concat(name, ": PNG encoding failed"));
    return encoded;
}

std::string encodePfm(int width, int height, const std::vector<float>& values, const std::string& name)
{
    checkImageSize(name, width, height, values.size(), 1);
    std::string bytes = concat("Pf\n", width, " ", height, "\n-1.0\n");
    const size_t header = bytes.size();
    bytes.resize(header + values.size() * 4);
    char* out = bytes.data() + header;
    for (int row = height - 1; row >= 0; --row) { // PFM stores the bottom row first
        for (int x = 0; x < width; ++x, out += 4) {
            uint32_t bits = std::bit_cast<uint32_t>(values[size_t(row) * size_t(width) + size_t(x)]);
            if constexpr (std::endian::native == std::endian::big) bits = byteSwap(bits);
            std::memcpy(out, &bits, 4);
        }
    }
    return bytes;
}

void writePng(const fs::path& path, int width, int height, const std::vector<uint8_t>& rgba)
{
    writeFileAtomic(path, encodePng(width, height, rgba, path.string()));
}

void writePfm(const fs::path& path, int width, int height, const std::vector<float>& values)
{
    writeFileAtomic(path, encodePfm(width, height, values, path.string()));
}

FloatImage readPfm(const fs::path& path)
{
    const std::string bytes = readFileBytes(path);
    const std::string name = path.string();
    // Header: three whitespace-separated tokens after the magic, then exactly one whitespace byte.
    size_t pos = 0;
    auto token = [&]() {
        while (pos < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
        const size_t start = pos;
        while (pos < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
        require(pos > start && pos - start < 32, concat(name, ": truncated or malformed PFM header"));
        return bytes.substr(start, pos - start);
    };
    const std::string magic = token();
    require(magic == "Pf", concat(name, ": not a greyscale PFM file (magic \"", magic.substr(0, 8), "\", expected \"Pf\")"));
    FloatImage image;
    double scale = 0.0;
    try {
        size_t used = 0;
        const std::string w = token(), h = token(), s = token();
        image.width = std::stoi(w, &used);
        require(used == w.size(), "");
        image.height = std::stoi(h, &used);
        require(used == h.size(), "");
        scale = std::stod(s, &used);
        require(used == s.size(), "");
    } catch (const std::exception&) {
        throw Error(concat(name, ": malformed PFM header"));
    }
    require(scale != 0.0 && std::isfinite(scale), concat(name, ": PFM scale must be a non-zero number"));
    require(image.width > 0 && image.height > 0 && image.width <= kMaxImageEdge && image.height <= kMaxImageEdge,
            concat(name, ": PFM size ", image.width, "x", image.height, " is outside 1..", kMaxImageEdge));
    require(pos < bytes.size(), concat(name, ": truncated PFM file"));
    ++pos; // the single whitespace byte that ends the header
    const size_t count = size_t(image.width) * size_t(image.height);
    require(bytes.size() - pos >= count * 4, concat(name, ": truncated PFM data (", bytes.size() - pos, " bytes for ",
                                                    count, " pixels)"));
    const bool fileLittle = scale < 0.0;
    const bool swap = fileLittle != (std::endian::native == std::endian::little);
    image.values.resize(count);
    const char* in = bytes.data() + pos;
    for (int row = image.height - 1; row >= 0; --row) {
        for (int x = 0; x < image.width; ++x, in += 4) {
            uint32_t bits;
            std::memcpy(&bits, in, 4);
            if (swap) bits = byteSwap(bits);
            image.values[size_t(row) * size_t(image.width) + size_t(x)] = std::bit_cast<float>(bits);
        }
    }
    return image;
}

RgbaImage readPng(const fs::path& path)
{
    const std::string bytes = readFileBytes(path);
    require(bytes.size() < size_t(1) << 31, concat(path.string(), ": PNG file too large"));
    int width = 0, height = 0, channels = 0;
    stbi_uc* pixels = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), int(bytes.size()),
                                            &width, &height, &channels, 4);
    require(pixels != nullptr, concat(path.string(), ": cannot read PNG: ", stbi_failure_reason()));
    RgbaImage image;
    image.width = width;
    image.height = height;
    image.rgba.assign(pixels, pixels + size_t(width) * size_t(height) * 4);
    stbi_image_free(pixels);
    return image;
}

} // namespace voxel
