// GoogleTest support for programs built on the engine (link VoxelEngine::testing): a fixture that
// brings an engine up with the validation layer on and fails the test on any validation message,
// and checks of rendered images, depth maps and the engine's voxel invariants that write a diff
// image when they fail.
#pragma once
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "voxel/engine.h"

namespace voxel::testing {

// One engine for the whole test program (bringing a device up costs more than most tests), made on
// first use with validation on: on lavapipe where there is no GPU, else on VOXEL_DEVICE's choice.
Engine& sharedEngine();

// Fails the test when the validation layer said anything during it.
class EngineTest : public ::testing::Test {
protected:
    void SetUp() override;
    void TearDown() override;
    Engine& engine() { return sharedEngine(); }

private:
    size_t messagesBefore_ = 0;
};

// Advances the engine n frames.
void runFrames(Engine& engine, int frames);

// RGBA8 images of width x height (top row first) agree when no channel of any pixel differs by more
// than `channelTolerance`, except at most `maxPixels` pixels. On failure a diff image (the actual
// image, differing pixels in magenta) is written to `diffImage` when given.
::testing::AssertionResult imagesMatch(const std::vector<uint8_t>& actual, const std::vector<uint8_t>& expected, int width, int height,
                                       int channelTolerance = 0, size_t maxPixels = 0, const std::filesystem::path& diffImage = {});

// Depth maps agree where both miss (+inf) or both hit within absolute + relative * expected, except
// at most `maxPixels` pixels (edge pixels of voxel faces may fall either way). On failure a diff
// image (grey where they agree, red where only one hits, yellow where they differ) is written to
// `diffImage` when given.
::testing::AssertionResult depthsMatch(const std::vector<float>& actual, const std::vector<double>& expected, int width, int height,
                                       double absolute = 1e-3, double relative = 1e-4, size_t maxPixels = 0,
                                       const std::filesystem::path& diffImage = {});

// The engine's invariants (Engine::checkInvariants) as an assertion.
::testing::AssertionResult voxelInvariantsHold(const Engine& engine);

} // namespace voxel::testing
