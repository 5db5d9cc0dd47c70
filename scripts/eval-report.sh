#!/usr/bin/env bash
# Regenerates docs/evaluation.md's measured tables and figures from one fresh run of
# `panoview eval` on the current code: builds, runs the evaluation (about 15 minutes on two
# cores; the machine should be otherwise idle, since every run is timed in real time), and
# splices its report, which names the commit, the machine and the GL driver, into the doc.
#   scripts/eval-report.sh [OUT]        (default out/eval-report)
# Review `git diff docs/` (and the figures) before committing, as with goldens.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/eval-report}
build=${BUILD_DIR:-build}
scripts/build.sh
"$build/app/panoview" eval --preset paper,stock --period 4 --trials 2 --duration 10 --stamp-offsets 0,20,40 --out "$out"
cmake -DREPORT="$out" -DDOC=docs/evaluation.md -P cmake/splice_report.cmake
git status --short docs
