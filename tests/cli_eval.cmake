# panoview eval, short: panoramic must beat direct by a wide margin on every motion, in
# rotation error and in perceived latency. Relative figures only: no absolute times. A
# ratio over no frames is null in summary.json (read here as empty), which fails every
# comparison below: none can pass vacuously.
set(dir "${OUT}/cli_eval")
file(REMOVE_RECURSE "${dir}")
execute_process(COMMAND "${PANOVIEW}" eval --out "${dir}" --preset lan --no-warm-up --duration 3 --period 4 --trials 1
  --motion horizontal,vertical,freeform --stamp-offsets 0,40 --step-period 2
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "panoview eval failed (${rc}):\n${out}${err}")
endif()
foreach(f report.md summary.json config.json beta_lan_horizontal.png runs/lan_direct_vertical_4s_0.csv)
  if(NOT EXISTS "${dir}/${f}")
    message(FATAL_ERROR "eval wrote no ${f}")
  endif()
endforeach()
file(READ "${dir}/summary.json" j)
foreach(motion horizontal vertical freeform)
  string(JSON n GET "${j}" lan panoramic beta_deg ${motion} n)
  string(JSON d GET "${j}" lan direct beta_deg ${motion} rms)
  string(JSON r GET "${j}" lan panoramic_over_direct beta_rms ${motion})
  message(STATUS "${motion}: beta_off RMS direct ${d} deg; panoramic/direct ${r} over ${n} frames")
  if(r STREQUAL "" OR n LESS 10 OR d LESS 1 OR NOT r LESS 0.2)
    message(FATAL_ERROR "${motion}: panoramic does not beat direct by a wide margin (ratio ${r}, direct ${d} deg, ${n} frames)\n${j}")
  endif()
endforeach()
string(JSON r GET "${j}" lan panoramic_over_direct perceived_mean)
string(JSON pn GET "${j}" lan panoramic perceived_ms n)
string(JSON dn GET "${j}" lan direct perceived_ms n)
message(STATUS "perceived latency panoramic/direct: ${r} (over ${pn} / ${dn} frames)")
if(r STREQUAL "" OR pn LESS 10 OR dn LESS 10 OR NOT r LESS 0.34)
  message(FATAL_ERROR "panoramic perceived latency is not a third of direct's or less (ratio ${r})\n${j}")
endif()
# Beyond the paper: stamps 40 ms off the truth put frames where the head was not.
string(JSON a GET "${j}" stamp_offset 0 rms)
string(JSON b GET "${j}" stamp_offset 40 rms)
message(STATUS "panoramic beta_off RMS with the encoder stamps 0 / 40 ms off: ${a} / ${b} deg")
if(NOT a LESS b)
  message(FATAL_ERROR "a 40 ms stamp misalignment did not raise panoramic mode's error (${a} -> ${b} deg)")
endif()
# Beyond the paper: the eyes' parallax. The panorama sphere is exact only for points on it;
# a near object (0.5 m) must show more panoramic error than a far one.
string(JSON near GET "${j}" lan panoramic beta_parallax "0.5 m" rms)
string(JSON far GET "${j}" lan panoramic beta_parallax "far" rms)
message(STATUS "panoramic beta_off RMS with parallax, 0.5 m / far: ${near} / ${far} deg")
if(NOT far LESS near)
  message(FATAL_ERROR "near objects show no more parallax error than far ones (${near} vs ${far} deg)")
endif()
string(JSON fill_n GET "${j}" fill_ms horizontal n)
message(STATUS "newly seen regions (horizontal): ${fill_n} episodes")
# The paper's own method: step turns, the output filmed at 60 fps, frames counted.
string(JSON nd GET "${j}" lan direct filmed_ms n)
string(JSON np GET "${j}" lan panoramic filmed_ms n)
string(JSON fd GET "${j}" lan direct filmed_ms mean)
string(JSON fp GET "${j}" lan panoramic filmed_ms mean)
message(STATUS "filmed latency direct ${fd} ms (${nd} turns), panoramic ${fp} ms (${np} turns)")
if(nd LESS 1 OR np LESS 1)
  message(FATAL_ERROR "the filmed method measured no turn (direct ${nd}, panoramic ${np})")
endif()
# One turn each, counted in 60 fps frames: the panoramic figure is the display loop's own
# frame time, which beside other tests on two cores read 100 ms once (direct 217 ms), so
# this cross-check asks for half; the perceived latency above carries the third.
string(JSON r GET "${j}" lan panoramic_over_direct filmed_mean)
if(NOT r LESS 0.5)
  message(FATAL_ERROR "filmed: panoramic latency is not half of direct's or less (${fp} vs ${fd} ms)")
endif()
# Beyond the paper: panoramic runs rendered for the predicted photon time show the view
# nearer the head when it is seen than the paper's unpredicted view (over all the motions'
# frames: one short run each, so a single motion's figure is noisy).
foreach(motion horizontal vertical freeform)
  string(JSON a GET "${j}" prediction ${motion} sampled mean)
  string(JSON b GET "${j}" prediction ${motion} predicted mean)
  message(STATUS "${motion}: view error when seen, as sampled ${a} deg, predicted ${b} deg")
endforeach()
string(JSON a GET "${j}" prediction all sampled mean)
string(JSON b GET "${j}" prediction all predicted mean)
string(JSON r GET "${j}" prediction all predicted_over_sampled)
message(STATUS "all motions: view error when seen ${a} -> ${b} deg with prediction (ratio ${r})")
if(NOT r LESS 0.8)
  message(FATAL_ERROR "prediction did not bring the view nearer the head when seen (${a} -> ${b} deg)\n${j}")
endif()
