// Depth-image comparison shared by the renderer tests: a pixel disagrees when one side hits and the
// other misses, or when the distances differ by more than absTol + relTol * reference.
#pragma once
#include <cmath>
#include <cstddef>
#include <vector>

namespace voxel::test {

inline size_t depthMismatches(const std::vector<float>& gpu, const std::vector<double>& reference, double absTol = 1e-3,
                              double relTol = 1e-4)
{
    size_t bad = 0;
    for (size_t i = 0; i < gpu.size(); ++i) {
        bool gpuMiss = std::isinf(gpu[i]), referenceMiss = std::isinf(reference[i]);
        if (gpuMiss != referenceMiss || (!gpuMiss && std::abs(double(gpu[i]) - reference[i]) > absTol + relTol * reference[i])) ++bad;
    }
    return bad;
}

} // namespace voxel::test
