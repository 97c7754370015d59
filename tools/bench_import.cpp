// `voxel bench` import suite: grid-to-volume throughput against OpenVDB's copyToDense and a whole-file
// import (the measuring lives in engine/io/vdb_bench.cpp, the only place that may include OpenVDB).
#include "core/error.h"
#include "io/vdb_import.h"
#include "tools/bench.h"

namespace voxel::tools {

void benchImport(const BenchOptions& options, std::vector<BenchRow>& rows)
{
    try {
        for (const VdbBenchFigure& figure : benchVdbImport(options.quick))
            rows.push_back({"import", figure.name, figure.value, figure.unit, figure.detail});
    } catch (const Error& e) {
        // A build without OpenVDB still runs the other suites.
        rows.push_back({"import", "vdb import", 0.0, "unavailable", e.what()});
    }
}

} // namespace voxel::tools
