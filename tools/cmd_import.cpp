// `voxel import FILE.vdb --out FILE.vvol`: one grid of a .vdb file to a native volume file, with progress on
// a terminal.
#include <algorithm>
#include <cstdio>
#include <limits>
#include <sstream>

#include <unistd.h>

#include "core/error.h"
#include "core/log.h"
#include "io/native_volume.h"
#include "io/vdb_import.h"
#include "tools/commands.h"
#include "tools/outputs.h"

namespace voxel::tools {
namespace {

const char* kImportUsage =
    "usage: voxel import FILE.vdb --out FILE.vvol [options]\n"
    "Imports one grid of an OpenVDB file into the engine's native volume format.\n"
    "  --grid NAME|INDEX       grid to import (default: the first importable grid; see voxel info)\n"
    "  --voxel-size S          engine voxel edge in the file's world units (default: the grid's own);\n"
    "                          other sizes, rotations and non-uniform scales are resampled; a voxel\n"
    "                          larger than the grid's extent is an error\n"
    "  --as RULE               auto (default), levelset (value < 0), fog (value > threshold), active\n"
    "  --threshold T           fog threshold (default 0.01)\n"
    "  --vector-threshold T    vector grids: solid where |v| > T (default: where active)\n"
    "  --material M            material of solid voxels, 1..255 (default 1)\n"
    "  --materials V:M,...     value ranges to materials: value >= V gets M (largest V wins)\n"
    "  --max-voxels N          refuse dense volumes larger than N voxels (default 1073741824)\n"
    "  --threads N             worker threads (default: all)\n";

MaterialId parseMaterial(const std::string& text, const std::string& flag)
{
    std::optional<long> value = parseInteger(text);
    require(value && *value >= 1 && *value <= 255, concat(flag, ": expected a material 1..255, got '", text, "'"));
    return MaterialId(*value);
}

float parseFloat(const std::string& text, const std::string& flag)
{
    std::optional<double> value = parseNumber(text);
    require(value && std::isfinite(float(*value)), concat(flag, ": expected a number, got '", text, "'"));
    return float(*value);
}

std::vector<std::pair<float, MaterialId>> parseRanges(const std::string& text)
{
    std::vector<std::pair<float, MaterialId>> ranges;
    std::stringstream list(text);
    std::string item;
    while (std::getline(list, item, ',')) {
        const size_t colon = item.rfind(':');
        require(colon != std::string::npos && colon > 0,
                concat("--materials: expected VALUE:MATERIAL pairs separated by commas, got '", item, "'"));
        ranges.emplace_back(parseFloat(item.substr(0, colon), "--materials"),
                            parseMaterial(item.substr(colon + 1), "--materials"));
    }
    require(!ranges.empty(), "--materials: no VALUE:MATERIAL pairs given");
    return ranges;
}

uint64_t parseCount(const std::string& text, const std::string& flag)
{
    size_t used = 0;
    unsigned long long value = 0;
    try {
        value = std::stoull(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    require(used == text.size() && value > 0 && text[0] != '-', concat(flag, ": expected a positive integer, got '", text, "'"));
    return value;
}

// docs/vdb-import.md: a voxel larger than the asset is an error, not a one-voxel volume. The asset's
// size is the world box of its active voxels' extent (each voxel the unit cube around its index), as
// the importer bounds a resampled grid.
void checkVoxelFitsTheGrid(const std::string& file, int gridIndex, double voxelSize)
{
    const VdbFileInfo info = inspectVdbFile(file);
    require(gridIndex >= 0 && size_t(gridIndex) < info.grids.size(), concat(file, ": grid ", gridIndex, " not found"));
    const VdbGridInfo& grid = info.grids[size_t(gridIndex)];
    glm::dvec3 low(std::numeric_limits<double>::infinity()), high(-std::numeric_limits<double>::infinity());
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 index((corner & 1) ? grid.bboxMax.x + 0.5 : grid.bboxMin.x - 0.5, (corner & 2) ? grid.bboxMax.y + 0.5 : grid.bboxMin.y - 0.5,
                               (corner & 4) ? grid.bboxMax.z + 0.5 : grid.bboxMin.z - 0.5);
        const glm::dvec3 world = glm::dvec3(grid.indexToWorld * glm::dvec4(index, 1.0));
        low = glm::min(low, world);
        high = glm::max(high, world);
    }
    const glm::dvec3 extent = high - low;
    const double largest = std::max({extent.x, extent.y, extent.z});
    require(voxelSize <= largest, concat("--voxel-size ", voxelSize, ": larger than grid '", grid.uniqueName, "' itself (", extent.x, " x ", extent.y,
                                         " x ", extent.z, " in the file's units); the largest voxel size it takes is ", largest));
}

} // namespace

int runImport(const Args& args)
{
    const std::vector<std::string> files =
        checkArgs(args, {"--help"},
                  {"--out", "--grid", "--voxel-size", "--as", "--threshold", "--vector-threshold", "--material", "--materials",
                   "--max-voxels", "--threads"});
    if (hasFlag(args, "--help")) {
        std::fputs(kImportUsage, stdout);
        return 0;
    }
    require(files.size() == 1, concat("expected one FILE.vdb, got ", files.size(), " (see voxel import --help)"));
    const std::string out = flagValue(args, "--out");
    require(!out.empty(), "--out FILE is required (see voxel import --help)");
    OutputFiles outputs;
    outputs.addInput(files[0]);
    outputs.add("--out", out, ".vvol"); // the native volume format's extension (docs/native-format.md)

    VdbImportOptions options;
    options.grid = flagValue(args, "--grid");
    options.voxelSize = flagDouble(args, "--voxel-size", 0.0);
    require(std::isfinite(options.voxelSize) && options.voxelSize >= 0.0, "--voxel-size: expected a positive number");
    if (hasFlag(args, "--as")) options.rule = parseVdbSolidRule(flagValue(args, "--as"));
    if (hasFlag(args, "--threshold")) options.fogThreshold = parseFloat(flagValue(args, "--threshold"), "--threshold");
    if (hasFlag(args, "--vector-threshold")) {
        options.vectorThreshold = parseFloat(flagValue(args, "--vector-threshold"), "--vector-threshold");
        require(options.vectorThreshold >= 0.0f, "--vector-threshold: expected a number >= 0");
    }
    if (hasFlag(args, "--material")) options.material = parseMaterial(flagValue(args, "--material"), "--material");
    if (hasFlag(args, "--materials")) options.materialRanges = parseRanges(flagValue(args, "--materials"));
    if (hasFlag(args, "--max-voxels")) options.maxVoxels = parseCount(flagValue(args, "--max-voxels"), "--max-voxels");
    options.threads = flagInt(args, "--threads", 0);
    require(options.threads >= 0, "--threads: expected a count >= 0");

    // A progress line only where a person watches; scripts and logs get the summary alone.
    const bool terminal = ::isatty(STDERR_FILENO) == 1;
    int shown = -1;
    if (terminal) {
        options.progress = [&shown](float fraction) {
            const int percent = int(fraction * 100.0f);
            if (percent == shown) return;
            shown = percent;
            std::fprintf(stderr, "\rimporting... %3d%%", percent);
            std::fflush(stderr);
        };
    }
    VdbImportResult result;
    try {
        result = importVdb(files[0], options);
    } catch (...) {
        if (terminal && shown >= 0) std::fputs("\n", stderr);
        throw;
    }
    if (terminal) std::fputs("\r\033[K", stderr);

    if (options.voxelSize > 0.0) checkVoxelFitsTheGrid(files[0], result.gridIndex, options.voxelSize);
    outputs.stage(out, encodeNativeVolume(result.volume));
    outputs.commit();
    const glm::ivec3 s = result.volume.size();
    std::printf("%s: grid %d \"%s\" (%s rule%s) -> %d x %d x %d voxels, %llu solid, voxel size %g, index offset [%d, %d, %d], "
                "world origin [%g, %g, %g]\n",
                out.c_str(), result.gridIndex, result.gridName.c_str(), vdbSolidRuleName(result.rule),
                result.resampled ? ", resampled" : "", s.x, s.y, s.z, static_cast<unsigned long long>(result.solidVoxels),
                result.voxelSize, result.indexOffset.x, result.indexOffset.y, result.indexOffset.z, result.worldOrigin.x,
                result.worldOrigin.y, result.worldOrigin.z);
    return 0;
}

} // namespace voxel::tools
