// require(): the check that throws voxel::Error (include/voxel/error.h) for what a user can get
// wrong. Tools catch it at the top, print its one-line message to stderr and exit non-zero.
#pragma once
#include <string>

#include "voxel/error.h"

namespace voxel {

// Throws Error(message) when condition is false; for user-facing checks, not internal invariants.
inline void require(bool condition, const std::string& message)
{
    if (!condition) throw Error(message);
}

} // namespace voxel
