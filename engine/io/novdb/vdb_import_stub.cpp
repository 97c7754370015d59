// The OpenVDB import API for builds without OpenVDB (VOXEL_WITH_OPENVDB=OFF, e.g. the portable benchmark
// binary): the file checks still work, every import or inspection throws one clear Error.
#include <fstream>

#include "core/error.h"
#include "io/vdb_import.h"

namespace voxel {
namespace {

[[noreturn]] void unsupported(const std::string& name)
{
    throw Error(name + ": this build has no OpenVDB support");
}

} // namespace

bool vdbSupported() { return false; }

bool isVdbFile(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    unsigned char head[8] = {};
    if (!in.read(reinterpret_cast<char*>(head), 8)) return false;
    static const unsigned char magic[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0}; // int64 0x56444220, little endian
    return std::equal(head, head + 8, magic);
}

VdbFileInfo inspectVdbFile(const std::filesystem::path& file) { unsupported(file.string()); }
std::vector<VdbGridInfo> inspectVdb(const std::filesystem::path& file) { unsupported(file.string()); }
VdbImportResult importVdb(const std::filesystem::path& file, const VdbImportOptions&) { unsupported(file.string()); }
VdbFileInfo inspectVdbBytes(std::string_view, const std::string& name) { unsupported(name); }
VdbImportResult importVdbBytes(std::string_view, const std::string& name, const VdbImportOptions&) { unsupported(name); }
std::vector<VdbBenchFigure> benchVdbImport(bool) { unsupported("vdb import benchmark"); }

} // namespace voxel
