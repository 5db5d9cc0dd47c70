# Runs `panoview render` on broken frame directories: each must end with exit code 1 and
# an error naming the file and line (never a crash, never a silent success).
set(dir "${OUT}/cli_bad_input")
file(REMOVE_RECURSE "${dir}")
file(MAKE_DIRECTORY "${dir}")
file(COPY "${ASSETS}/demo/left.yaml" "${ASSETS}/demo/right.yaml" DESTINATION "${dir}")
file(WRITE "${dir}/notanimage.png" "this is not a PNG")
set(header "eye,capture_time_ns,yaw_deg,pitch_deg,roll_deg,image\n")
set(cases
  "nan|left,1,nan,0,0,${ASSETS}/demo/frames/left_000.jpg|index.csv:2: yaw_deg is NaN or inf"
  "missing|left,1,0,0,0,nowhere.png|index.csv:2: image .*nowhere.png: file does not exist"
  "corrupt|left,1,0,0,0,notanimage.png|index.csv:2: image .*notanimage.png: cannot decode"
  "columns|left,1,0,0,0|index.csv:2: has 5 columns"
  "range|right,1,0,120,0,${ASSETS}/demo/frames/right_000.jpg|index.csv:2: pitch_deg 120 is outside"
  "wrongsize|left,1,0,0,0,${ASSETS}/demo/world.jpg|index.csv:2: .*image is 4096x2048 but the left camera is 640x480")
foreach(c IN LISTS cases)
  string(REPLACE "|" ";" parts "${c}")
  list(GET parts 0 name)
  list(GET parts 1 row)
  list(GET parts 2 expect)
  file(WRITE "${dir}/index.csv" "${header}${row}\n")
  execute_process(COMMAND "${PANOVIEW}" render --frames "${dir}" --atlas-size 512x256 --out "${dir}/out.png"
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 1)
    message(FATAL_ERROR "${name}: expected exit code 1, got '${rc}'\n${out}${err}")
  endif()
  if(NOT "${out}${err}" MATCHES "${expect}")
    message(FATAL_ERROR "${name}: expected /${expect}/ in:\n${out}${err}")
  endif()
  message(STATUS "${name}: ok")
endforeach()
