#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: install what is missing, build, then
#  1. the built-in demo headless: splice the demo's stereo frames, render the DK2 view
#     (out/demo/hmd_panoramic.png, hmd_direct.png, atlas_*.png);
#  2. the whole system in one process: the simulated iCub, an emulated 100 ms link and
#     the operator's display loop with a scripted head motion, after the warm-up sweep
#     (out/sim/hmd.avi, out/sim/frames.csv). With a display, add --window to see it live.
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
sim=${SIM_DIR:-out/sim}
"$build/app/panoview" sim --duration "${SIM_SECONDS:-25}" --out "$sim" --video "$sim/hmd.avi"
echo "sim: wrote $sim/hmd.avi (the operator's DK2 view) and $sim/frames.csv (one line per display refresh)"
