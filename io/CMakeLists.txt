# Files: camera calibration YAML, HMD profiles, frame indexes, images.
find_package(Threads REQUIRED)
add_library(panoview_io STATIC
  src/camera_yaml.cpp
  src/hmd_profile_json.cpp
  src/image_io.cpp
  src/frame_index.cpp
  src/json_file.cpp
  src/orientation_track.cpp
  src/recording.cpp
  src/panorama_export.cpp
  src/yarp_dump.cpp
  src/process_memory.cpp)
add_library(panoview::io ALIAS panoview_io)
target_include_directories(panoview_io PUBLIC include)
target_link_libraries(panoview_io PUBLIC panoview::core nlohmann_json::nlohmann_json
  PRIVATE OpenCV::core OpenCV::imgproc OpenCV::imgcodecs spdlog::spdlog Threads::Threads)
