# panoview sim: robot, emulated link and operator in one process, headless, in one mode
# (MODE): frames flow, the display loop keeps presenting at a reduced resolution (the DK2
# at quarter resolution, 30 Hz, a 2048x1024 atlas), and the summary's latencies are
# plausible and consistent with the configured 60 ms each way.
# With XVFB_RUN the same run goes to a window under Xvfb (what `panoview sim` does when
# $DISPLAY is set): the window is the panel's size, so the stereo pass draws straight into
# it and the recorder copies its back buffer; presenting to X costs llvmpipe more, so the
# rate checked there is only that frames keep being presented.
set(name "${MODE}")
set(launch "")
set(window --headless)
# The run lasts until 120 eye frames were spliced (a count, within a generous deadline: a
# busy machine takes longer); the display rate is a benchmark's figure, not this test's,
# which checks that the loop kept presenting meanwhile and never ran past the refresh.
if(XVFB_RUN)
  set(name "${MODE}_window")
  set(launch ${XVFB_RUN} -a -s "-screen 0 1280x720x24")
  set(window "")
endif()
set(dir "${OUT}/cli_allinone_${name}")
file(REMOVE_RECURSE "${dir}")
set(delay 60)
execute_process(COMMAND ${launch} "${PANOVIEW}" sim --until-frames 120 --duration 150 --no-warm-up --mode ${MODE} ${window} --hmd dk2-quarter
  --atlas-size 2048x1024 --fps 15 --link-delay-ms ${delay} --link-jitter-ms 5 --record-every 10
  --out "${dir}" --video "${dir}/hmd.avi"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "panoview sim failed (${rc}):\n${out}${err}")
endif()
if(NOT "${err}" MATCHES "operator: [1-9][0-9]* display frames \\([0-9.]+ Hz of 30\\), [0-9]+ refreshes missed, [1-9][0-9]* frames spliced")
  message(FATAL_ERROR "no display-loop summary in:\n${err}")
endif()
if(XVFB_RUN AND NOT "${err}" MATCHES "operator: GL driver \\(window\\)")
  message(FATAL_ERROR "expected a window under Xvfb:\n${err}")
endif()
file(SIZE "${dir}/hmd.avi" size)
if(size LESS 10000)
  message(FATAL_ERROR "the video ${dir}/hmd.avi is missing or empty")
endif()
foreach(f frames.csv eye_frames.csv summary.json)
  if(NOT EXISTS "${dir}/${f}")
    message(FATAL_ERROR "${dir}/${f} missing")
  endif()
endforeach()

file(READ "${dir}/summary.json" j)
function(p50 var key)
  string(JSON v ERROR_VARIABLE e GET "${j}" latency_ms "${key}" p50)
  if(e)
    message(FATAL_ERROR "summary.json has no p50 of '${key}': ${e}\n${j}")
  endif()
  set(${var} ${v} PARENT_SCOPE)
endfunction()
function(check what value lo hi)
  if(value LESS lo OR value GREATER hi)
    message(FATAL_ERROR "${what} = ${value}, expected within [${lo}, ${hi}]\n${j}\n${err}")
  endif()
  message(STATUS "${what} = ${value} (expected [${lo}, ${hi}])")
endfunction()

string(JSON rate GET "${j}" display rate_hz)
string(JSON shown GET "${j}" display frames)
string(JSON spliced GET "${j}" display frames_spliced)
# Kept presenting while the frames came (15 Hz cameras, 30 Hz refresh: about two refreshes
# per eye frame's pair), and never faster than the 30 Hz refresh.
check("frames spliced" ${spliced} 120 100000)
check("display frames" ${shown} 60 100000000)
check("display rate (Hz)" ${rate} 0 31)
p50(dt1 "dt1")
p50(dt2 "dt2")
p50(dt3 "dt3")
# Δt1: the operator->robot delay plus the head's travel; Δt2: capture, encode and the
# robot->operator delay; Δt3: decode to display, a few refreshes at most.
check("dt1 p50 (ms)" ${dt1} ${delay} 1500)
check("dt2 p50 (ms)" ${dt2} ${delay} 600)
check("dt3 p50 (ms)" ${dt3} 0 400)
if(MODE STREQUAL "panoramic")
  p50(perceived "perceived panoramic")
  # The view follows the head at render speed, whatever the link.
  check("perceived panoramic p50 (ms)" ${perceived} 0 150)
  # sim renders for the predicted photon time by default (docs/latency.md): ahead by the
  # measured sample-to-present time, within the predictor's 60 ms bound, and the view's
  # error against the scripted head's truth is logged.
  p50(ahead "prediction")
  check("prediction horizon p50 (ms)" ${ahead} 1 60)
  string(JSON n ERROR_VARIABLE e GET "${j}" angle_deg "view error at photon" count)
  if(e OR n LESS 10)
    message(FATAL_ERROR "summary.json has no view error at photon (${e}, ${n} frames)\n${j}")
  endif()
  string(JSON err_p50 GET "${j}" angle_deg "view error at photon" p50)
  message(STATUS "view error at photon p50 = ${err_p50} deg over ${n} frames")
else()
  p50(perceived "perceived direct")
  math(EXPR lo "2 * ${delay}")
  check("perceived direct p50 (ms)" ${perceived} ${lo} 3000)
endif()
