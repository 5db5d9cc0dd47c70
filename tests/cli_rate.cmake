# A link slower than the cameras (8 Mbit/s against the demo's ~17): the robot skips frames
# rather than queueing them, so frames arrive in tens of milliseconds instead of the
# emulated queue's half second to a second, and lowers its JPEG quality so that more go.
include("${CMAKE_CURRENT_LIST_DIR}/cli_link_common.cmake")
set(dir "${OUT}/cli_rate")
file(REMOVE_RECURSE "${dir}")
link_run(ROBOT --duration 8 --link-bandwidth-mbps 8 OPERATOR --duration 6 --dump "${dir}")
if(NOT out MATCHES "link rate [0-9]+")
  message(FATAL_ERROR "the robot skipped no frames for the link's rate:\n${out}")
endif()
# Under half the frames went: smaller ones, so more go (net/quality_control.hpp).
if(NOT out MATCHES "JPEG quality lowered to [0-9]+")
  message(FATAL_ERROR "the robot kept its JPEG quality on a link that carried under half the frames:\n${out}")
endif()
# The operator's summary at exit (the last of its statistics lines).
operator_last_frames(last "${out}")
string(REGEX MATCH "capture->decoded p50 ([0-9.]+)" m "${last}")
set(p50 "${CMAKE_MATCH_1}")
if(NOT m OR p50 GREATER 250)
  message(FATAL_ERROR "frames waited in the link's queue (capture->decoded p50 ${p50} ms):\n${out}")
endif()
file(STRINGS "${dir}/index.csv" rows REGEX "^[lr]")
list(LENGTH rows n)
if(n LESS 60)
  message(FATAL_ERROR "only ${n} eye frames arrived: the link was starved\n${out}")
endif()
