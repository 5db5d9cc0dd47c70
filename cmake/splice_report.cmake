# Script mode (cmake -P): puts an eval report into a document, so the document's measured
# tables and figures are exactly what one run of `panoview eval` wrote.
#   -DREPORT=<eval --out dir> -DDOC=<markdown file>
# Between the lines "<!-- eval-report:begin -->" and "<!-- eval-report:end -->" of DOC goes
# REPORT/report.md without its title, its headings one level down; its figures are copied
# to DOC's folder/figures (figures of an earlier report there are removed) and linked there.
# Everything outside the markers is left as it is.
foreach(v REPORT DOC)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "splice_report: -D${v}=... is required")
  endif()
endforeach()
if(NOT EXISTS "${REPORT}/report.md")
  message(FATAL_ERROR "splice_report: no ${REPORT}/report.md (run panoview eval --out ${REPORT} first)")
endif()
if(NOT EXISTS "${DOC}")
  message(FATAL_ERROR "splice_report: no document ${DOC}")
endif()
set(begin_marker "<!-- eval-report:begin -->")
set(end_marker "<!-- eval-report:end -->")
file(READ "${DOC}" doc)
string(FIND "${doc}" "${begin_marker}" b)
string(FIND "${doc}" "${end_marker}" e)
if(b EQUAL -1 OR e EQUAL -1 OR e LESS b)
  message(FATAL_ERROR "splice_report: ${DOC} has no '${begin_marker}' ... '${end_marker}' region")
endif()

file(READ "${REPORT}/report.md" report)
# Drop the title line; every heading one level down (the report sits under a section).
string(FIND "${report}" "\n" nl)
math(EXPR nl "${nl} + 1")
string(SUBSTRING "${report}" ${nl} -1 report)
string(REPLACE "\n#" "\n##" report "\n${report}")
string(REGEX REPLACE "\\]\\(([A-Za-z0-9_.-]+\\.png)\\)" "](figures/\\1)" report "${report}")
string(STRIP "${report}" report)

get_filename_component(doc_dir "${DOC}" DIRECTORY)
set(fig_dir "${doc_dir}/figures")
file(MAKE_DIRECTORY "${fig_dir}")
file(GLOB old "${fig_dir}/beta_*.png" "${fig_dir}/coverage*.png")
if(old)
  file(REMOVE ${old})
endif()
file(GLOB figures "${REPORT}/*.png")
foreach(f ${figures})
  file(COPY "${f}" DESTINATION "${fig_dir}")
endforeach()

string(LENGTH "${begin_marker}" blen)
math(EXPR head_len "${b} + ${blen}")
string(SUBSTRING "${doc}" 0 ${head_len} head)
string(SUBSTRING "${doc}" ${e} -1 tail)
file(WRITE "${DOC}" "${head}\n${report}\n${tail}")
list(LENGTH figures nfig)
message(STATUS "splice_report: ${DOC} now holds ${REPORT}/report.md; ${nfig} figures in ${fig_dir}")
