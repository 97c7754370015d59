// Error type for everything a user can get wrong (bad files, bad scene keys, absurd sizes).
// Tools catch it at the top, print its one-line message to stderr and exit non-zero.
#pragma once
#include <stdexcept>
#include <string>

namespace voxel {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Throws Error(message) when condition is false; for user-facing checks, not internal invariants.
inline void require(bool condition, const std::string& message)
{
    if (!condition) throw Error(message);
}

} // namespace voxel
