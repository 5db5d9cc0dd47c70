#pragma once
// OpenCV's pinhole camera with Brown-Conrady distortion (fx, fy, cx, cy; k1, k2, p1, p2, k3)
// as pure functions. The same functions are the CPU reference in tests and the
// specification that shaders/include/camera_model.inc.glsl implements.
//
// Frames: the camera frame is OpenCV's (x right, y down, z forward); pixel (0,0) is the
// centre of the top-left pixel, as in cv::projectPoints.
#include <algorithm>
#include <optional>
#include <string>

#include "panoview/core/orientation.hpp"

namespace panoview {

struct CameraIntrinsics {
    int width = 0;
    int height = 0;
    double fx = 0, fy = 0, cx = 0, cy = 0;
    double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;

    /// A distortion-free camera with the given horizontal field of view, centred.
    static CameraIntrinsics ideal(int width, int height, double hfov_deg);
    bool has_distortion() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }
    /// Throws panoview::Error naming `where` if sizes, focal lengths or coefficients are unusable.
    void validate(const std::string& where) const;
};

/// Rigid placement of an eye camera on the head, both in the head's REP-103 frame.
struct EyeExtrinsics {
    Vec3 t_head_eye_m = Vec3::Zero();  ///< camera centre relative to the neck rotation centre
    YprDeg R_head_eye_deg;             ///< camera axes relative to head axes (vergence etc.)
};

struct CameraModel {
    CameraIntrinsics intrinsics;
    EyeExtrinsics extrinsics;
};

/// Normalised undistorted image point (x/z, y/z) -> normalised distorted point.
Vec2 distort_normalized(const CameraIntrinsics& K, const Vec2& xy);

/// Inverse of distort_normalized by fixed-point iteration (as cv::undistortPoints does),
/// refined with Newton steps; accurate to < 1e-9 inside the calibrated field.
Vec2 undistort_normalized(const CameraIntrinsics& K, const Vec2& xy_distorted);

/// Camera-frame point (z > 0) -> pixel. Returns nullopt behind the camera.
std::optional<Vec2> project_point(const CameraIntrinsics& K, const Vec3& p_cam);

/// Pixel -> unit ray in the camera frame (through undistortion).
Vec3 unproject_pixel(const CameraIntrinsics& K, const Vec2& px);

/// Signed distance (pixels) from a pixel position to the image border, > 0 inside (pixel
/// centres at integers, the border half a pixel beyond the outer ones): the CPU reference
/// of the shaders' image_edge_distance.
inline double image_edge_distance(const CameraIntrinsics& K, const Vec2& px) {
    return std::min({px.x() + 0.5, px.y() + 0.5, K.width - 0.5 - px.x(), K.height - 0.5 - px.y()});
}

}  // namespace panoview
