// `voxel info FILE`: what a .vdb file (every grid, with the figures `vdb_print -l -m` gives) or a
// native volume file holds.
#include <array>
#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "io/image_io.h"
#include "io/native_volume.h"
#include "io/vdb_import.h"
#include "tools/commands.h"

namespace voxel::tools {
namespace {

const char* kInfoUsage =
    "usage: voxel info FILE\n"
    "Prints what FILE holds. For a .vdb file: every grid's name, value type, class, bounding box of\n"
    "the active voxels, active voxel and tile counts, voxel size, transform and whether `voxel import`\n"
    "takes it with its default options (found by importing it), with the importer's reason if not. For a\n"
    "native volume file: size, solid voxel count and the materials used.\n";

std::string vec(glm::ivec3 v) { return concat("[", v.x, ", ", v.y, ", ", v.z, "]"); }

// Whether `voxel import FILE --grid INDEX` takes the grid: the importer's verdict itself, so the two
// never disagree (a fog grid with no value over the threshold passes every check of the layout).
std::string importVerdict(const std::string& bytes, const std::string& file, const VdbGridInfo& grid)
{
    if (!grid.importable) return concat("no, ", grid.skipReason);
    VdbImportOptions options;
    options.grid = std::to_string(grid.index);
    try {
        importVdbBytes(bytes, file, options);
    } catch (const Error& e) {
        // The importer names the file and the grid, which the listing already shows.
        std::string reason = e.what();
        const std::string prefix = concat(file, ": grid '", grid.uniqueName, "': ");
        if (reason.rfind(prefix, 0) == 0) reason = reason.substr(prefix.size());
        return concat("no, ", reason);
    }
    return "yes";
}

void printVdb(const std::string& file)
{
    const std::string bytes = readFileBytes(file);
    const VdbFileInfo info = inspectVdbBytes(bytes, file);
    std::printf("%s: OpenVDB file, format %u, written by library %s%s%s, %zu grid%s\n", file.c_str(), info.fileVersion,
                info.libraryVersion.c_str(), info.creator.empty() ? "" : " via ", info.creator.c_str(), info.grids.size(),
                info.grids.size() == 1 ? "" : "s");
    for (const VdbGridInfo& g : info.grids) {
        std::printf("\ngrid %d: \"%s\"%s\n", g.index, g.name.c_str(),
                    g.uniqueName != g.name ? concat(" (select as \"", g.uniqueName, "\" or ", g.index, ")").c_str() : "");
        std::printf("  type:            %s (values %s%s), class %s\n", g.treeType.c_str(), g.valueType.c_str(),
                    g.halfFloat ? ", stored as half floats" : "", g.gridClass.c_str());
        std::printf("  compression:     %s\n", g.compression.c_str());
        const char* source = g.countsFromMetadata ? " (from the file's metadata)" : "";
        std::printf("  active voxels:   %llu%s\n", static_cast<unsigned long long>(g.activeVoxels), source);
        if (g.countsFromMetadata)
            std::printf("  active tiles:    not counted (tree not read)\n");
        else
            std::printf("  active tiles:    %llu\n", static_cast<unsigned long long>(g.activeTiles));
        if (g.empty) {
            std::printf("  bounding box:    empty\n");
        } else {
            const glm::ivec3 dim = g.bboxMax - g.bboxMin + 1;
            std::printf("  bounding box:    %s -> %s (%d x %d x %d)%s\n", vec(g.bboxMin).c_str(), vec(g.bboxMax).c_str(), dim.x,
                        dim.y, dim.z, source);
        }
        if (g.voxelSize.x == g.voxelSize.y && g.voxelSize.y == g.voxelSize.z)
            std::printf("  voxel size:      %g\n", g.voxelSize.x);
        else
            std::printf("  voxel size:      [%g, %g, %g]\n", g.voxelSize.x, g.voxelSize.y, g.voxelSize.z);
        std::printf("  transform:       %s\n", g.transform.c_str());
        std::printf("  import:          %s\n", importVerdict(bytes, file, g).c_str());
    }
}

void printNative(const std::string& file)
{
    NativeVolumeHeader header;
    const VoxelVolume volume = readNativeVolume(file, nullptr, &header);
    std::array<uint64_t, 256> counts{};
    for (MaterialId m : volume.data()) ++counts[m];
    const glm::ivec3 s = volume.size();
    std::printf("%s: native volume file, format %u, %d x %d x %d voxels, %llu solid, %s, %llu compressed bytes\n",
                file.c_str(), header.version, s.x, s.y, s.z, static_cast<unsigned long long>(header.solidVoxels),
                header.hasPalette ? "with palette" : "no palette", static_cast<unsigned long long>(header.compressedBytes));
    std::printf("materials used:");
    for (int m = 1; m < 256; ++m)
        if (counts[size_t(m)]) std::printf(" %d (%llu voxels)", m, static_cast<unsigned long long>(counts[size_t(m)]));
    std::printf("%s\n", header.solidVoxels ? "" : " none");
}

} // namespace

int runInfo(const Args& args)
{
    const std::vector<std::string> files = checkArgs(args, {"--help"}, {});
    if (hasFlag(args, "--help")) {
        std::fputs(kInfoUsage, stdout);
        return 0;
    }
    require(files.size() == 1, concat("expected one FILE, got ", files.size(), " (see voxel info --help)"));
    const std::string& file = files[0];
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) throw Error(concat(file, ": no such file"));
    if (std::filesystem::is_directory(file, ec)) throw Error(concat(file, ": is a directory, not a file"));
    if (std::filesystem::file_size(file, ec) == 0) throw Error(concat(file, ": empty file"));
    if (isNativeVolumeFile(file))
        printNative(file);
    else if (isVdbFile(file))
        printVdb(file);
    else
        throw Error(concat(file, ": neither a .vdb nor a native volume file"));
    return 0;
}

} // namespace voxel::tools
