# Fails when a compositor benchmark needs a shared library it must not: scripts/gpu-bundle.sh
# carries these binaries with their libraries to a GPU machine within the device tool's
# 64 MiB, which OpenCV's imgcodecs (GDAL and ~170 MB behind it) or the simulator's assimp
# would break. READELF and BINARIES (a ;-list) come from the build.
set(bad "")
foreach(bin IN LISTS BINARIES)
  execute_process(COMMAND "${READELF}" -d "${bin}" OUTPUT_VARIABLE dyn RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cannot read the dynamic section of ${bin}")
  endif()
  string(REGEX MATCHALL "\\(NEEDED\\)[^\n]*\\[[^]]*\\]" needed "${dyn}")
  if(NOT needed)
    message(FATAL_ERROR "${bin}: no NEEDED entries read (is READELF right?)")
  endif()
  foreach(n IN LISTS needed)
    if(n MATCHES "opencv_imgcodecs|opencv_videoio|opencv_calib3d|assimp|gdal|glfw")
      list(APPEND bad "${bin}: ${n}")
    endif()
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "benchmarks that must travel need libraries they must not: ${bad}")
endif()
