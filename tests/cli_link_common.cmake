# Shared by the CLI scripts that run a robot (replaying the demo frames) and an operator
# against each other over loopback on PORT: the run with its exit codes checked, and the
# operator's statistics at exit.

# link_run(ROBOT <robot args> OPERATOR <operator args>): sets `out` (stdout and stderr of
# both) in the caller; fails the test on a non-zero exit.
function(link_run)
  cmake_parse_arguments(PARSE_ARGV 0 A "" "" "ROBOT;OPERATOR")
  execute_process(
    COMMAND "${PANOVIEW}" robot --source frames --frames "${ASSETS}/demo" --listen 127.0.0.1:${PORT} ${A_ROBOT}
    COMMAND "${PANOVIEW}" operator --connect 127.0.0.1:${PORT} ${A_OPERATOR}
    RESULTS_VARIABLE rcs OUTPUT_VARIABLE o ERROR_VARIABLE e)
  if(NOT rcs STREQUAL "0;0")
    message(FATAL_ERROR "exit codes ${rcs}\n${o}${e}")
  endif()
  set(out "${o}${e}" PARENT_SCOPE)
endfunction()

# operator_last_frames(VAR TEXT): the last of the operator's frame statistics lines.
function(operator_last_frames var text)
  string(REGEX MATCHALL "frames: [^\n]*receiver reports sent[^\n]*" lines "${text}")
  list(POP_BACK lines last)
  set(${var} "${last}" PARENT_SCOPE)
endfunction()
