#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: install what is missing, build, and run
# the built-in demo headless (splice the demo's stereo frames, render the DK2 view).
# Output: out/demo/hmd_panoramic.png, hmd_direct.png, atlas_left.png, atlas_right.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
build=${BUILD_DIR:-build}
out=${OUT_DIR:-out/demo}
"$build/app/panoview" render --frames assets/demo --hmd dk2 --yaw 10 --pitch 5 \
  --overlay footprint --out "$out/hmd_panoramic.png"
"$build/app/panoview" render --frames assets/demo --hmd dk2 --yaw 10 --pitch 5 \
  --mode direct --out "$out/hmd_direct.png" --atlas-dir "$out/direct"
echo "demo: wrote $out/hmd_panoramic.png (panoramic), $out/hmd_direct.png (direct) and $out/atlas_*.png"
