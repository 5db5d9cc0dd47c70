# The robot side (pure): head guard, mechanics, encoders. Depends on core only.
add_library(panoview_robot STATIC src/head.cpp)
add_library(panoview::robot ALIAS panoview_robot)
target_include_directories(panoview_robot PUBLIC include)
target_link_libraries(panoview_robot PUBLIC panoview::core)
