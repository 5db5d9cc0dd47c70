#!/usr/bin/env bash
# Builds and runs the whole benchmark suite: renderer stages and the OpenCV peer, network
# stages, and the memory report. Results (console and JSON) go to build/bench-results/;
# copy the figures, with the machine and GL renderer, into docs/performance.md.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
build=${BUILD_DIR:-build}
out="$build/bench-results"
mkdir -p "$out"
"$build/app/panoview" info 2>&1 | tee "$out/info.txt"  # (its report goes to the log, stderr)
"$build/bench/panoview_bench" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_enable_random_interleaving=true \
  --benchmark_out="$out/renderer.json" --benchmark_out_format=json "$@" | tee "$out/renderer.txt"
"$build/bench/panoview_bench_net" --benchmark_out="$out/net.json" --benchmark_out_format=json | tee "$out/net.txt"
"$build/bench/panoview_bench_sim" --benchmark_out="$out/sim.json" --benchmark_out_format=json | tee "$out/sim.txt"
"$build/bench/panoview_bench_memory" --frames 1000 | tee "$out/memory.md"
