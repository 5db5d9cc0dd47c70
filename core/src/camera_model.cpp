#include "panoview/core/camera_model.hpp"

#include <cmath>

#include "panoview/core/error.hpp"

namespace panoview {

CameraIntrinsics CameraIntrinsics::ideal(int width, int height, double hfov_deg) {
    CameraIntrinsics K;
    K.width = width;
    K.height = height;
    K.fx = K.fy = 0.5 * width / std::tan(0.5 * deg_to_rad(hfov_deg));
    K.cx = 0.5 * (width - 1);
    K.cy = 0.5 * (height - 1);
    return K;
}

void CameraIntrinsics::validate(const std::string& where) const {
    // 16k is far above any eye camera and keeps texture sizes legal on every driver.
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
        throw Error(where, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                               " is outside 1..16384");
    for (double v : {fx, fy, cx, cy, k1, k2, p1, p2, k3})
        if (!std::isfinite(v)) throw Error(where, "camera parameters contain NaN or inf");
    if (fx <= 0 || fy <= 0) throw Error(where, "focal lengths must be positive");
}

Vec2 distort_normalized(const CameraIntrinsics& K, const Vec2& p) {
    const double x = p.x(), y = p.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (K.k1 + r2 * (K.k2 + r2 * K.k3));
    return {x * radial + 2.0 * K.p1 * x * y + K.p2 * (r2 + 2.0 * x * x),
            y * radial + K.p1 * (r2 + 2.0 * y * y) + 2.0 * K.p2 * x * y};
}

Vec2 undistort_normalized(const CameraIntrinsics& K, const Vec2& d) {
    if (!K.has_distortion()) return d;
    // Fixed-point iteration converges from the distorted point for moderate distortion...
    Vec2 u = d;
    for (int i = 0; i < 20; ++i) {
        const Vec2 e = distort_normalized(K, u) - d;
        u -= e;
        if (e.squaredNorm() < 1e-24) break;
    }
    // ...then Newton with a numeric Jacobian removes the residual for strong distortion.
    for (int i = 0; i < 5; ++i) {
        const Vec2 e = distort_normalized(K, u) - d;
        if (e.squaredNorm() < 1e-26) break;
        const double h = 1e-7;
        Eigen::Matrix2d J;
        J.col(0) = (distort_normalized(K, u + Vec2(h, 0)) - distort_normalized(K, u - Vec2(h, 0))) / (2 * h);
        J.col(1) = (distort_normalized(K, u + Vec2(0, h)) - distort_normalized(K, u - Vec2(0, h))) / (2 * h);
        u -= J.inverse() * e;
    }
    return u;
}

std::optional<Vec2> project_point(const CameraIntrinsics& K, const Vec3& p) {
    if (p.z() <= 1e-12) return std::nullopt;
    const Vec2 d = distort_normalized(K, {p.x() / p.z(), p.y() / p.z()});
    return Vec2{K.fx * d.x() + K.cx, K.fy * d.y() + K.cy};
}

Vec3 unproject_pixel(const CameraIntrinsics& K, const Vec2& px) {
    const Vec2 d{(px.x() - K.cx) / K.fx, (px.y() - K.cy) / K.fy};
    const Vec2 u = undistort_normalized(K, d);
    return Vec3(u.x(), u.y(), 1.0).normalized();
}

}  // namespace panoview
