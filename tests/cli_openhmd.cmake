# The headset describes itself: OpenHMD's null device (no hardware) gives the HMD profile,
# which the display loop renders with and a recording keeps.
set(dir "${OUT}/cli_openhmd")
file(REMOVE_RECURSE "${dir}")
file(MAKE_DIRECTORY "${dir}")
execute_process(COMMAND "${PANOVIEW}" info --openhmd --save-hmd "${dir}/device.json"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT "${out}${err}" MATCHES "HMD profile of OpenHMD HMD Null Device" OR NOT EXISTS "${dir}/device.json")
  message(FATAL_ERROR "info --openhmd (exit ${rc}):\n${out}${err}")
endif()
file(READ "${dir}/device.json" j)
string(JSON w GET "${j}" eye_resolution 0)
string(JSON ets GET "${j}" eye_to_screen_m)
if(NOT w EQUAL 640 OR ets LESS 0.0240 OR ets GREATER 0.0242)
  message(FATAL_ERROR "the null device's profile: eye width ${w}, eye_to_screen_m ${ets}\n${j}")
endif()
execute_process(COMMAND "${PANOVIEW}" info --openhmd --openhmd-device 99
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT "${out}${err}" MATCHES "openhmd: device 99 does not exist")
  message(FATAL_ERROR "a device that is not there (exit ${rc}):\n${out}${err}")
endif()

execute_process(
  COMMAND "${PANOVIEW}" robot --source frames --frames "${ASSETS}/demo" --listen 127.0.0.1:${PORT} --duration 4
  COMMAND "${PANOVIEW}" operator --connect 127.0.0.1:${PORT} --duration 2 --render "${dir}/run" --hmd openhmd --openhmd
          --atlas-size 2048x1024 --record-every 0 --record "${dir}/rec"
  RESULTS_VARIABLE rcs OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rcs STREQUAL "0;0")
  message(FATAL_ERROR "exit codes ${rcs}\n${out}${err}")
endif()
if(NOT "${err}" MATCHES "HMD profile from the device: OpenHMD HMD Null Device \\(640x800 per eye"
   OR NOT "${err}" MATCHES "display loop at 60 Hz \\(OpenHMD HMD Null Device\\), pose from OpenHMD HMD Null Device")
  message(FATAL_ERROR "the operator did not render with the device's profile:\n${err}")
endif()
# The recording keeps the device's profile, and it loads as any profile file does.
file(READ "${dir}/rec/hmd.json" r)
string(JSON name GET "${r}" name)
if(NOT name STREQUAL "OpenHMD HMD Null Device")
  message(FATAL_ERROR "the recording's hmd.json is not the device's:\n${r}")
endif()
execute_process(COMMAND "${PANOVIEW}" render --frames "${ASSETS}/demo" --hmd "${dir}/rec/hmd.json" --out "${dir}/view.png"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT "${out}${err}" MATCHES "1280x800")
  message(FATAL_ERROR "render with the recorded profile (exit ${rc}):\n${out}${err}")
endif()
