# Error correction over a lossy link: 3 % of the robot's datagrams lost (a 54 datagram
# stereo pair then arrives whole only 0.97^54 = 19 % of the time), recovery blocks at a
# quarter: frames are rebuilt, and none is lost for want of a datagram.
set(dir "${OUT}/cli_fec")
file(REMOVE_RECURSE "${dir}")
execute_process(
  COMMAND "${PANOVIEW}" robot --source frames --frames "${ASSETS}/demo" --listen 127.0.0.1:${PORT} --duration 5
          --link-loss 0.03 --fec 0.25
  COMMAND "${PANOVIEW}" operator --connect 127.0.0.1:${PORT} --duration 3 --dump "${dir}"
  RESULTS_VARIABLE rcs OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rcs STREQUAL "0;0")
  message(FATAL_ERROR "exit codes ${rcs}\n${out}${err}")
endif()
string(REGEX MATCH "recovery blocks sent ([0-9]+)" m "${out}${err}")
if(NOT m)
  message(FATAL_ERROR "the robot sent no recovery blocks:\n${out}${err}")
endif()
# The operator's statistics at exit: the last of its frame lines.
string(REGEX MATCHALL "frames: [^\n]*receiver reports sent[^\n]*" lines "${out}${err}")
list(POP_BACK lines last)
string(REGEX MATCH "rebuilt by error correction ([0-9]+)" m "${last}")
if(NOT m OR CMAKE_MATCH_1 LESS 10)
  message(FATAL_ERROR "no frames rebuilt by error correction:\n${out}${err}")
endif()
# A frame that lost a datagram is dropped once a newer frame completes (stale), or evicted
# or timed out; with the recovery blocks there should be none (`--fec 0.02 --fec-max 0.02`
# here loses a dozen or more). Frames the test's own dump did not take in time, on a busy machine, are
# another matter and not counted.
foreach(reason "stale" "incomplete \\(evicted\\)" "incomplete \\(timed out\\)")
  string(REGEX MATCH "${reason} ([0-9]+)" m "${last}")
  if(m AND CMAKE_MATCH_1 GREATER 3)
    message(FATAL_ERROR "frames lost through the lossy link despite error correction:\n${last}\n${out}${err}")
  endif()
endforeach()
file(STRINGS "${dir}/index.csv" rows REGEX "^[lr]")
list(LENGTH rows n)
if(n LESS 40)
  message(FATAL_ERROR "only ${n} eye frames arrived through the lossy link\n${out}${err}")
endif()

# A link that loses 12 %, more than a tenth's recovery blocks cover (three pairs in four
# would be lost): the operator reports the loss, and the robot raises its recovery blocks
# to about twice it, so most pairs are rebuilt: 80 of about 90 (with `--fec-max 0.1`, 44).
execute_process(
  COMMAND "${PANOVIEW}" robot --source frames --frames "${ASSETS}/demo" --listen 127.0.0.1:${PORT} --duration 5
          --link-loss 0.12
  COMMAND "${PANOVIEW}" operator --connect 127.0.0.1:${PORT} --duration 3
  RESULTS_VARIABLE rcs OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rcs STREQUAL "0;0")
  message(FATAL_ERROR "exit codes ${rcs}\n${out}${err}")
endif()
if(NOT "${out}${err}" MATCHES "error correction raised to 0\\.[2-4]")
  message(FATAL_ERROR "the robot did not raise its error correction for 12 % loss:\n${out}${err}")
endif()
string(REGEX MATCHALL "frames: [^\n]*receiver reports sent[^\n]*" lines "${out}${err}")
list(POP_BACK lines last)
string(REGEX MATCH "rebuilt by error correction ([0-9]+)" m "${last}")
if(NOT m OR CMAKE_MATCH_1 LESS 65)
  message(FATAL_ERROR "too few frames rebuilt at 12 % loss:\n${last}\n${out}${err}")
endif()

# A jittery link that loses nothing (100 +- 20 ms a datagram): error correction completes
# frames before their slowest data fragments, which then arrive late. Late is not lost:
# the robot must not raise its recovery blocks for them (were they counted, more blocks
# would complete frames earlier still, and the ratio would climb to its ceiling).
execute_process(
  COMMAND "${PANOVIEW}" robot --source frames --frames "${ASSETS}/demo" --listen 127.0.0.1:${PORT} --duration 5
          --link-delay-ms 100 --link-jitter-ms 20
  COMMAND "${PANOVIEW}" operator --connect 127.0.0.1:${PORT} --duration 3
  RESULTS_VARIABLE rcs OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rcs STREQUAL "0;0")
  message(FATAL_ERROR "exit codes ${rcs}\n${out}${err}")
endif()
if("${out}${err}" MATCHES "error correction raised")
  message(FATAL_ERROR "the robot raised its error correction on a link that lost nothing:\n${out}${err}")
endif()
if(NOT "${out}${err}" MATCHES "fragments after their frame was rebuilt [0-9]+")
  message(FATAL_ERROR "no fragments came after their frame was rebuilt: the link was not jittery enough to test this\n${out}${err}")
endif()
