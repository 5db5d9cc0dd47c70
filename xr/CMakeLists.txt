# panoview as an OpenXR application: instance, session on panoview's GL context, spaces,
# swapchains, frame loop (session.hpp), and the pure view/layer maths (views.hpp).
# Debian's loader and headers (libopenxr-dev 1.0.20); the runtime is found at run time.
find_package(OpenXR REQUIRED CONFIG)
add_library(panoview_xr STATIC src/views.cpp src/session.cpp)
add_library(panoview::xr ALIAS panoview_xr)
target_include_directories(panoview_xr PUBLIC include)
target_link_libraries(panoview_xr PUBLIC panoview::core panoview::gl
  PRIVATE OpenXR::openxr_loader OpenXR::headers spdlog::spdlog)
# OpenXR's idiom {XR_TYPE_...} zeroes every other field on purpose.
set_source_files_properties(src/session.cpp PROPERTIES COMPILE_OPTIONS -Wno-missing-field-initializers)
