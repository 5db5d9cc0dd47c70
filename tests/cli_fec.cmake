# Error correction over a lossy link: 3 % of the robot's datagrams lost (a 25 to 60
# datagram stereo pair then loses most frames whole), recovery blocks at a quarter.
set(dir "${OUT}/cli_fec")
file(REMOVE_RECURSE "${dir}")
execute_process(
  COMMAND "${PANOVIEW}" robot --source frames --frames "${ASSETS}/demo" --listen 127.0.0.1:${PORT} --duration 5
          --link-loss 0.03 --fec 0.25
  COMMAND "${PANOVIEW}" operator --connect 127.0.0.1:${PORT} --duration 3 --dump "${dir}"
  RESULTS_VARIABLE rcs OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rcs STREQUAL "0;0")
  message(FATAL_ERROR "exit codes ${rcs}\n${out}${err}")
endif()
string(REGEX MATCH "rebuilt by error correction ([0-9]+)" m "${out}${err}")
if(NOT m OR CMAKE_MATCH_1 LESS 10)
  message(FATAL_ERROR "no frames rebuilt by error correction:\n${out}${err}")
endif()
string(REGEX MATCH "recovery blocks sent ([0-9]+)" m "${out}${err}")
if(NOT m)
  message(FATAL_ERROR "the robot sent no recovery blocks:\n${out}${err}")
endif()
# Without correction about four pairs in five would be lost (the demo's pairs are 54
# datagrams: 0.97^54 = 0.19 arrive whole, about 35 eye frames in 3 s); with it nearly none
# (180 at 30 pairs/s; the operator's first connection attempt may cost a little of it).
file(STRINGS "${dir}/index.csv" rows REGEX "^[lr]")
list(LENGTH rows n)
if(n LESS 120)
  message(FATAL_ERROR "only ${n} eye frames arrived through the lossy link\n${out}${err}")
endif()
