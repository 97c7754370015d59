// voxel::testing: the shared validated engine, frame runs, and image, depth and invariant checks
// that say what differs and write a diff image.
#include "voxel/testing.h"

#include <cmath>
#include <cstdlib>

#include "voxel/image.h"

namespace voxel::testing {

Engine& sharedEngine()
{
    static Engine engine([] {
        EngineDesc desc;
        desc.validation = true;
        if (const char* device = std::getenv("VOXEL_DEVICE")) desc.device = device;
        return desc;
    }());
    return engine;
}

void EngineTest::SetUp() { messagesBefore_ = engine().validationMessageCount(); }

void EngineTest::TearDown()
{
    const size_t messages = engine().validationMessageCount() - messagesBefore_;
    EXPECT_EQ(messages, 0u) << messages << " Vulkan validation message(s) during the test; see the log";
}

void runFrames(Engine& engine, int frames)
{
    for (int i = 0; i < frames; ++i) engine.step();
}

::testing::AssertionResult imagesMatch(const std::vector<uint8_t>& actual, const std::vector<uint8_t>& expected, int width, int height,
                                       int channelTolerance, size_t maxPixels, const std::filesystem::path& diffImage)
{
    const size_t pixels = size_t(width) * size_t(height);
    if (actual.size() != pixels * 4 || expected.size() != pixels * 4)
        return ::testing::AssertionFailure() << "image sizes differ: " << actual.size() << " and " << expected.size() << " bytes for " << width << "x"
                                             << height << " RGBA";
    std::vector<uint8_t> diff = actual;
    size_t differing = 0;
    int worst = 0;
    for (size_t p = 0; p < pixels; ++p) {
        int largest = 0;
        for (int c = 0; c < 4; ++c) largest = std::max(largest, std::abs(int(actual[p * 4 + c]) - int(expected[p * 4 + c])));
        worst = std::max(worst, largest);
        if (largest > channelTolerance) {
            ++differing;
            diff[p * 4 + 0] = 255, diff[p * 4 + 1] = 0, diff[p * 4 + 2] = 255, diff[p * 4 + 3] = 255;
        }
    }
    if (differing <= maxPixels) return ::testing::AssertionSuccess();
    auto failure = ::testing::AssertionFailure() << differing << " of " << pixels << " pixels differ by more than " << channelTolerance
                                                 << " (largest difference " << worst << ", allowed " << maxPixels << " pixels)";
    if (!diffImage.empty()) {
        writePng(diffImage, width, height, diff);
        failure << "; diff image: " << diffImage.string();
    }
    return failure;
}

::testing::AssertionResult depthsMatch(const std::vector<float>& actual, const std::vector<double>& expected, int width, int height,
                                       double absolute, double relative, size_t maxPixels, const std::filesystem::path& diffImage)
{
    const size_t pixels = size_t(width) * size_t(height);
    if (actual.size() != pixels || expected.size() != pixels)
        return ::testing::AssertionFailure() << "depth sizes differ: " << actual.size() << " and " << expected.size() << " values for " << width << "x"
                                             << height;
    std::vector<uint8_t> diff(pixels * 4, 255);
    size_t missed = 0, off = 0;
    for (size_t p = 0; p < pixels; ++p) {
        const bool actualMiss = std::isinf(actual[p]), expectedMiss = std::isinf(expected[p]);
        uint8_t* out = &diff[p * 4];
        if (actualMiss != expectedMiss) {
            ++missed;
            out[0] = 255, out[1] = 0, out[2] = 0;
        } else if (!actualMiss && std::abs(double(actual[p]) - expected[p]) > absolute + relative * expected[p]) {
            ++off;
            out[0] = 255, out[1] = 220, out[2] = 0;
        } else {
            out[0] = out[1] = out[2] = expectedMiss ? 40 : 160;
        }
    }
    if (missed + off <= maxPixels) return ::testing::AssertionSuccess();
    auto failure = ::testing::AssertionFailure() << missed << " pixels hit on one side only and " << off << " differ in distance, of " << pixels
                                                 << " (allowed " << maxPixels << ")";
    if (!diffImage.empty()) {
        writePng(diffImage, width, height, diff);
        failure << "; diff image: " << diffImage.string();
    }
    return failure;
}

::testing::AssertionResult voxelInvariantsHold(const Engine& engine)
{
    const std::vector<std::string> violations = engine.checkInvariants();
    if (violations.empty()) return ::testing::AssertionSuccess();
    auto failure = ::testing::AssertionFailure();
    for (const std::string& line : violations) failure << line << "\n";
    return failure;
}

} // namespace voxel::testing
