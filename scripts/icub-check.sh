#!/usr/bin/env bash
# A lab's first check of panoview against its own robot's YARP, read only: nothing is ever
# commanded. Runs `panoview robot --source yarp --yarp-read-only` and an operator on this
# machine for SECONDS, then says what arrived: each eye's frames, how far apart the two
# cameras' capture times are, the range of orientations the stamps carried (move the head
# by hand or with yarpmotorgui meanwhile), and whether the head state and the torso came.
#
#   scripts/icub-check.sh HOST:PORT [ROBOT_PREFIX] [SECONDS] [-- extra panoview robot options]
#   e.g. scripts/icub-check.sh 10.0.0.2:10000 /icub 20 -- --yarp-wire 3 --yarp-rpc /head/rpc:i \
#            --left-camera left.yaml --right-camera right.yaml
#
# Exits non-zero when an eye sent nothing. Logs and the received frames: out/icub-check/.
set -u
cd "$(dirname "$0")/.."
[ $# -ge 1 ] || { sed -n '2,12p' "$0"; exit 2; }
ns=$1; shift
robot=/icub; secs=20
if [ $# -gt 0 ] && [ "$1" != -- ]; then robot=$1; shift; fi
if [ $# -gt 0 ] && [ "$1" != -- ]; then secs=$1; shift; fi
[ "${1:-}" = -- ] && shift
panoview=${PANOVIEW:-build/app/panoview}
[ -x "$panoview" ] || { echo "icub-check: no $panoview (bash scripts/build.sh first, or set PANOVIEW)"; exit 2; }
out=out/icub-check
rm -rf "$out"; mkdir -p "$out"
"$panoview" robot --source yarp --yarp-robot "$robot" --yarp-name-server "$ns" --yarp-read-only \
  --listen 127.0.0.1:0 --duration $((secs + 6)) "$@" > "$out/robot.log" 2>&1 &
rpid=$!
port=
for _ in $(seq 100); do
  port=$(sed -n 's/.*listening on 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$out/robot.log" | head -n 1)
  [ -n "$port" ] && break
  kill -0 "$rpid" 2>/dev/null || break
  sleep 0.1
done
[ -n "$port" ] || { echo "icub-check: panoview robot did not start:"; tail -n 20 "$out/robot.log"; exit 1; }
"$panoview" operator --connect "127.0.0.1:$port" --duration "$secs" --dump "$out/frames" > "$out/operator.log" 2>&1
kill -TERM "$rpid" 2>/dev/null; wait "$rpid" 2>/dev/null
echo "robot side's last report:"
grep "yarp: [0-9]*+[0-9]* frames" "$out/robot.log" | tail -n 1 | sed 's/.*; yarp:/  yarp:/'
grep -h "torso" "$out/robot.log" | head -n 1 | sed 's/^.*\] /  /'
idx=$out/frames/index.csv
[ -f "$idx" ] || { echo "icub-check: the operator received nothing (see $out/*.log)"; exit 1; }
awk -F, 'NR > 1 && $1 ~ /^(left|right)$/ {
    n[$1]++; t[$1, n[$1]] = $2
    for (k = 3; k <= 5; k++) { if (!((($1, k) in lo)) || $k < lo[$1, k]) lo[$1, k] = $k; if (!((($1, k) in hi)) || $k > hi[$1, k]) hi[$1, k] = $k }
  }
  END {
    for (e in n) printf "  %-5s %d frames; stamped yaw %.1f..%.1f, pitch %.1f..%.1f, roll %.1f..%.1f deg\n", e, n[e],
        lo[e, 3], hi[e, 3], lo[e, 4], hi[e, 4], lo[e, 5], hi[e, 5]
    # Each left frame against the nearest right one: the cameras are not synchronised.
    m = 0; s = 0
    for (i = 1; i <= n["left"]; i++) {
      best = -1
      for (j = 1; j <= n["right"]; j++) { d = t["left", i] - t["right", j]; if (d < 0) d = -d; if (best < 0 || d < best) best = d }
      if (best >= 0) { s += best; m++ }
    }
    if (m) printf "  left to the nearest right capture time: mean %.1f ms\n", s / m / 1e6
    exit !(n["left"] > 0 && n["right"] > 0)
  }' "$idx"
rc=$?
[ $rc -eq 0 ] && echo "icub-check: both eyes arrived, stamped; nothing was commanded" || echo "icub-check: an eye sent nothing (see $out/robot.log)"
exit $rc
