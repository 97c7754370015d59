#!/bin/bash
# Times several builds of `voxel` against each other: their render rows in turn, round after round,
# one line per row ("binary mode size ms"), short enough for a device call's output tail. Builds are
# compared only within one run: a GPU's clock and the driver's code layout move between runs.
#
# usage: scripts/bench-compare.sh [--rounds N] [--modes LIST] [--sizes LIST] [--frames N] [--world N | --scene FILE] BINARY...
#   e.g. scripts/bench-compare.sh --rounds 2 --modes octree --sizes 3840x2160 .bench/main .bench/candidate
set -euo pipefail

rounds=2 modes=octree sizes=3840x2160 frames=30 world=512 scene=
while [[ $# -gt 0 && $1 == --* ]]; do
    [[ $# -ge 2 ]] || { echo "bench-compare: $1 needs a value" >&2; exit 2; }
    case $1 in
        --rounds) rounds=$2 ;;
        --modes) modes=$2 ;;
        --sizes) sizes=$2 ;;
        --frames) frames=$2 ;;
        --world) world=$2 ;;
        --scene) scene=$2 ;;
        *) echo "bench-compare: unknown option $1" >&2; exit 2 ;;
    esac
    shift 2
done
[[ $# -ge 1 ]] || { echo "bench-compare: name at least one voxel binary" >&2; exit 2; }
[[ $rounds =~ ^[1-9][0-9]*$ ]] || { echo "bench-compare: --rounds must be a positive count" >&2; exit 2; }
for binary in "$@"; do
    [[ -x $binary ]] || { echo "bench-compare: $binary is not an executable" >&2; exit 2; }
done

for ((round = 1; round <= rounds; ++round)); do
    for binary in "$@"; do
        # A failing build prints its own error and stops the comparison (set -o pipefail).
        # The thesis scene at --world's size, or a scene file's world.
        if [[ -n $scene ]]; then source=(--scene "$scene"); else source=(--world "$world"); fi
        "$binary" bench --only render "${source[@]}" --modes "$modes" --sizes "$sizes" --frames "$frames" |
            awk -v binary="$(basename "$binary")" '
                # A render row: "render", the mode (may hold spaces), the size, the milliseconds.
                $1 == "render" { for (k = 3; k < NF; ++k) if ($k ~ /^[0-9]+x[0-9]+$/) {
                    mode = $2; for (j = 3; j < k; ++j) mode = mode "-" $j
                    print binary, mode, $k, $(k + 1); break } }'
    done
done
