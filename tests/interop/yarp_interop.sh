#!/usr/bin/env bash
# panoview's robot side against a real YARP world (yarpserver, two fakeFrameGrabber cameras,
# a fakeMotionControl head, all YARP's own programs), with a real panoview operator.
#
#   yarp_interop.sh PANOVIEW OUT_DIR CASE [--wire 3|4]
#
# CASE: frames | reach | first_contact | watchdog | restarts | read_only
# Judged from outside panoview where it can be: the head's joints are read back with YARP's
# own `yarp read`, the head is moved beforehand with YARP's own `yarp write`.
#
# YARP comes from $PANOVIEW_YARP_PREFIX (default /opt/panoview-peers/yarp, where .ci/run
# builds ../shared/peers/build-yarp.sh), or for --wire 3 from $PANOVIEW_YARP3_PREFIX
# (default /opt/panoview-peers/yarp3); the world is started by $PANOVIEW_YARP_WORLD
# (default ../shared/peers/yarp-world.sh). Without them the test says so and is skipped
# (exit 77).
set -u
PANOVIEW=$1
OUT=$2
CASE=$3
WIRE=4
[ "${4:-}" = --wire ] && WIRE=${5:-4}
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
SHARED=$(cd "$ROOT/.." && pwd)/shared
if [ "$WIRE" = 3 ]; then
  PREFIX=${PANOVIEW_YARP3_PREFIX:-/opt/panoview-peers/yarp3}
  YARP_ARGS=(--yarp-wire 3 --yarp-rpc /head/rpc:i)
  POSS='([poss])'  # a position move as `yarp write` sends it: 3.x names the method alone
  WHICH="YARP 3.x"
  HOW="build YARP 3.12 (robotology/yarp tag v3.12.3, the same devices as ../shared/peers/build-yarp.sh) and set PANOVIEW_YARP3_PREFIX to its install prefix"
else
  PREFIX=${PANOVIEW_YARP_PREFIX:-/opt/panoview-peers/yarp}
  YARP_ARGS=()
  POSS='([ipos] [poss])'
  WHICH="YARP 4.0"
  HOW="run ../shared/peers/build-yarp.sh /opt/panoview-peers/yarp (or set PANOVIEW_YARP_PREFIX to an installed YARP 4.0's prefix)"
fi
WORLD=${PANOVIEW_YARP_WORLD:-$SHARED/peers/yarp-world.sh}
if [ ! -x "$PREFIX/bin/yarpserver" ] || [ ! -x "$PREFIX/bin/yarpdev" ]; then
  echo "SKIPPED: no $WHICH at $PREFIX (no bin/yarpserver): $HOW"
  exit 77
fi
if [ ! -f "$WORLD" ]; then
  echo "SKIPPED: no YARP world script at $WORLD: supply ../shared beside the checkout, or set PANOVIEW_YARP_WORLD to a yarp-world.sh"
  exit 77
fi

DIR=$OUT/interop-yarp$WIRE-$CASE
rm -rf "$DIR"
mkdir -p "$DIR"
if [ "$WIRE" = 3 ]; then
  # The world script waits for 4.0's RPC port name; a 3.x control board has /ROBOT/head/rpc:i.
  sed 's#/head/nws/rpc:i#/head/rpc:i#g' "$WORLD" > "$DIR/yarp-world-3.sh"
  WORLD=$DIR/yarp-world-3.sh
