# Record a short simulated run, replay it headless twice (as fast as possible, and at the
# recorded timing): the pictures are identical to each other and to the live run's (same
# HMD orientations, no status panel). Then a damaged copy replays its good part, the
# export writes its files, and the importer takes the real yarpdatadumper sample.
set(dir "${OUT}/cli_record_replay")
file(REMOVE_RECURSE "${dir}")
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}${err}")
  endif()
  set(log "${out}${err}" PARENT_SCOPE)
endfunction()

run("panoview sim --record" "${PANOVIEW}" sim --headless --duration 3 --no-warm-up --no-status --hmd dk2-quarter
    --atlas-size 1024x512 --fps 15 --link-delay-ms 30 --link-jitter-ms 3 --record-every 10
    --out "${dir}/live" --no-video --record "${dir}/rec")
if(NOT log MATCHES "operator: recorded [1-9][0-9]* frames")
  message(FATAL_ERROR "no recording summary:\n${log}")
endif()
run("replay --fast" "${PANOVIEW}" replay "${dir}/rec" --fast --atlas-size 1024x512 --record-every 10 --out "${dir}/fast")
run("replay at recorded timing" "${PANOVIEW}" replay "${dir}/rec" --atlas-size 1024x512 --record-every 10 --out "${dir}/timed")

file(GLOB live RELATIVE "${dir}/live" "${dir}/live/view_*.png")
list(LENGTH live n)
if(n LESS 3)
  message(FATAL_ERROR "the live run wrote only ${n} pictures")
endif()
foreach(f ${live})
  foreach(other fast timed)
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${dir}/live/${f}" "${dir}/${other}/${f}" RESULT_VARIABLE diff)
    if(NOT diff EQUAL 0)
      message(FATAL_ERROR "${other}/${f} differs from the live run's picture")
    endif()
  endforeach()
endforeach()
message(STATUS "${n} pictures identical in the live run, the fast replay and the timed replay")

# Damage: a corrupt line, a missing image, a truncated last line.
file(COPY "${dir}/rec/" DESTINATION "${dir}/damaged")
file(STRINGS "${dir}/damaged/index.csv" lines)
list(GET lines 5 victim_line)
string(REGEX MATCH "frames/[a-z]+_[0-9]+\\.jpg" victim "${victim_line}")
file(REMOVE "${dir}/damaged/${victim}")
file(APPEND "${dir}/damaged/index.csv" "left,not-a-time,0,0,0,frames/x.jpg,1,-1,-1,-1,-1\nright,123,0,0")
run("replay of a damaged recording" "${PANOVIEW}" replay "${dir}/damaged" --fast --atlas-size 1024x512 --record-every 0)
foreach(expect "index.csv:6: image .* is missing" "index.csv:[0-9]+: capture_time_ns 'not-a-time'" "index.csv:[0-9]+: has 4 columns"
        "replay: [1-9][0-9]* display frames, [1-9][0-9]* frames spliced")
  if(NOT log MATCHES "${expect}")
    message(FATAL_ERROR "expected /${expect}/ in:\n${log}")
  endif()
endforeach()

run("export" "${PANOVIEW}" export "${dir}/rec" --out "${dir}/export" --atlas-size 1024x512)
foreach(f atlas_left.png atlas_right.png atlas_left.json atlas_left_age.png panorama_360_TB.jpg panorama_360_left.jpg)
  if(NOT EXISTS "${dir}/export/${f}")
    message(FATAL_ERROR "export wrote no ${f}")
  endif()
endforeach()

# Real yarpdatadumper output, part of the repository's test data.
set(dumps "${DATA}/yarp-captures/yarp4/datadumper")
run("import yarp" "${PANOVIEW}" import yarp --left "${dumps}/cam_left"
    --head "${dumps}/head_state" --max-gap-ms 15000 --out "${dir}/imported")
if(NOT log MATCHES "import: 3 of 3 left")
  message(FATAL_ERROR "the yarpdatadumper sample did not import:\n${log}")
endif()
run("replay of the import" "${PANOVIEW}" replay "${dir}/imported" --fast --hmd dk2-quarter --atlas-size 512x256
    --record-every 0)
