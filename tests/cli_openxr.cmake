# panoview sim as an OpenXR application (Monado, through tests/xr/with_monado.sh): both
# layer modes run to a count of spliced frames, reach FOCUSED, end as asked, and say so in
# summary.json; nothing is refused.
foreach(layers projection equirect)
  set(dir "${OUT}/cli_openxr_${layers}")
  file(REMOVE_RECURSE "${dir}")
  execute_process(COMMAND bash "${SRC}/tests/xr/with_monado.sh" "${OUT}/openxr_env" "${PANOVIEW}" sim --xr openxr
    --xr-layers ${layers} --headless --no-warm-up --no-video --record-every 0 --until-frames 20 --duration 90
    --out "${dir}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 77)
    message(STATUS "${out}")
    return()  # skipped: the wrapper said why
  endif()
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "panoview sim --xr openxr --xr-layers ${layers} failed (${rc}):\n${out}${err}")
  endif()
  file(READ "${dir}/summary.json" j)
  string(JSON mode GET "${j}" xr layers)
  string(JSON n GET "${j}" xr frames_submitted)
  string(JSON refused GET "${j}" xr layers_refused)
  string(JSON errors GET "${j}" xr validation_errors)
  string(JSON end GET "${j}" xr end)
  string(JSON states GET "${j}" xr states)
  message(STATUS "${layers}: ${n} frames submitted, end: ${end}; ${states}")
  if(NOT mode STREQUAL layers OR n LESS 2 OR NOT refused EQUAL 0 OR NOT errors EQUAL 0 OR NOT end STREQUAL "the session ended as asked"
     OR NOT states MATCHES "FOCUSED")
    message(FATAL_ERROR "${layers}: the OpenXR run is not what it should be:\n${j}")
  endif()
  # Monado's own logs ("ERROR [...]") and its validation's ("XR_ERROR_...: xrCall(...)").
  if("${err}" MATCHES "ERROR \\[|XR_ERROR_[A-Z_]+: xr")
    message(FATAL_ERROR "${layers}: Monado logged an error:\n${err}")
  endif()
endforeach()
# A recording watched in the headset: every frame fed at its recorded pace and spliced.
set(rec "${OUT}/cli_openxr_recording")
set(dir "${OUT}/cli_openxr_replay")
file(REMOVE_RECURSE "${rec}" "${dir}")
execute_process(COMMAND "${PANOVIEW}" sim --record "${rec}" --headless --no-warm-up --no-video --record-every 0
  --until-frames 20 --duration 90 --out "${OUT}/cli_openxr_recording_run" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "could not record a run to replay (${rc}):\n${out}${err}")
endif()
execute_process(COMMAND bash "${SRC}/tests/xr/with_monado.sh" "${OUT}/openxr_env" "${PANOVIEW}" replay "${rec}" --xr openxr
  --out "${dir}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "panoview replay --xr openxr failed (${rc}):\n${out}${err}")
endif()
file(READ "${dir}/summary.json" j)
string(JSON fed GET "${j}" frames_fed)
string(JSON spliced GET "${j}" frames_spliced)
string(JSON end GET "${j}" xr end)
message(STATUS "replay in the headset: ${fed} frames fed, ${spliced} spliced; ${end}")
if(fed LESS 20 OR NOT spliced EQUAL fed OR NOT end STREQUAL "the session ended as asked")
  message(FATAL_ERROR "the replay did not show the whole recording:\n${j}")
endif()
