# A link slower than the cameras (8 Mbit/s against the demo's ~17): the robot skips frames
# rather than queueing them, so frames arrive in tens of milliseconds instead of the
# emulated queue's half second to a second, and lowers its JPEG quality so that more go.
set(dir "${OUT}/cli_rate")
file(REMOVE_RECURSE "${dir}")
execute_process(
  COMMAND "${PANOVIEW}" robot --source frames --frames "${ASSETS}/demo" --listen 127.0.0.1:${PORT} --duration 8
          --link-bandwidth-mbps 8
  COMMAND "${PANOVIEW}" operator --connect 127.0.0.1:${PORT} --duration 6 --dump "${dir}"
  RESULTS_VARIABLE rcs OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rcs STREQUAL "0;0")
  message(FATAL_ERROR "exit codes ${rcs}\n${out}${err}")
endif()
string(REGEX MATCH "link rate ([0-9]+)" m "${out}${err}")
if(NOT m)
  message(FATAL_ERROR "the robot skipped no frames for the link's rate:\n${out}${err}")
endif()
# Under half the frames went: smaller ones, so more go (net/quality_control.hpp).
if(NOT "${out}${err}" MATCHES "JPEG quality lowered to [0-9]+")
  message(FATAL_ERROR "the robot kept its JPEG quality on a link that carried under half the frames:\n${out}${err}")
endif()
# The operator's summary at exit (the last of its statistics lines).
string(REGEX MATCHALL "capture->decoded p50 [0-9.]+" all "${out}${err}")
list(POP_BACK all last)
string(REGEX MATCH "[0-9.]+$" p50 "${last}")
if(NOT p50 OR p50 GREATER 250)
  message(FATAL_ERROR "frames waited in the link's queue (capture->decoded p50 ${p50} ms):\n${out}${err}")
endif()
file(STRINGS "${dir}/index.csv" rows REGEX "^[lr]")
list(LENGTH rows n)
if(n LESS 60)
  message(FATAL_ERROR "only ${n} eye frames arrived: the link was starved\n${out}${err}")
endif()
