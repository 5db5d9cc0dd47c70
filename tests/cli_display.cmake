# The headless display loop: a replayed robot, and an operator rendering at the HMD's
# refresh into a directory (PNG every Nth refresh, one CSV line per refresh).
set(dir "${OUT}/cli_display")
file(REMOVE_RECURSE "${dir}")
execute_process(
  COMMAND "${PANOVIEW}" robot --source frames --frames "${ASSETS}/demo" --listen 127.0.0.1:${PORT} --duration 6
  COMMAND "${PANOVIEW}" operator --connect 127.0.0.1:${PORT} --duration 3 --render "${dir}" --hmd undistorted
          --motion horizontal --amplitude 60 --record-every 10
  RESULTS_VARIABLE rcs OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rcs STREQUAL "0;0")
  message(FATAL_ERROR "exit codes ${rcs}\n${out}${err}")
endif()
if(NOT "${err}" MATCHES "operator: [1-9][0-9]* display frames, [0-9]+ refreshes missed, [1-9][0-9]* frames spliced, [1-9][0-9]* commands sent")
  message(FATAL_ERROR "no display-loop summary in:\n${err}")
endif()
file(STRINGS "${dir}/frames.csv" lines)
list(LENGTH lines n)
if(n LESS 10 OR NOT EXISTS "${dir}/view_000000.png")
  message(FATAL_ERROR "expected frames.csv with >= 10 lines and view_000000.png in ${dir}")
endif()
