# `panoview robot` and `panoview operator` as two processes over loopback (run side by
# side: execute_process starts its COMMANDs concurrently). The operator dumps what it
# received as a frame directory, which `panoview render` must then accept.
set(dir "${OUT}/cli_link")
file(REMOVE_RECURSE "${dir}")
execute_process(
  COMMAND "${PANOVIEW}" robot --listen 127.0.0.1:${PORT} --frames "${ASSETS}/demo" --duration 5
          --link-delay-ms 20 --link-jitter-ms 2
  COMMAND "${PANOVIEW}" operator --connect 127.0.0.1:${PORT} --duration 3 --sweep-yaw 10 --warm-up --dump "${dir}"
  RESULTS_VARIABLE rcs OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rcs STREQUAL "0;0")
  message(FATAL_ERROR "robot/operator exit codes ${rcs}\n${out}${err}")
endif()
foreach(expect "robot: operator 'operator' connected" "operator: connected to robot" "robot: control command 3"
        "operator: wrote [1-9][0-9]+ frames")
  if(NOT "${out}${err}" MATCHES "${expect}")
    message(FATAL_ERROR "expected /${expect}/ in:\n${out}${err}")
  endif()
endforeach()
execute_process(COMMAND "${PANOVIEW}" render --frames "${dir}" --atlas-size 1024x512 --out "${dir}/render/hmd.png"
  RESULT_VARIABLE rc OUTPUT_VARIABLE rout ERROR_VARIABLE rerr)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "render of the received frames failed:\n${rout}${rerr}")
endif()
