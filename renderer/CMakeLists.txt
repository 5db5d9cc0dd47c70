# Splice and stereo passes, built on the GL layer; no GL headers here.
add_library(panoview_renderer STATIC
  src/pass_params.cpp
  src/programs.cpp
  src/panorama_renderer.cpp
  src/splice_pass.cpp
  src/status_panel_pass.cpp
  src/stereo_pass.cpp)
add_library(panoview::renderer ALIAS panoview_renderer)
target_include_directories(panoview_renderer PUBLIC include)
# The binding points both languages read (shaders/include/bindings.inc.glsl).
target_include_directories(panoview_renderer PRIVATE ${PANOVIEW_SHADER_DIR}/include)
target_link_libraries(panoview_renderer PUBLIC panoview::core panoview::renderer_cpu panoview::gl PRIVATE spdlog::spdlog)

# Build-time check: every program variant the renderer can build compiles to SPIR-V.
add_executable(panoview_shader_check tools/shader_check.cpp)
target_link_libraries(panoview_shader_check PRIVATE panoview_renderer)
file(GLOB_RECURSE _shader_files CONFIGURE_DEPENDS "${PANOVIEW_SHADER_DIR}/*.glsl")
add_custom_command(
  OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/shaders.checked"
  COMMAND panoview_shader_check "${PANOVIEW_SHADER_DIR}"
  COMMAND ${CMAKE_COMMAND} -E touch "${CMAKE_CURRENT_BINARY_DIR}/shaders.checked"
  DEPENDS panoview_shader_check ${_shader_files}
  COMMENT "Checking shaders (every variant through shaderc)")
add_custom_target(panoview_shaders_checked ALL DEPENDS "${CMAKE_CURRENT_BINARY_DIR}/shaders.checked")

# Build-time check: the renderer's public header compiles with no GL layer in sight (no
# panoview/gl, epoxy or shaderc include path), so it stays API-agnostic.
add_library(panoview_renderer_api_check OBJECT tools/api_check.cpp)
target_include_directories(panoview_renderer_api_check PRIVATE include
  $<TARGET_PROPERTY:panoview_core,INTERFACE_INCLUDE_DIRECTORIES>)
