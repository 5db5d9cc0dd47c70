# Error correction over lossy and jittery links (robot and operator over loopback). Each
# run lasts until the operator received 180 eye frames (about 3 s alone; a busy machine
# takes longer, within a generous deadline), the robot ending when its operator leaves.
include("${CMAKE_CURRENT_LIST_DIR}/cli_link_common.cmake")

# 3 % of the robot's datagrams lost (a 54 datagram stereo pair then arrives whole only
# 0.97^54 = 19 % of the time), recovery blocks at a quarter: frames are rebuilt, and none is
# lost for want of a datagram.
set(dir "${OUT}/cli_fec")
file(REMOVE_RECURSE "${dir}")
link_run(ROBOT --once --duration 180 --link-loss 0.03 --fec 0.25 OPERATOR --until-frames 180 --duration 150 --dump "${dir}")
if(NOT out MATCHES "recovery blocks sent [0-9]+")
  message(FATAL_ERROR "the robot sent no recovery blocks:\n${out}")
endif()
operator_last_frames(last "${out}")
string(REGEX MATCH "rebuilt by error correction ([0-9]+)" m "${last}")
if(NOT m OR CMAKE_MATCH_1 LESS 10)
  message(FATAL_ERROR "no frames rebuilt by error correction:\n${out}")
endif()
# A frame that lost a datagram is dropped once a newer frame completes (stale), or evicted
# or timed out; with the recovery blocks there should be none (`--fec 0.02 --fec-max 0.02`
# here loses a dozen or more). Frames the test's own dump did not take in time, on a busy
# machine, are another matter and not counted.
foreach(reason "stale" "incomplete \\(evicted\\)" "incomplete \\(timed out\\)")
  string(REGEX MATCH "${reason} ([0-9]+)" m "${last}")
  if(m AND CMAKE_MATCH_1 GREATER 3)
    message(FATAL_ERROR "frames lost through the lossy link despite error correction:\n${last}\n${out}")
  endif()
endforeach()
file(STRINGS "${dir}/index.csv" rows REGEX "^[lr]")
list(LENGTH rows n)
if(n LESS 40)
  message(FATAL_ERROR "only ${n} eye frames arrived through the lossy link\n${out}")
endif()

# A link that loses 12 %, more than a tenth's recovery blocks cover (over half the pairs
# would be lost): the operator reports the loss, and the robot raises its recovery blocks
# to about twice it, so most frames that arrive were rebuilt (at 12 % loss a frame of 27
# datagrams arrives whole 3 % of the time): 160 or so of the 180 (with `--fec-max 0.1`,
# fewer than half as many frames arrive in the same time, and the run takes longer).
link_run(ROBOT --once --duration 180 --link-loss 0.12 OPERATOR --until-frames 180 --duration 150)
# (The loss the robot measures over its first reports varies about the 12 %: 9.5 % raised
# it to 0.19 once; a robot that kept 0.1 would still fail.)
if(NOT out MATCHES "error correction raised to 0\\.(1[5-9]|[2-4])")
  message(FATAL_ERROR "the robot did not raise its error correction for 12 % loss:\n${out}")
endif()
operator_last_frames(last "${out}")
string(REGEX MATCH "rebuilt by error correction ([0-9]+)" m "${last}")
if(NOT m OR CMAKE_MATCH_1 LESS 120)
  message(FATAL_ERROR "too few frames rebuilt at 12 % loss:\n${last}\n${out}")
endif()

# A jittery link that loses nothing (100 +- 20 ms a datagram): error correction completes
# frames before their slowest data fragments, which then arrive late. Late is not lost:
# the robot must not raise its recovery blocks for them (were they counted, more blocks
# would complete frames earlier still, and the ratio would climb to its ceiling).
link_run(ROBOT --once --duration 180 --link-delay-ms 100 --link-jitter-ms 20 OPERATOR --until-frames 180 --duration 150)
if(out MATCHES "error correction raised")
  message(FATAL_ERROR "the robot raised its error correction on a link that lost nothing:\n${out}")
endif()
if(NOT out MATCHES "fragments after their frame was rebuilt [0-9]+")
  message(FATAL_ERROR "no fragments came after their frame was rebuilt: the link was not jittery enough to test this\n${out}")
endif()
