# The simulated robot's cameras: GL scene rendering on top of the thin GL layer.
add_library(panoview_sim STATIC src/scene_renderer.cpp src/simulated_robot.cpp)
add_library(panoview::sim ALIAS panoview_sim)
target_include_directories(panoview_sim PUBLIC include)
# The binding points both languages read (shaders/include/bindings.inc.glsl).
target_include_directories(panoview_sim PRIVATE ${PANOVIEW_SHADER_DIR}/include)
target_link_libraries(panoview_sim PUBLIC panoview::robot panoview::gl PRIVATE spdlog::spdlog)
