# One camera silent: a robot whose frame directory holds the left eye only. The operator's
# display loop shows what it has (the left eye's frames spliced and displayed, the run
# succeeds) and its status panel names the missing eye.
set(dir "${OUT}/cli_one_eye")
file(REMOVE_RECURSE "${dir}")
file(MAKE_DIRECTORY "${dir}/frames")
file(STRINGS "${ASSETS}/demo/index.csv" rows)
set(index "")
foreach(row ${rows})
  if(row MATCHES "^eye," OR row MATCHES "^left,")
    string(APPEND index "${row}\n")
  endif()
endforeach()
file(WRITE "${dir}/frames/index.csv" "${index}")
file(COPY "${ASSETS}/demo/frames" "${ASSETS}/demo/left.yaml" "${ASSETS}/demo/right.yaml" DESTINATION "${dir}/frames")
execute_process(
  COMMAND "${PANOVIEW}" robot --source frames --frames "${dir}/frames" --listen 127.0.0.1:${PORT} --duration 6
  COMMAND "${PANOVIEW}" operator --connect 127.0.0.1:${PORT} --duration 4 --render "${dir}/run" --hmd dk2-quarter
          --atlas-size 1024x512 --record-every 0
  RESULTS_VARIABLE rcs OUTPUT_VARIABLE o ERROR_VARIABLE e)
if(NOT rcs STREQUAL "0;0")
  message(FATAL_ERROR "exit codes ${rcs}\n${o}${e}")
endif()
if(NOT "${o}${e}" MATCHES "the right camera gave no frame in the whole run")
  message(FATAL_ERROR "the robot did not say the right camera gave nothing:\n${o}${e}")
endif()
file(STRINGS "${dir}/run/eye_frames.csv" left REGEX "^left,")
file(STRINGS "${dir}/run/eye_frames.csv" right REGEX "^right,")
list(LENGTH left nl)
list(LENGTH right nr)
if(nl LESS 30 OR NOT nr EQUAL 0)
  message(FATAL_ERROR "expected the left eye's frames only, got ${nl} left and ${nr} right")
endif()
