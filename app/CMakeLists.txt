# The panoview command-line program: wires core, io and renderer together.
add_executable(panoview
  main.cpp
  paths.cpp
  render_command.cpp
  demo_data.cpp
  link_commands.cpp
  replay_command.cpp
  eval_command.cpp)
target_link_libraries(panoview PRIVATE panoview::core panoview::io panoview::renderer panoview::net panoview::robot panoview::sim panoview::operator
  CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json OpenCV::core OpenCV::imgproc OpenCV::imgcodecs OpenCV::videoio)
target_compile_definitions(panoview PRIVATE
  PANOVIEW_DEFAULT_SHADER_DIR="${PANOVIEW_SHADER_DIR}"
  PANOVIEW_DEFAULT_ASSET_DIR="${PANOVIEW_ASSET_DIR}"
  PANOVIEW_VERSION="${PROJECT_VERSION}")
add_dependencies(panoview panoview_shaders_checked)
