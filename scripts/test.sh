#!/usr/bin/env bash
# The test command: installs dependencies, builds, builds and runs the example project against the
# installed package, then runs the whole GoogleTest suite under ctest on whatever Vulkan device is
# present (lavapipe without a GPU), all with the Khronos validation layer on.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh -DVOXEL_BUILD_GAME=ON
export VOXEL_VALIDATION=1

# The package as an outside project sees it: install, build examples/headless against the installed
# config (not the source tree) and run it on the entity scene.
prefix="$(mktemp -d)"
cmake --install build --prefix "$prefix" >/dev/null
cmake -S examples/headless -B build/example -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build build/example -j"$(nproc)" >/dev/null
build/example/headless_example scenes/entities.json build/example/entities.png
test -s build/example/entities.png
build/example/example_tests --gtest_brief=1
rm -rf "$prefix"
echo "example: built against the installed package and ran"

# Presentation and the sandbox in a real window: lavapipe presents to Xvfb (ctest runs the same
# tests without a display, where they are skipped).
xvfb-run -a build/voxel_tests --gtest_filter='Present.*:SandboxWindow.*' --gtest_brief=1

ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 900
