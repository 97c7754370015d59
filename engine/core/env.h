// Environment switches (VOXEL_VALIDATION=1 and the like), read the same way everywhere.
#pragma once
#include <cstdlib>
#include <cstring>

namespace voxel {

// Whether the variable is set to something other than empty or "0".
inline bool envFlag(const char* name)
{
    const char* v = std::getenv(name);
    return v && *v && std::strcmp(v, "0") != 0;
}

} // namespace voxel
