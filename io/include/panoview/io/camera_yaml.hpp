#pragma once
// Camera models from the YAML that OpenCV's calibration writes (cv::FileStorage):
// camera_matrix, distortion_coefficients, image_width, image_height. panoview adds two
// optional keys for the eye's placement on the head (head frame, REP-103):
//   eye_position_m: [x, y, z]          (default 0, 0, 0)
//   eye_orientation_deg: [yaw, pitch, roll]  (default 0, 0, 0)
#include <filesystem>

#include "panoview/core/camera_model.hpp"

namespace panoview::io {

CameraModel load_camera_yaml(const std::filesystem::path& file);
void save_camera_yaml(const std::filesystem::path& file, const CameraModel& cam);

}  // namespace panoview::io
