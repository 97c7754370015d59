#!/usr/bin/env bash
# The main job: installs dependencies, builds, and runs the sandbox demo on the thesis scene: in a
# window where there is a display, otherwise headless, playing a recorded session of carving and
# painting and writing the first and last frames as screenshots.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh -DVOXEL_BUILD_GAME=ON
mkdir -p out
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]]; then
  ./build/voxel-sandbox --scene scenes/thesis.json
else
  ./build/voxel-sandbox --headless --scene scenes/thesis.json --script game/scripts/demo.json --width 1280 --height 720 \
    --before out/sandbox-before.png --screenshot out/sandbox-after.png
  echo "demo: no display, so the sandbox played game/scripts/demo.json headless:"
  echo "      $(pwd)/out/sandbox-before.png (first frame) and $(pwd)/out/sandbox-after.png (after the carves)"
fi
