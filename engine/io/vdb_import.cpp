// .vdb files to grid summaries and volumes. The file's layout is checked first (vdb_layout.cpp); then
// each grid is handed to OpenVDB on its own, as a minimal in-memory stream whose every size has been
// checked, and converted (vdb_convert.cpp). OpenVDB never sees the original bytes.
#include "io/vdb_import.h"

#include "io/image_io.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>

#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/Stream.h>
#include <openvdb/io/io.h>

#include "core/error.h"
#include "core/log.h"
#include "io/vdb_internal.h"
#include "io/vdb_layout.h"

namespace voxel {

namespace vdb {

void initializeOpenVdb()
{
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

} // namespace vdb

namespace {

static_assert(vdb::kMaxFileVersion == openvdb::OPENVDB_FILE_VERSION,
              "vdb_layout.cpp walks the file layout of this OpenVDB version; check it against the new reader");


std::string displayName(const vdb::GridLayout& g)
{
    return openvdb::io::GridDescriptor::nameAsString(g.uniqueName);
}

// One grid through OpenVDB, from a stream holding nothing else.
openvdb::GridBase::Ptr readGrid(const vdb::FileLayout& layout, int index, const std::string& name)
{
    const vdb::GridLayout& g = layout.grids[size_t(index)];
    const std::string what = concat(name, ": grid ", index, " '", g.name, "'");
    try {
        std::istringstream in(vdb::isolateGrid(layout, index));
        // A read past the end throws at once instead of leaving OpenVDB looping on a failed stream.
        in.exceptions(std::ios::failbit | std::ios::badbit);
        openvdb::io::Stream stream(in, /*delayLoad=*/false);
        openvdb::GridPtrVecPtr grids = stream.getGrids();
        if (!grids || grids->empty() || !grids->back()) throw Error(concat(what, ": OpenVDB returned no grid"));
        return grids->back();
    } catch (const Error&) {
        throw;
    } catch (const openvdb::Exception& e) {
        throw Error(concat(what, ": OpenVDB could not read it: ", e.what()));
    } catch (const std::ios_base::failure&) {
        throw Error(concat(what, ": its data ends early"));
    } catch (const std::bad_alloc&) {
        throw Error(concat(what, ": out of memory while reading it"));
    } catch (const std::exception& e) {
        throw Error(concat(what, ": could not be read: ", e.what()));
    }
}

// Returns false (and says why in info.transform) for a transform OpenVDB cannot invert.
bool describeTransform(const openvdb::math::Transform& xf, VdbGridInfo& info)
{
    const openvdb::Vec3d voxel = xf.voxelSize();
    info.voxelSize = glm::dvec3(voxel.x(), voxel.y(), voxel.z());
    info.linearTransform = xf.isLinear();
    openvdb::Mat4d m;
    try {
        m = xf.baseMap()->getAffineMap()->getMat4();
    } catch (const openvdb::Exception& e) {
        info.transform = concat(xf.mapType(), ", unusable: ", e.what());
        return false;
    }
    std::ostringstream text;
    text << xf.mapType() << ", index to world (rows; translation last) [";
    for (int r = 0; r < 4; ++r) {
        text << (r ? ", [" : "[");
        for (int c = 0; c < 4; ++c) {
            info.indexToWorld[r][c] = m(r, c); // OpenVDB's row-vector matrix is glm's column-major layout
            text << (c ? ", " : "") << m(r, c);
        }
        text << "]";
    }
    text << "]";
    info.transform = text.str();
    return true;
}

VdbGridInfo describe(const vdb::FileLayout& layout, const vdb::GridLayout& g, const openvdb::GridBase* grid)
{
    VdbGridInfo info;
    info.index = g.index;
    info.name = g.name;
    info.uniqueName = displayName(g);
    info.treeType = g.type;
    info.halfFloat = g.halfFloat;
    info.compression = vdb::compressionName(g.compression);
    if (grid) {
        info.valueType = grid->valueType();
        info.gridClass = openvdb::GridBase::gridClassToString(grid->getGridClass());
        info.activeVoxels = grid->activeVoxelCount();
        info.activeTiles = grid->baseTree().activeTileCount();
        const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
        info.empty = info.activeVoxels == 0 || box.empty();
        if (!info.empty) {
            info.bboxMin = glm::ivec3(box.min().x(), box.min().y(), box.min().z());
            info.bboxMax = glm::ivec3(box.max().x(), box.max().y(), box.max().z());
        }
        const bool usable = describeTransform(grid->constTransform(), info);
        info.importable = !info.empty && usable;
        if (info.empty) info.skipReason = "empty grid (no active voxels)";
        else if (!usable) info.skipReason = "its transform cannot be inverted";
        return info;
    }
    // Not read (point or unsupported grids): what the writer recorded in the grid's metadata.
    info.valueType = g.valueType.empty() ? g.type : g.valueType;
    info.gridClass = vdb::metaString(g.metadata, "class").value_or("unknown");
    info.countsFromMetadata = true;
    info.activeVoxels = uint64_t(std::max<int64_t>(0, vdb::metaInt64(g.metadata, "file_voxel_count").value_or(0)));
    const auto bmin = vdb::metaVec3i(g.metadata, "file_bbox_min");
    const auto bmax = vdb::metaVec3i(g.metadata, "file_bbox_max");
    info.empty = info.activeVoxels == 0 || !bmin || !bmax;
    if (!info.empty) {
        info.bboxMin = *bmin;
        info.bboxMax = *bmax;
    }
    try {
        std::istringstream in{std::string(g.transform)};
        in.exceptions(std::ios::failbit | std::ios::badbit);
        openvdb::io::setVersion(in, openvdb::VersionId(layout.libraryMajor, layout.libraryMinor), layout.fileVersion);
        openvdb::math::Transform xf;
        xf.read(in);
        describeTransform(xf, info);
    } catch (const std::exception& e) {
        info.transform = concat("unreadable (", e.what(), ")");
    }
    info.importable = false;
    info.skipReason = g.unsupported;
    return info;
}

std::string gridList(const vdb::FileLayout& layout)
{
    std::string list;
    for (const vdb::GridLayout& g : layout.grids)
        list += concat(list.empty() ? "" : ", ", g.index, " '", displayName(g), "' (", g.valueType.empty() ? g.type : g.valueType,
                       g.unsupported.empty() ? "" : ", not importable", ")");
    return list.empty() ? "no grids" : list;
}

bool allDigits(const std::string& s)
{
    return !s.empty() && s.size() < 10 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

struct Selected {
    int index = -1;
    openvdb::GridBase::Ptr grid;
};

Selected selectGrid(const vdb::FileLayout& layout, const std::string& wanted, const std::string& name)
{
    Selected s;
    if (wanted.empty()) {
        for (const vdb::GridLayout& g : layout.grids) {
            if (!g.treeChecked) continue;
            openvdb::GridBase::Ptr grid = readGrid(layout, g.index, name);
            if (grid->activeVoxelCount() == 0) continue;
            s.index = g.index;
            s.grid = grid;
            return s;
        }
        throw Error(concat(name, ": no importable grid (", gridList(layout), ")"));
    }
    for (const vdb::GridLayout& g : layout.grids) {
        if (g.name == wanted || g.uniqueName == wanted || displayName(g) == wanted) {
            s.index = g.index;
            break;
        }
    }
    if (s.index < 0 && allDigits(wanted) && std::stoul(wanted) < layout.grids.size()) s.index = std::stoi(wanted);
    if (s.index < 0) throw Error(concat(name, ": no grid '", wanted, "' (", gridList(layout), ")"));
    const vdb::GridLayout& g = layout.grids[size_t(s.index)];
    if (!g.treeChecked) throw Error(concat(name, ": grid '", displayName(g), "' cannot be imported: ", g.unsupported));
    s.grid = readGrid(layout, s.index, name);
    return s;
}

VdbFileInfo inspectLayout(std::string_view bytes, const std::string& name)
{
    vdb::initializeOpenVdb();
    const vdb::FileLayout layout = vdb::parseLayout(bytes, name);
    VdbFileInfo info;
    info.fileVersion = layout.fileVersion;
    info.libraryVersion = concat(layout.libraryMajor, ".", layout.libraryMinor);
    info.creator = vdb::metaString(layout.metadata, "creator").value_or("");
    for (const vdb::GridLayout& g : layout.grids) {
        openvdb::GridBase::Ptr grid;
        if (g.treeChecked) grid = readGrid(layout, g.index, name);
        info.grids.push_back(describe(layout, g, grid.get()));
    }
    return info;
}

VdbImportResult importLayout(std::string_view bytes, const std::string& name, const VdbImportOptions& options)
{
    vdb::initializeOpenVdb();
    if (options.progress) options.progress(0.0f);
    const vdb::FileLayout layout = vdb::parseLayout(bytes, name);
    if (options.progress) options.progress(0.1f);
    const Selected selected = selectGrid(layout, options.grid, name);
    if (options.progress) options.progress(0.3f);
    const vdb::GridLayout& g = layout.grids[size_t(selected.index)];
    VdbImportResult result = vdb::convertGrid(*selected.grid, options, concat(name, ": grid '", displayName(g), "'"));
    result.gridName = g.name;
    result.gridIndex = selected.index;
    return result;
}

// The API promises voxel::Error for bad input; OpenVDB's own exceptions (a singular transform met while
// describing or converting a grid, say) and allocation failures become one.
template <typename F>
auto guarded(const std::string& name, F&& f) -> decltype(f())
{
    try {
        return f();
    } catch (const Error&) {
        throw;
    } catch (const openvdb::Exception& e) {
        throw Error(concat(name, ": OpenVDB: ", e.what()));
    } catch (const std::bad_alloc&) {
        throw Error(concat(name, ": out of memory"));
    } catch (const std::exception& e) {
        throw Error(concat(name, ": ", e.what()));
    }
}

} // namespace

bool vdbSupported() { return true; }

bool isVdbFile(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    char head[8];
    return in.read(head, 8) && vdb::hasVdbMagic(std::string_view(head, 8));
}

VdbFileInfo inspectVdbBytes(std::string_view bytes, const std::string& name)
{
    return guarded(name, [&] { return inspectLayout(bytes, name); });
}

VdbImportResult importVdbBytes(std::string_view bytes, const std::string& name, const VdbImportOptions& options)
{
    return guarded(name, [&] { return importLayout(bytes, name, options); });
}

VdbFileInfo inspectVdbFile(const std::filesystem::path& file)
{
    return inspectVdbBytes(readFileBytes(file), file.string());
}

std::vector<VdbGridInfo> inspectVdb(const std::filesystem::path& file) { return inspectVdbFile(file).grids; }

VdbImportResult importVdb(const std::filesystem::path& file, const VdbImportOptions& options)
{
    return importVdbBytes(readFileBytes(file), file.string(), options);
}

} // namespace voxel
