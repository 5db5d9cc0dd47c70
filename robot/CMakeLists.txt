# The robot side: head guard, mechanics, encoders, scenes, sources. Depends on core and
# io (not on the renderer or the network); robot/sim adds the GL camera simulation.
find_package(assimp REQUIRED)
add_library(panoview_robot STATIC src/head.cpp src/scene.cpp src/warm_up.cpp src/robot_config.cpp src/replay_source.cpp src/video_source.cpp
  src/command_tracker.cpp src/import.cpp src/frame_dump.cpp src/yarp_robot.cpp src/icub_kinematics.cpp src/stereo_depth.cpp)
add_library(panoview::robot ALIAS panoview_robot)
target_include_directories(panoview_robot PUBLIC include)
target_link_libraries(panoview_robot PUBLIC panoview::core panoview::io panoview::yarp PRIVATE OpenCV::videoio OpenCV::calib3d OpenCV::imgproc assimp::assimp spdlog::spdlog nlohmann_json::nlohmann_json)
add_subdirectory(sim)
