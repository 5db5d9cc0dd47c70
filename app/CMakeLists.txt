# The panoview command-line program: options and wiring over the libraries (docs/architecture.md).
# The commit it is built from, refreshed on every build (reports name it: docs/evaluation.md).
set(PANOVIEW_BUILD_INFO "${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp")
add_custom_target(panoview_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${PANOVIEW_BUILD_INFO} -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${PANOVIEW_BUILD_INFO}
  COMMENT "panoview: build info (commit)")
add_executable(panoview
  ${PANOVIEW_BUILD_INFO}
  provenance.cpp
  main.cpp
  paths.cpp
  render_command.cpp
  demo_data.cpp
  signals.cpp
  robot_command.cpp
  operator_command.cpp
  sim_command.cpp
  replay_command.cpp
  eval_command.cpp
  depth_probe.cpp)
target_link_libraries(panoview PRIVATE panoview::core panoview::io panoview::renderer panoview::net panoview::robot panoview::sim panoview::operator panoview::xr panoview::serve panoview::eval
  CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json OpenCV::core OpenCV::imgproc OpenCV::imgcodecs OpenCV::videoio)
target_compile_definitions(panoview PRIVATE
  PANOVIEW_DEFAULT_SHADER_DIR="${PANOVIEW_SHADER_DIR}"
  PANOVIEW_DEFAULT_ASSET_DIR="${PANOVIEW_ASSET_DIR}"
  PANOVIEW_VERSION="${PROJECT_VERSION}")
add_dependencies(panoview panoview_shaders_checked panoview_build_info)
