// The one exception the engine throws for what a user can get wrong (bad files, bad scene keys,
// absurd sizes): its message is one line naming the file, key or argument at fault.
#pragma once
#include <stdexcept>

namespace voxel {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

} // namespace voxel
