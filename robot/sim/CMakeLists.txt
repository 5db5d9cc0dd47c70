# The simulated robot's cameras: GL scene rendering on top of the thin GL layer.
add_library(panoview_sim STATIC src/scene_renderer.cpp src/simulated_robot.cpp)
add_library(panoview::sim ALIAS panoview_sim)
target_include_directories(panoview_sim PUBLIC include)
target_link_libraries(panoview_sim PUBLIC panoview::robot panoview::gl PRIVATE spdlog::spdlog)
