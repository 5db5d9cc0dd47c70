# The operator side: the display loop core joining the network to the renderer, and the
# operator's pose sources. Depends on renderer and net (the safety guard is core's), not on
# robot: no scene loading, camera capture or YARP client comes with it.
pkg_check_modules(OPENHMD REQUIRED IMPORTED_TARGET openhmd)
add_library(panoview_operator STATIC src/compositor.cpp src/pose_source.cpp src/openhmd_pose.cpp src/status_text.cpp
  src/latency.cpp src/view_recorder.cpp src/replay.cpp src/display_loop.cpp src/xr_display.cpp)
add_library(panoview::operator ALIAS panoview_operator)
target_include_directories(panoview_operator PUBLIC include)
target_link_libraries(panoview_operator PUBLIC panoview::renderer panoview::net panoview::io panoview::xr
  PRIVATE spdlog::spdlog nlohmann_json::nlohmann_json PkgConfig::OPENHMD OpenCV::core OpenCV::imgproc OpenCV::imgcodecs OpenCV::videoio)
