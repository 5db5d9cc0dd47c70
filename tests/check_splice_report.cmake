# cmake/splice_report.cmake puts an eval report between a document's markers and nothing
# else changes: run on a copy of docs/evaluation.md (so the real document keeps a region
# to regenerate) with a small fixed report, and on a document without markers (refused).
#   -DSRC=<source dir> -DOUT=<scratch dir>
set(dir "${OUT}/splice_report")
file(REMOVE_RECURSE "${dir}")
file(MAKE_DIRECTORY "${dir}/docs/figures")
file(COPY "${SRC}/docs/evaluation.md" DESTINATION "${dir}/docs")
file(WRITE "${dir}/docs/figures/beta_old_preset.png" "stale")
file(WRITE "${dir}/docs/figures/keep.png" "not a report figure")
set(doc "${dir}/docs/evaluation.md")
file(READ "${doc}" before)
execute_process(COMMAND "${CMAKE_COMMAND}" -DREPORT=${SRC}/tests/data/splice_report/report -DDOC=${doc}
  -P "${SRC}/cmake/splice_report.cmake" RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "splice_report failed on docs/evaluation.md (${rc}):\n${o}${e}")
endif()
file(READ "${doc}" after)
foreach(want "\n### Table I: perceived latency (ms)\n" "\n#### The same by the paper's method\n"
             "| paper | direct | 111.1 |" "- commit: `0123abcd`" "](figures/beta_paper_horizontal.png)")
  string(FIND "${after}" "${want}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the spliced document lacks '${want}':\n${after}")
  endif()
endforeach()
string(FIND "${after}" "panoview eval: direct against panoramic" at)
if(NOT at EQUAL -1)
  message(FATAL_ERROR "the report's title was spliced in too")
endif()
# Outside the markers, the document is as it was.
foreach(which before after)
  string(FIND "${${which}}" "<!-- eval-report:begin -->" b)
  string(FIND "${${which}}" "<!-- eval-report:end -->" en)
  string(SUBSTRING "${${which}}" 0 ${b} head_${which})
  string(SUBSTRING "${${which}}" ${en} -1 tail_${which})
endforeach()
if(NOT head_before STREQUAL head_after OR NOT tail_before STREQUAL tail_after)
  message(FATAL_ERROR "splice_report changed the document outside its markers")
endif()
if(NOT EXISTS "${dir}/docs/figures/beta_paper_horizontal.png" OR EXISTS "${dir}/docs/figures/beta_old_preset.png"
   OR NOT EXISTS "${dir}/docs/figures/keep.png")
  message(FATAL_ERROR "figures: the report's not copied, an old report's not removed, or another figure removed")
endif()
# A document without the markers is refused by name, and left alone.
file(WRITE "${dir}/plain.md" "no markers here\n")
execute_process(COMMAND "${CMAKE_COMMAND}" -DREPORT=${SRC}/tests/data/splice_report/report -DDOC=${dir}/plain.md
  -P "${SRC}/cmake/splice_report.cmake" RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e)
file(READ "${dir}/plain.md" plain)
string(REGEX REPLACE "[ \n]+" " " e "${e}")  # cmake wraps its messages
if(rc EQUAL 0 OR NOT "${e}" MATCHES "plain.md has no '<!-- eval-report:begin -->'" OR NOT plain STREQUAL "no markers here\n")
  message(FATAL_ERROR "a document without markers was not refused by name (${rc}):\n${o}${e}")
endif()
