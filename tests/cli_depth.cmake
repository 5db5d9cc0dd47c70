# The depth-aware panorama from the command line (docs/depth.md): the simulator with stereo
# matching on the robot side and the head swaying, until 40 eye frames were spliced (a
# count, not a time); every frame spliced, none refused; and true depth refused by name
# for a source that is not the simulator.
set(dir "${OUT}/cli_depth")
file(REMOVE_RECURSE "${dir}")
execute_process(COMMAND "${PANOVIEW}" sim --headless --no-warm-up --depth stereo --sway 8 --until-frames 40 --duration 150
  --no-video --record-every 0 --out "${dir}" --atlas-size 2048x1024
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "panoview sim --depth stereo failed (${rc}):\n${out}${err}")
endif()
if(NOT "${err}" MATCHES "robot: stereo depth on \\(6[0-9]\\.[0-9] mm baseline")
  message(FATAL_ERROR "expected the robot to say stereo depth is on:\n${err}")
endif()
file(READ "${dir}/summary.json" summary)
string(JSON rejected GET "${summary}" display frames_rejected)
string(JSON spliced GET "${summary}" display frames_spliced)
if(NOT rejected EQUAL 0 OR spliced LESS 40)
  message(FATAL_ERROR "frames spliced ${spliced}, refused ${rejected}:\n${summary}")
endif()
if("${err}" MATCHES "undecodable range image")
  message(FATAL_ERROR "range images did not survive the link:\n${err}")
endif()
execute_process(COMMAND "${PANOVIEW}" robot --source frames --frames "${ASSETS}/demo" --depth true --duration 1
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT "${err}" MATCHES "--depth: true depth is the simulator's")
  message(FATAL_ERROR "true depth for a frame directory was not refused by name (${rc}):\n${out}${err}")
endif()