fi
STATE=$DIR/world
PIDS=()
fail() {
  echo "FAIL ($CASE, $WHICH): $*"
  for f in "$DIR"/*.log; do [ -f "$f" ] && { echo "---- $f (last 25 lines)"; tail -n 25 "$f"; }; done
  exit 1
}
cleanup() {
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null; done
  bash "$WORLD" stop "$PREFIX" "$STATE" > "$DIR/world-stop.log" 2>&1
}
trap cleanup EXIT

WORLD_ARGS=(--robot /icub)
[ "$CASE" = torso ] && WORLD_ARGS+=(--torso)
HP=$(bash "$WORLD" start "$PREFIX" "$STATE" "${WORLD_ARGS[@]}" 2> "$DIR/world.log" | tail -n 1) || fail "the YARP world did not start"
[ -n "$HP" ] || fail "the YARP world printed no name server"
. "$STATE/env.sh"
echo "$WHICH world up, name server $HP"

CAMS=(--left-camera "$ROOT/assets/robots/icub_left.yaml" --right-camera "$ROOT/assets/robots/icub_right.yaml")
# robot ARGS...: panoview robot --source yarp in the background; sets RPID and PORT.
robot() {
  "$PANOVIEW" robot --source yarp --yarp-robot /icub --yarp-name-server "$HP" "${YARP_ARGS[@]}" "${CAMS[@]}" \
    --listen 127.0.0.1:0 "$@" > "$DIR/robot.log" 2>&1 &
  RPID=$!
  PIDS+=("$RPID")
  PORT=
  for _ in $(seq 100); do
    PORT=$(sed -n 's/.*listening on 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$DIR/robot.log" | head -n 1)
    [ -n "$PORT" ] && break
    sleep 0.1
  done
  [ -n "$PORT" ] || fail "panoview robot did not start listening"
}
# A constant head pose for the operator's display loop (yaw, pitch, roll in degrees).
track() { printf 'time_ms,yaw_deg,pitch_deg,roll_deg\n0,%s,%s,%s\n600000,%s,%s,%s\n' "$1" "$2" "$3" "$1" "$2" "$3" > "$DIR/track.csv"; }
operator_render() {  # operator_render SECONDS ARGS...: headless display loop, waits
  local s=$1; shift
  "$PANOVIEW" operator --connect "127.0.0.1:$PORT" --duration "$s" --render "$DIR/op" --hmd dk2-quarter \
    --atlas-size 1024x512 --record-every 0 "$@" > "$DIR/operator.log" 2>&1
}
# sample NAME SECONDS: YARP's own reader of the head's joints, in the background.
sample() {
  timeout -s INT -k 2 "$2" yarp read "/panoview_test/$1" /icub/head/state:o envelope > "$DIR/$1.txt" 2> "$DIR/$1.err" &
  PIDS+=("$!")
  SPID=$!
}
# joints FILE: only the samples ("SEQ TIME q0 .. q5"; yarp read also prints its own notes).
joints() { awk '$1 ~ /^[0-9]+$/ && $2 ~ /^[0-9.]+$/ && NF >= 8' "$1"; }
# last_joints FILE: the last sample's six joints.
last_joints() { joints "$1" | awk '{ l = $3 " " $4 " " $5 " " $6 " " $7 " " $8 } END { print l }'; }
near() {  # near ACTUAL WANT TOL
  awk -v a="$1" -v w="$2" -v t="$3" 'BEGIN { d = a - w; if (d < 0) d = -d; exit !(d <= t) }'
}
wait_exists() {  # wait_exists PORT: up to 60 s for YARP's own `yarp exists`
  for _ in $(seq 120); do
    timeout -s INT -k 2 5 yarp exists "$1" > /dev/null 2>&1 && return 0
    sleep 0.5
  done
  return 1
}
wait_robot() {  # wait_robot: the robot's exit status
  wait "$RPID"
}

case $CASE in
frames)
  # Both cameras' frames, each with its own stamp, reach the operator and are displayed.
  robot --duration 12
  track 0 0 0
  operator_render 8 --track "$DIR/track.csv" --record "$DIR/rec" || fail "the operator failed (exit $?)"
  wait_robot || fail "panoview robot exited with $?"
  csv=$DIR/op/eye_frames.csv
  [ -f "$csv" ] || fail "no eye_frames.csv"
  read -r nl nr <<< "$(awk -F, 'NR > 1 && $9 > 0 { n[$1]++ } END { print n["left"] + 0, n["right"] + 0 }' "$csv")"
  echo "displayed eye frames: left $nl, right $nr"
  [ "$nl" -ge 40 ] || fail "only $nl left eye frames displayed"
  [ "$nr" -ge 40 ] || fail "only $nr right eye frames displayed"
  # Two unsynchronised cameras: the eyes' capture times are their own, not one shared time.
  same=$(awk -F, 'NR > 1 { t[$3] = t[$3] "" $1 } END { s = 0; for (k in t) if (t[k] ~ /left/ && t[k] ~ /right/) s++; print s }' "$csv")
  echo "capture times shared by both eyes: $same"
  [ "$same" -lt $(( (nl + nr) / 4 )) ] || fail "the eyes carry one capture time ($same shared): their own stamps were lost"
  # The recording keeps each eye's own stamps, and replays.
  rsame=$(awk -F, 'NR > 1 && $1 !~ /^#/ { t[$2] = t[$2] "" $1 } END { s = 0; for (k in t) if (t[k] ~ /left/ && t[k] ~ /right/) s++; print s }' "$DIR/rec/index.csv")
  rn=$(grep -c "^left,\|^right," "$DIR/rec/index.csv")
  echo "recorded $rn eye frames, $rsame capture times shared by both eyes"
  [ "$rn" -ge 80 ] || fail "the recording holds only $rn eye frames"
  [ "$rsame" -lt $(( rn / 4 )) ] || fail "the recording lost the eyes' own capture times"
  "$PANOVIEW" replay "$DIR/rec" --fast --hmd dk2-quarter --atlas-size 512x256 --record-every 0 > "$DIR/replay.log" 2>&1 \
    || fail "the recording did not replay (exit $?)"
  grep -q "the torso is taken as still" "$DIR/robot.log" || fail "without a torso part the log did not say the torso is taken as still"
  grep -q "stamp it" "$DIR/robot.log" && echo "(frames dropped at start, before the head state: $(grep -c 'stamp it' "$DIR/robot.log") log lines)"
  ;;
reach)
  # The fake head reaches the joints the operator's pose asks for: looking 20 degrees to
  # the left is neck yaw 20, nothing else (the eyes held at 0).
  robot --duration 12
  track 20 0 0
  operator_render 6 --track "$DIR/track.csv" || fail "the operator failed (exit $?)"
  sample reach 1.5
  wait "$SPID"
  read -r q0 q1 q2 q3 q4 q5 <<< "$(last_joints "$DIR/reach.txt")"
  echo "head joints read by yarp read: $q0 $q1 $q2 $q3 $q4 $q5"
  [ -n "$q5" ] || fail "yarp read got no head state"
  near "$q0" 0 0.5 || fail "neck pitch $q0, want 0"
  near "$q1" 0 0.5 || fail "neck roll $q1, want 0"
  near "$q2" 20 0.5 || fail "neck yaw $q2, want 20"
  for q in "$q3" "$q4" "$q5"; do near "$q" 0 0.5 || fail "an eye joint reads $q, want 0 (held)"; done
  kill -TERM "$RPID"; wait_robot
  ;;
first_contact)
  # The head stands away from zero (moved there by YARP's own yarp write) when panoview
  # first connects: its commands start from there and move it smoothly, never a step; at
  # SIGTERM the joints get their control mode back (a position move works again).
  echo "$POSS (8.0 0.0 25.0 4.0 0.0 0.0)" | timeout -s INT -k 2 5 yarp write /panoview_test/w /icub/head/command:i > "$DIR/write.log" 2>&1
  sleep 0.5
  sample contact 9
  sleep 0.5
  robot --duration 20
  track 0 0 0
  operator_render 6 --track "$DIR/track.csv" || fail "the operator failed (exit $?)"
  kill -TERM "$RPID"
  wait_robot
  grep -q "back in \[pos\]" "$DIR/robot.log" || fail "the control modes were not restored at SIGTERM"
  wait "$SPID"
  joints "$DIR/contact.txt" | awk '{ n++; for (j = 3; j <= 8; j++) { if (n > 1) { d = $j - p[j]; if (d < 0) d = -d; if (d > m) m = d } p[j] = $j }
                 if (n == 1) first = $3 " " $5 " " $6 }
       END { print n, m + 0, first, p[3], p[5], p[6] }' > "$DIR/contact.summary"
  read -r n maxstep p0 y0 t0 p1 y1 t1 < "$DIR/contact.summary"
  echo "$n samples; largest change between samples $maxstep deg; first (pitch, yaw, tilt) $p0 $y0 $t0, last $p1 $y1 $t1"
  [ "$n" -gt 100 ] || fail "yarp read got only $n head states"
  near "$y0" 25 0.5 || fail "the head did not start at yaw 25 ($y0): yarp write did not move it"
  # The guard's 120 deg/s at 50 commands a second is 2.4 degrees a command; a busy machine
  # may put two into one 10 ms sample. A step from zero would be 25 degrees.
  near "$maxstep" 0 6.0 || fail "a step of $maxstep degrees between two samples 10 ms apart"
  near "$y1" 0 0.5 || fail "the head did not follow to yaw 0 ($y1)"
  near "$p1" 0 0.5 || fail "the head did not follow to pitch 0 ($p1)"
  # Position mode again: YARP's own position move takes effect.
  echo "$POSS (1.0 0.0 2.0 0.0 0.0 0.0)" | timeout -s INT -k 2 5 yarp write /panoview_test/w2 /icub/head/command:i > "$DIR/write2.log" 2>&1
  sleep 0.5
  sample after 1.2
  wait "$SPID"
  read -r q0 q1 q2 _ <<< "$(last_joints "$DIR/after.txt")"
  near "$q2" 2 0.2 || fail "after exit a position move did not take effect (yaw $q2): the joints were left in position direct"
  ;;
watchdog)
  # The operator vanishes (SIGKILL) while the head moves: the head holds where it stopped.
  robot --duration 20
  "$PANOVIEW" operator --connect "127.0.0.1:$PORT" --duration 30 --render "$DIR/op" --hmd dk2-quarter --atlas-size 1024x512 \
    --record-every 0 --motion horizontal --amplitude 20 --period 3 > "$DIR/operator.log" 2>&1 &
  OPID=$!
  PIDS+=("$OPID")
  for _ in $(seq 200); do grep -q "streaming to the head from" "$DIR/robot.log" && break; sleep 0.1; done
  sample moving 2
  wait "$SPID"
  moved=$(joints "$DIR/moving.txt" | awk '{ if (n++ == 0 || $5 < lo) lo = $5; if (n == 1 || $5 > hi) hi = $5 } END { print hi - lo }')
  echo "neck yaw moved $moved deg in 2 s while the operator was there"
  near "$moved" 0 2 && fail "the head was not moving before the operator vanished ($moved deg)"
  kill -KILL "$OPID"
  sleep 1.5
  sample hold 2.5
  wait "$SPID"
  span=$(joints "$DIR/hold.txt" | awk '{ for (j = 3; j <= 5; j++) { if (!(j in lo) || $j < lo[j]) lo[j] = $j; if (!(j in hi) || $j > hi[j]) hi[j] = $j } }
              END { m = 0; for (j in lo) if (hi[j] - lo[j] > m) m = hi[j] - lo[j]; print m }')
  echo "neck movement over 2.5 s after the operator vanished: $span deg"
  [ -n "$(joints "$DIR/hold.txt")" ] || fail "yarp read got no head state"
  near "$span" 0 0.05 || fail "the head moved $span degrees after the operator vanished"
  grep -q "watchdog" "$DIR/robot.log" || fail "the robot did not say the watchdog engaged"
  kill -TERM "$RPID"; wait_robot
  ;;
restarts)
  # A camera's yarpdev killed and restarted, then the name server restarted (and the
  # devices with it, as they do not register again by themselves): the robot side lives on,
  # reconnects, and frames of both eyes flow again.
  robot --duration 170
  "$PANOVIEW" operator --connect "127.0.0.1:$PORT" --duration 150 --dump "$DIR/dump" --sweep-yaw 10 > "$DIR/operator.log" 2>&1 &
  OPID=$!
  PIDS+=("$OPID")
  sleep 5
  bash "$WORLD" restart "$PREFIX" "$STATE" cam_left >> "$DIR/world.log" 2>&1 || fail "could not restart cam_left"
  sleep 7
  bash "$WORLD" restart "$PREFIX" "$STATE" yarpserver >> "$DIR/world.log" 2>&1 || fail "could not restart the name server"
  # The restart does not wait: a device started before the name server answers stays
  # unregistered. Wait for it, then for each device's ports.
  wait_exists "$YARP_NAMESPACE" || fail "the restarted name server did not answer"
  # It hands out the port numbers above its own again, some still held by the running (now
  # unregistered) devices: stop them all before starting any, or one collides ("address
  # conflict") with another's old port.
  for n in cam_left cam_right head; do
    pid=$(awk -v n="$n" '$2 == n { print $1 }' "$STATE/pids.named" | tail -n 1)
    [ -n "$pid" ] && kill -TERM "$pid" 2>/dev/null
  done
  for n in cam_left cam_right head; do
    pid=$(awk -v n="$n" '$2 == n { print $1 }' "$STATE/pids.named" | tail -n 1)
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
  done
  for n in cam_left cam_right head; do bash "$WORLD" restart "$PREFIX" "$STATE" $n >> "$DIR/world.log" 2>&1 || fail "could not restart $n"; done
  for p in /icub/cam/left /icub/cam/right /icub/head/state:o /icub/head/command:i; do
    wait_exists "$p" || fail "$p did not register again"
  done
  sleep 8  # frames flow again, then the operator stops (SIGINT: it writes its dump)
  kill -INT "$OPID"
  wait "$OPID" || fail "the operator failed (exit $?)"
  kill -0 "$RPID" 2>/dev/null || fail "panoview robot died"
  kill -TERM "$RPID"
  wait_robot || fail "panoview robot exited with $?"
  # Frames of both eyes in the operator's last 6 seconds (its dump's index, operator clock).
  read -r total late_l late_r <<< "$(awk -F, 'NR > 1 { n++; t[n] = $2; e[n] = $1; if ($2 > m) m = $2 }
      END { for (i = 1; i <= n; i++) if (t[i] > m - 6e9) c[e[i]]++; print n, c["left"] + 0, c["right"] + 0 }' "$DIR/dump/index.csv")"
  echo "$total frames; in the last 6 s: left $late_l, right $late_r"
  [ "$late_l" -ge 30 ] || fail "left frames did not come back after the restarts ($late_l in the last 6 s)"
  [ "$late_r" -ge 30 ] || fail "right frames did not come back after the restarts ($late_r in the last 6 s)"
  grep -q "retrying" "$DIR/robot.log" || fail "the robot never noticed a port going away"
  ;;
torso)
  # A torso part (/icub/torso, 3 joints: yaw, roll, pitch), bent forward 15 degrees by YARP's
  # own yarp write: every eye frame's stamp composes it (the view looks 15 degrees down with
  # the neck and eyes at zero).
  echo "$POSS (0.0 0.0 15.0)" | timeout -s INT -k 2 5 yarp write /panoview_test/t /icub/torso/command:i > "$DIR/write.log" 2>&1
  robot --duration 10
  "$PANOVIEW" operator --connect "127.0.0.1:$PORT" --duration 5 --dump "$DIR/dump" --sweep-yaw 0 > "$DIR/operator.log" 2>&1 \
    || fail "the operator failed (exit $?)"
  kill -TERM "$RPID"; wait_robot
  grep -q "torso's joints compose" "$DIR/robot.log" || fail "the robot did not read the torso"
  read -r n lo hi <<< "$(awk -F, 'NR > 1 && $1 == "left" { n++; p = $4; if (n == 1 || p < lo) lo = p; if (n == 1 || p > hi) hi = p } END { print n + 0, lo, hi }' "$DIR/dump/index.csv")"
  echo "$n left frames, stamped pitch from $lo to $hi"
  [ "$n" -ge 30 ] || fail "only $n left frames"
  near "$lo" -15 0.2 || fail "a frame stamped pitch $lo: the torso's 15 degrees are not in the stamps"
  near "$hi" -15 0.2 || fail "a frame stamped pitch $hi: the torso's 15 degrees are not in the stamps"
  ;;
icub_check)
  # The lab's own first check (scripts/icub-check.sh), here against the fake world.
  PANOVIEW=$PANOVIEW bash "$ROOT/scripts/icub-check.sh" "$HP" /icub 6 -- "${YARP_ARGS[@]}" "${CAMS[@]}" > "$DIR/check.log" 2>&1 \
    || { cat "$DIR/check.log"; fail "icub-check.sh failed"; }
  cat "$DIR/check.log"
  grep -q "both eyes arrived" "$DIR/check.log" || fail "icub-check.sh did not report both eyes"
  grep -q "nearest right capture time" "$DIR/check.log" || fail "icub-check.sh did not report the cameras' offset"
  ;;
read_only)
  # --yarp-read-only: cameras and state are read; nothing is ever sent to the head.
  robot --duration 12 --yarp-read-only
  track 20 10 0
  sample ro 7
  operator_render 6 --track "$DIR/track.csv" || fail "the operator failed (exit $?)"
  wait "$SPID"
  kill -TERM "$RPID"; wait_robot
  span=$(joints "$DIR/ro.txt" | awk '{ for (j = 3; j <= 8; j++) { if (!(j in lo) || $j < lo[j]) lo[j] = $j; if (!(j in hi) || $j > hi[j]) hi[j] = $j } }
              END { m = 0; for (j in lo) { if (hi[j] - lo[j] > m) m = hi[j] - lo[j]; if (hi[j] > m) m = hi[j]; if (-lo[j] > m) m = -lo[j] } print m }')
  echo "largest joint value or change while read-only: $span deg"
  [ -n "$(joints "$DIR/ro.txt")" ] || fail "yarp read got no head state"
  near "$span" 0 0.01 || fail "the head moved ($span deg) in read-only mode"
  grep -q "read-only" "$DIR/robot.log" || fail "the robot did not say it was read-only"
  grep -q "control mode\|position-direct mode\|\[posd\]" "$DIR/robot.log" && fail "read-only mode touched the control mode"
  n=$(awk -F, 'NR > 1 && $9 > 0' "$DIR/op/eye_frames.csv" | wc -l)
  [ "$n" -ge 40 ] || fail "read-only: only $n eye frames displayed"
  ;;
*)
  echo "unknown case $CASE"; exit 2 ;;
esac
echo "PASS ($CASE, $WHICH)"
exit 0
