#!/usr/bin/env bash
# The main job on the quick scene: pack, shear, avalanche statistics, figures, into out/.
# Usage: scripts/quick.sh [BUILD_DIR]   (default build/release)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build/release}
bin=$build/app/avalanche
out=$here/out
mkdir -p "$out"
"$bin" run "$here/scenes/quick.toml" -o "$out/quick.h5" --overwrite
"$bin" analyze "$out/quick.h5" -o "$out/quick-stats.h5" --json "$out/quick-summary.json"
"$bin" figures "$out/quick-stats.h5" -o "$out/figures"
echo "quick: run file out/quick.h5, statistics out/quick-stats.h5, figures in out/figures/"
