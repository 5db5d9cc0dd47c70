# Plain types and pure functions; depends on nothing but Eigen (header-only maths).
add_library(panoview_core STATIC
  src/orientation.cpp
  src/orientation_predictor.cpp
  src/camera_model.cpp
  src/hmd_profile.cpp
  src/panorama_geometry.cpp
  src/depth.cpp
  src/series.cpp
  src/safety_guard.cpp)
add_library(panoview::core ALIAS panoview_core)
target_include_directories(panoview_core PUBLIC include)
target_link_libraries(panoview_core PUBLIC Eigen3::Eigen)
