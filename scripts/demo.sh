#!/usr/bin/env bash
# The main job: installs dependencies, builds, and runs the demo. Until the sandbox game lands this
# renders the thesis test scene (512^3) with shadows and reflections, plus depth and heat map.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out
./build/voxel render scenes/thesis.json --out out/thesis.png --depth out/thesis-depth.pfm --heatmap out/thesis-heat.png
echo "demo: wrote $(pwd)/out/thesis.png (and thesis-depth.pfm, thesis-heat.png)"
