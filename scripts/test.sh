#!/usr/bin/env bash
# Builds everything and runs the whole test suite (pure tests and headless GL tests on
# whatever EGL driver is present: Mesa llvmpipe on machines without a GPU).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
build=${BUILD_DIR:-build}
"$build/app/panoview" info
ctest --test-dir "$build" -j "$(nproc)" --output-on-failure --timeout 300
