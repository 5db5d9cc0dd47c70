#!/usr/bin/env bash
# Regenerates golden_images/*.png from the current renderer. Review every changed image
# before committing it (git diff --stat golden_images; open each PNG): a golden is a
# record of a picture someone checked, not whatever the code produced.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
cmake --build "$build" --target test_renderer test_sim
PANOVIEW_UPDATE_GOLDENS=1 "$build/tests/test_renderer" --gtest_filter='Golden.*'
PANOVIEW_UPDATE_GOLDENS=1 "$build/tests/test_sim" --gtest_filter='Sim.Golden*'
git status --short golden_images
