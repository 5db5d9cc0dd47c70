#include "panoview/xr/views.hpp"

#include <cmath>

#include <fmt/format.h>

#include "panoview/core/error.hpp"

namespace panoview::xr {
namespace {

bool finite(const Fov& f) {
    return std::isfinite(f.left) && std::isfinite(f.right) && std::isfinite(f.up) && std::isfinite(f.down);
}

}  // namespace

const Mat3& rep_from_xr() {
    // rep x (forward) = -xr z; rep y (left) = -xr x; rep z (up) = xr y.
    static const Mat3 C = (Mat3() << 0, 0, -1, -1, 0, 0, 0, 1, 0).finished();
    return C;
}

YprDeg ypr_from_xr(const Eigen::Quaterniond& q_xr) {
    const Mat3 R = rep_from_xr() * q_xr.normalized().toRotationMatrix() * rep_from_xr().transpose();
    return ypr_from_rotation(R);
}

Eigen::Quaterniond xr_from_ypr(const YprDeg& ypr) {
    const Mat3 R = rep_from_xr().transpose() * rotation_from_ypr(ypr) * rep_from_xr();
    return Eigen::Quaterniond(R).normalized();
}

double heading_rad(const Eigen::Quaterniond& q_xr) {
    const Vec3 fwd = q_xr.normalized() * Vec3(0, 0, -1);
    return std::atan2(-fwd.x(), -fwd.z());
}

bool valid_pose(const XrPoseData& p) {
    const auto& q = p.orientation.coeffs();
    return q.allFinite() && p.position_m.allFinite() && std::abs(q.norm() - 1.0) < 1e-3;
}

ViewLayout layout_views(const std::array<Fov, 2>& fov, int width_px, double refresh_hz,
                        const std::array<YprDeg, 2>& eye_rotation) {
    const double limit = deg_to_rad(89.0);
    for (int e = 0; e < 2; ++e) {
        const Fov& f = fov[e];
        if (!finite(f) || !(f.left < f.right) || !(f.down < f.up) || std::abs(f.left) > limit ||
            std::abs(f.right) > limit || std::abs(f.up) > limit || std::abs(f.down) > limit)
            throw Error("xr: views", fmt::format("the runtime's {} field of view (left {}, right {}, up {}, down {} rad) "
                                                 "is not a field a pinhole can render",
                                                 eye_name(Eye(e)), f.left, f.right, f.up, f.down));
        if (!eye_rotation[e].is_finite()) throw Error("xr: views", fmt::format("{} view rotation is not finite", eye_name(Eye(e))));
    }
    if (width_px < 16 || width_px > 16384) throw Error("xr: views", fmt::format("recommended width {} px is absurd", width_px));
    // One focal length for both eyes (the profile has one), from the wider eye.
    double wide = 0, tall = 0;
    for (const Fov& f : fov) {
        wide = std::max(wide, std::tan(f.right) - std::tan(f.left));
        tall = std::max(tall, std::tan(f.up) - std::tan(f.down));
    }
    const double f_px = width_px / wide;
    const int height_px = int(std::ceil(f_px * tall - 1e-6));
    ViewLayout v;
    v.eye_width_px = width_px;
    v.eye_height_px = height_px;
    // Each eye's lens centre (OpenCV convention: pixel centres at integers).
    std::array<Vec2, 2> c;
    for (int e = 0; e < 2; ++e) c[e] = {-std::tan(fov[e].left) * f_px - 0.5, std::tan(fov[e].up) * f_px - 0.5};
    v.profile = HmdProfile::pinhole(width_px, height_px, f_px, c[0].x(), c[0].y(), refresh_hz);
    const double pitch = v.profile.viewport_width_m / width_px;
    v.profile.lens[1].centre_m = {(c[1].x() + 0.5) * pitch, (c[1].y() + 0.5) * pitch};
    v.profile.name = "openxr";
    v.profile.source = "the OpenXR runtime's views (xrLocateViews)";
    v.profile.eye_calibration = eye_rotation;
    for (int e = 0; e < 2; ++e) {
        const double cx = c[e].x() + 0.5, cy = c[e].y() + 0.5;  // from the image's left and top edges
        v.rendered[e] = {std::atan(-cx / f_px), std::atan((width_px - cx) / f_px), std::atan(cy / f_px),
                         std::atan(-(height_px - cy) / f_px)};
    }
    v.profile.validate("xr: views");
    return v;
}

const char* layer_mode_name(LayerMode m) { return m == LayerMode::Projection ? "projection" : "equirect"; }

LayerMode parse_layer_mode(const std::string& s) {
    if (s == "projection") return LayerMode::Projection;
    if (s == "equirect") return LayerMode::Equirect;
    throw Error("xr: layers", fmt::format("unknown layer mode '{}' (expected projection or equirect)", s));
}

void check_equirect(const EquirectGeometry& g) {
    const char* where = "xr: equirect layer";
    if (std::isnan(g.radius_m) || g.radius_m <= 0 || (std::isfinite(g.radius_m) && g.radius_m > 1e4))
        throw Error(where, fmt::format("radius {} m is not in (0, 10000] (or +inf)", g.radius_m));
    if (!valid_pose(g.pose)) throw Error(where, "pose is not finite or its orientation not a unit quaternion");
    if (!(g.central_horizontal_angle > 0 && g.central_horizontal_angle <= 2 * kPi + 1e-9))
        throw Error(where, fmt::format("central horizontal angle {} rad is not in (0, 2 pi]", g.central_horizontal_angle));
    if (!(g.upper_vertical_angle <= kPi / 2 + 1e-9 && g.lower_vertical_angle >= -kPi / 2 - 1e-9 &&
          g.lower_vertical_angle < g.upper_vertical_angle))
        throw Error(where, fmt::format("vertical angles {} .. {} rad are not within [-pi/2, pi/2], lower below upper",
                                       g.lower_vertical_angle, g.upper_vertical_angle));
}

void check_quad(const QuadGeometry& q) {
    const char* where = "xr: quad layer";
    if (!(std::isfinite(q.width_m) && std::isfinite(q.height_m) && q.width_m > 0 && q.height_m > 0 && q.width_m < 100 &&
          q.height_m < 100))
        throw Error(where, fmt::format("size {} x {} m is not positive and finite", q.width_m, q.height_m));
    if (!valid_pose(q.pose)) throw Error(where, "pose is not finite or its orientation not a unit quaternion");
}

}  // namespace panoview::xr
