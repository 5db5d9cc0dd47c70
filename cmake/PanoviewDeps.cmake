# Imported targets for the Debian 12 packages panoview uses where Debian ships no
# CMake config for exactly what we need.

# --- OpenCV, per module ------------------------------------------------------------
# Debian's per-module -dev packages (far smaller than libopencv-dev) ship headers and
# libraries but no OpenCVConfig.cmake, so the modules are found directly.
find_path(OpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(mod IN ITEMS core imgproc imgcodecs calib3d videoio)
  find_library(OpenCV_${mod}_LIBRARY opencv_${mod} REQUIRED)
  add_library(OpenCV::${mod} UNKNOWN IMPORTED)
  set_target_properties(OpenCV::${mod} PROPERTIES
    IMPORTED_LOCATION "${OpenCV_${mod}_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${OpenCV_INCLUDE_DIR}")
endforeach()

# --- shaderc -------------------------------------------------------------------------
# On Debian 12 only one combination links and runs (shared/platform-notes.md): the static
# libshaderc_combined.a (shaderc's own code) with Debian's static glslang and SPIRV-Tools
# inside one link group. The shared libshaderc.so.1 misses glslang symbols.
find_path(Shaderc_INCLUDE_DIR shaderc/shaderc.hpp REQUIRED)
find_library(Shaderc_COMBINED libshaderc_combined.a REQUIRED)
set(_shaderc_parts glslang MachineIndependent OSDependent OGLCompiler GenericCodeGen SPIRV
    glslang-default-resource-limits SPIRV-Tools-opt SPIRV-Tools)
set(_shaderc_libs)
foreach(lib IN LISTS _shaderc_parts)
  find_library(Shaderc_${lib} lib${lib}.a REQUIRED)
  list(APPEND _shaderc_libs "${Shaderc_${lib}}")
endforeach()
find_package(Threads REQUIRED)
add_library(panoview_shaderc INTERFACE)
add_library(panoview::shaderc ALIAS panoview_shaderc)
string(JOIN "," _shaderc_group ${Shaderc_COMBINED} ${_shaderc_libs})
target_include_directories(panoview_shaderc INTERFACE "${Shaderc_INCLUDE_DIR}")
target_link_libraries(panoview_shaderc INTERFACE
  "$<LINK_GROUP:RESCAN,${Shaderc_COMBINED},${_shaderc_libs}>" Threads::Threads)

# --- epoxy (GL + EGL loader) -----------------------------------------------------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
# --- GLFW (windows: an extended-mode HMD, a desk window) -------------------------------
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
