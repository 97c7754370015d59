#!/usr/bin/env bash
# The test command: installs dependencies, builds, runs the whole GoogleTest suite under ctest on
# whatever Vulkan device is present (lavapipe without a GPU) with the Khronos validation layer on.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh -DVOXEL_BUILD_GAME=OFF
export VOXEL_VALIDATION=1
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 900
