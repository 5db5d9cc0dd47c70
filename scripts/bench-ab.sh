#!/usr/bin/env bash
# Interleaved A/B of renderer benchmarks under two settings, for this project's noisy VMs
# (the same binary drifts by up to 15 % within an hour, so before/after runs an hour apart
# say little). Each round runs both sides on the same build, A first in odd rounds and B
# first in even ones (so a drift favours neither), and prints every benchmark's median of
# 3 per round and side.
#   scripts/bench-ab.sh 'PANOVIEW_LENS_GRID_MERGE=0' 'PANOVIEW_LENS_GRID_MERGE=2' 'BM_StereoPassHeadset' [rounds]
# A side is a space-separated list of VAR=value (or '-' for the defaults); the settings the
# benchmarks read are listed at the top of bench/bench_renderer.cpp. Build first
# (scripts/build.sh); nothing else should run on the machine meanwhile. For two renderer
# settings in one build, BM_PairedAB (bench/bench_renderer.cpp) alternates frames in one
# process and resolves differences this script cannot (about 0.2 ms, DK2).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 3 ]; then
  sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
fi
side_a=$1 side_b=$2 filter=$3 rounds=${4:-2}
bench="${BUILD_DIR:-build}/bench/panoview_bench"
[ -x "$bench" ] || { echo "bench-ab: $bench not built (scripts/build.sh)" >&2; exit 1; }
run_side() {
  local -a vars=()
  [ "$1" = "-" ] || read -r -a vars <<< "$1"
  env "${vars[@]}" "$bench" --benchmark_filter="$filter" --benchmark_repetitions=3 \
    --benchmark_report_aggregates_only=true 2>/dev/null |
    awk -v side="$1" -v round="$2" '$1 ~ /_median$/ { sub(/_median$/, "", $1); printf "round %s  %-28s %-60s %8s %s\n", round, side, $1, $2, $3 }'
}
for ((r = 1; r <= rounds; ++r)); do
  if ((r % 2)); then
    run_side "$side_a" "$r"; run_side "$side_b" "$r"
  else
    run_side "$side_b" "$r"; run_side "$side_a" "$r"
  fi
done
