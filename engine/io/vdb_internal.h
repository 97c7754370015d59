// The OpenVDB side of the importer, shared by vdb_import.cpp (files) and vdb_bench.cpp (in-memory grids).
// Internal to engine/io: the only header besides the vdb_*.cpp files that includes OpenVDB.
#pragma once
#include <string>

#include <openvdb/openvdb.h>

#include "io/vdb_import.h"

namespace voxel::vdb {

// openvdb::initialize(), once per process.
void initializeOpenVdb();

// Turns one grid into a dense volume as `options` say; `what` names the grid in errors
// ("scene.vdb: grid 'density'"). Limits OpenVDB's own threads to options.threads while it runs.
VdbImportResult convertGrid(const openvdb::GridBase& grid, const VdbImportOptions& options, const std::string& what);

} // namespace voxel::vdb
