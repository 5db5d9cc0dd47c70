# The panoview command-line program: options and wiring over the libraries (docs/architecture.md).
add_executable(panoview
  main.cpp
  paths.cpp
  render_command.cpp
  demo_data.cpp
  signals.cpp
  robot_command.cpp
  operator_command.cpp
  sim_command.cpp
  replay_command.cpp
  eval_command.cpp)
target_link_libraries(panoview PRIVATE panoview::core panoview::io panoview::renderer panoview::net panoview::robot panoview::sim panoview::operator panoview::serve panoview::eval
  CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json OpenCV::core OpenCV::imgproc OpenCV::imgcodecs OpenCV::videoio)
target_compile_definitions(panoview PRIVATE
  PANOVIEW_DEFAULT_SHADER_DIR="${PANOVIEW_SHADER_DIR}"
  PANOVIEW_DEFAULT_ASSET_DIR="${PANOVIEW_ASSET_DIR}"
  PANOVIEW_VERSION="${PROJECT_VERSION}")
add_dependencies(panoview panoview_shaders_checked)
