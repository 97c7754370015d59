// libFuzzer entry for the native volume decoder: any bytes must decode or give one voxel::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/error.h"
#include "io/native_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    voxel::Palette palette;
    try {
        voxel::decodeNativeVolume(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.vvol", &palette);
    } catch (const voxel::Error&) {
    }
    return 0;
}
