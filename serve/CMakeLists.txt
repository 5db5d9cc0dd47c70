# The robot's serving loop: a RobotSource served through a RobotEndpoint (above robot and
# net, which know nothing of each other).
add_library(panoview_serve STATIC src/robot_server.cpp)
add_library(panoview::serve ALIAS panoview_serve)
target_include_directories(panoview_serve PUBLIC include)
target_link_libraries(panoview_serve PUBLIC panoview::robot panoview::net PRIVATE spdlog::spdlog)
