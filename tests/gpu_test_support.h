// Shared GPU test fixture: one Vulkan context (lavapipe in CI) with the Khronos validation layer on,
// and a check after every test that the layer said nothing.
#pragma once
#include <memory>

#include <gtest/gtest.h>

#include "gpu/context.h"

namespace voxel::test {

inline gpu::Context& sharedContext()
{
    static std::unique_ptr<gpu::Context> context = [] {
        gpu::ContextDesc desc;
        desc.validation = true;
        return std::make_unique<gpu::Context>(desc);
    }();
    return *context;
}

class GpuTest : public ::testing::Test {
protected:
    void SetUp() override { sharedContext().clearValidationMessages(); }
    void TearDown() override
    {
        auto messages = sharedContext().validationMessages();
        EXPECT_EQ(messages.size(), 0u) << "validation: " << (messages.empty() ? "" : messages.front());
    }
    gpu::Context& context() { return sharedContext(); }
};

} // namespace voxel::test
