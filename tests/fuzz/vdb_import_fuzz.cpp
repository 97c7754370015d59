// libFuzzer entry for the .vdb importer: any bytes go through inspection (every grid) and import (the
// first importable grid). A voxel::Error is the expected answer to bad input; a crash, a sanitizer
// report, any other exception, a timeout or running out of memory is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/error.h"
#include "core/log.h"
#include "io/vdb_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    static const bool quiet = [] {
        voxel::setLogLevel(voxel::LogLevel::Error);
        return true;
    }();
    (void)quiet;
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    try {
        voxel::inspectVdbBytes(bytes, "fuzz.vdb");
    } catch (const voxel::Error&) {
    }
    voxel::VdbImportOptions options;
    options.maxVoxels = uint64_t(1) << 24;
    options.threads = 1;
    try {
        voxel::importVdbBytes(bytes, "fuzz.vdb", options);
    } catch (const voxel::Error&) {
    }
    return 0;
}
