#!/usr/bin/env bash
# Where a renderer benchmark's time goes inside llvmpipe's JIT'd shaders, which carry no
# symbols: samples one benchmark in its steady state with perf (every thread), splits them
# by thread and library, finds the JIT'd functions the raster threads spend most in,
# disassembles them from the live process with gdb, and prints each with its samples per
# instruction (the hottest lines first) and its vector gathers (a filtered lookup on
# llvmpipe is four). docs/performance.md's profiles of the stereo pass and the splice were taken so.
#   scripts/profile-jit.sh 'BM_StereoPassDk2/real_time' [seconds]
# Environment settings (PANOVIEW_*) pass through to the benchmark. Needs perf and gdb
# (Debian: linux-perf, gdb; not part of the build), perf_event_paranoid <= 2, and a
# built bench (scripts/build.sh). Output under build/profile-jit/.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 1 ]; then
  sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
fi
filter=$1 seconds=${2:-5}
bench="${BUILD_DIR:-build}/bench/panoview_bench"
out="${BUILD_DIR:-build}/profile-jit"
[ -x "$bench" ] || { echo "profile-jit: $bench not built (scripts/build.sh)" >&2; exit 1; }
for tool in perf gdb python3; do
  command -v "$tool" >/dev/null || { echo "profile-jit: needs $tool (Debian: apt-get install linux-perf gdb)" >&2; exit 1; }
done
mkdir -p "$out"
# One long run: Google Benchmark's estimation runs (each a fresh renderer, with its start-up
# allocations) are over well before the window starts.
"$bench" --benchmark_filter="$filter" --benchmark_min_time=$((seconds + 40)) >"$out/bench.txt" 2>&1 &
pid=$!
trap 'kill $pid 2>/dev/null || true' EXIT
sleep 20
kill -0 $pid 2>/dev/null || { echo "profile-jit: the benchmark ended early:" >&2; cat "$out/bench.txt" >&2; exit 1; }
perf record -q -p $pid -o "$out/perf.data" -- sleep "$seconds" 2>/dev/null
perf report -i "$out/perf.data" --sort comm,dso --stdio 2>/dev/null | grep -v '^#' | grep -v '^$' | head -12
perf script -i "$out/perf.data" -F comm,ip 2>/dev/null >"$out/samples.txt"
cp "/proc/$pid/maps" "$out/maps.txt"
# The hottest anonymous executable mappings: llvmpipe's JIT code, whichever thread ran it
# (fragment shaders on the llvmpipe-N raster threads, compute shaders on llvmpipe's
# compute pool, whose threads carry the process's name).
python3 - "$out" >"$out/regions.txt" <<'EOF'
import collections, sys
out = sys.argv[1]
maps = []
for line in open(f"{out}/maps.txt"):
    f = line.split()
    lo, hi = (int(x, 16) for x in f[0].split("-"))
    if f[1].startswith("r-x") and len(f) < 6:
        maps.append((lo, hi))
hits = collections.Counter()
total = 0
for line in open(f"{out}/samples.txt"):
    f = line.split()
    if len(f) < 2:
        continue
    ip = int(f[-1], 16)
    for lo, hi in maps:
        if lo <= ip < hi:
            hits[(lo, hi)] += 1
            total += 1
            break
for (lo, hi), n in hits.most_common(3):
    print(f"{lo:x} {hi:x} {100.0 * n / max(total, 1):.1f}")
EOF
n=0
while read -r lo hi share; do
  n=$((n + 1))
  gdb -p $pid -batch -ex "x/$(( (0x$hi - 0x$lo) / 2 ))i 0x$lo" 2>/dev/null | grep '^ *0x' >"$out/jit$n.s" || true
  python3 - "$out" "$n" "$lo" "$hi" "$share" <<'EOF'
import collections, re, sys
out, n, lo, hi, share = sys.argv[1], sys.argv[2], int(sys.argv[3], 16), int(sys.argv[4], 16), sys.argv[5]
hits = collections.Counter()
for line in open(f"{out}/samples.txt"):
    f = line.split()
    if len(f) >= 2:
        hits[int(f[-1], 16)] += 1
rows = []
for line in open(f"{out}/jit{n}.s"):
    m = re.match(r"\s*(0x[0-9a-f]+)[^:]*:\s*(.*)", line)
    if m and lo <= int(m.group(1), 16) < hi:
        rows.append((int(m.group(1), 16), m.group(2).strip()))
with open(f"{out}/jit{n}.annotated", "w") as f:
    for a, ins in rows:
        f.write(f"{hits[a]:6d} {a:x} {ins}\n")
in_fn = sum(hits[a] for a, _ in rows)
gathers = sum(1 for _, ins in rows if "gather" in ins)
# Samples land on the instruction after the one that stalled: count a gather's successor with it.
near = sum(hits[rows[i + 1][0]] + hits[a] for i, (a, ins) in enumerate(rows[:-1]) if "gather" in ins)
print(f"\nJIT code {lo:x}-{hi:x}: {share}% of the samples in JIT code, {len(rows)} instructions, "
      f"{gathers} gathers holding {100.0 * near / max(in_fn, 1):.0f}% of its samples ({out}/jit{n}.annotated)")
for a, ins in sorted(rows, key=lambda r: -hits[r[0]])[:8]:
    print(f"  {hits[a]:6d} {a:x} {ins}")
EOF
done <"$out/regions.txt"
