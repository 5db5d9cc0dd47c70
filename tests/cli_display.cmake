# The headless display loop: a replayed robot, and an operator rendering at the HMD's
# refresh into a directory (PNG every Nth refresh, one CSV line per refresh).
set(dir "${OUT}/cli_display")
file(REMOVE_RECURSE "${dir}")
include("${CMAKE_CURRENT_LIST_DIR}/cli_link_common.cmake")
link_run(ROBOT --duration 6 --link-delay-ms 30
         OPERATOR --duration 3 --render "${dir}" --hmd dk2-quarter --atlas-size 2048x1024 --motion horizontal
                  --amplitude 60 --record-every 10 --link-delay-ms 30)
set(err "${out}")
if(NOT "${err}" MATCHES "operator: [1-9][0-9]* display frames \\([0-9.]+ Hz of 30\\), [0-9]+ refreshes missed, [1-9][0-9]* frames spliced, [0-9]+ dropped waiting, [1-9][0-9]* commands sent")
  message(FATAL_ERROR "no display-loop summary in:\n${err}")
endif()
file(STRINGS "${dir}/frames.csv" lines)
list(LENGTH lines n)
if(n LESS 10 OR NOT EXISTS "${dir}/view_000000.png")
  message(FATAL_ERROR "expected frames.csv with >= 10 lines and view_000000.png in ${dir}")
endif()
file(STRINGS "${dir}/eye_frames.csv" eye_lines)
list(LENGTH eye_lines n)
if(n LESS 5)
  message(FATAL_ERROR "expected eye_frames.csv with per-frame stage times in ${dir}")
endif()
# Δt2 over two processes: at least the robot's 30 ms emulated delay. (Symmetric delays:
# a clock sync cannot see an asymmetric path, which biases Δt2 by half the difference;
# docs/latency.md.)
file(READ "${dir}/summary.json" j)
string(JSON dt2 GET "${j}" latency_ms dt2 p50)
if(dt2 LESS 28 OR dt2 GREATER 500)
  message(FATAL_ERROR "dt2 p50 ${dt2} ms with a 30 ms link\n${j}")
endif()
