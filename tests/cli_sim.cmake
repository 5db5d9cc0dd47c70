# The simulated robot from the command line: an offline warm-up dump that `panoview render`
# splices, then the simulator serving an operator over loopback until 60 eye frames
# arrived (a count, not a time: a busy machine takes longer, within a generous deadline),
# the robot ending when its operator leaves.
set(dir "${OUT}/cli_sim")
file(REMOVE_RECURSE "${dir}")
execute_process(COMMAND "${PANOVIEW}" robot --dump "${dir}/dump" --warm-up --duration 0.2
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT "${err}" MATCHES "warm-up produced [0-9]+ eye frames; [0-9.]+% of the reachable field covered")
  message(FATAL_ERROR "robot --dump failed (${rc}):\n${out}${err}")
endif()
execute_process(COMMAND "${PANOVIEW}" render --frames "${dir}/dump" --atlas-size 1024x512 --out "${dir}/render/hmd.png"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "render of the robot's dump failed:\n${out}${err}")
endif()
execute_process(
  COMMAND "${PANOVIEW}" robot --source sim --listen 127.0.0.1:${PORT} --once --duration 180
  COMMAND "${PANOVIEW}" operator --connect 127.0.0.1:${PORT} --until-frames 60 --duration 150 --sweep-yaw 30 --dump "${dir}/rx"
  RESULTS_VARIABLE rcs OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rcs STREQUAL "0;0")
  message(FATAL_ERROR "sim robot/operator exit codes ${rcs}\n${out}${err}")
endif()
foreach(expect "robot: scene built-in room" "operator: connected to robot 'icubSim'" "operator: wrote (6[0-9]|[7-9][0-9]|[1-9][0-9][0-9]+) frames")
  if(NOT "${err}" MATCHES "${expect}")
    message(FATAL_ERROR "expected /${expect}/ in:\n${err}")
  endif()
endforeach()
