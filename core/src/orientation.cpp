#include "panoview/core/orientation.hpp"

#include <algorithm>

namespace panoview {

Mat3 rotation_from_ypr(const YprDeg& ypr) {
    using Eigen::AngleAxisd;
    const Mat3 Rz = AngleAxisd(deg_to_rad(ypr.yaw), Vec3::UnitZ()).toRotationMatrix();
    const Mat3 Ry = AngleAxisd(-deg_to_rad(ypr.pitch), Vec3::UnitY()).toRotationMatrix();
    const Mat3 Rx = AngleAxisd(deg_to_rad(ypr.roll), Vec3::UnitX()).toRotationMatrix();
    return Rz * Ry * Rx;
}

YprDeg ypr_from_rotation(const Mat3& R) {
    // R = Rz(y) Ry(-p) Rx(r); with q = -p the standard ZYX decomposition applies:
    // R(2,0) = -sin(q) = sin(p).
    const double sp = std::clamp(R(2, 0), -1.0, 1.0);
    const double pitch = std::asin(sp);
    double yaw, roll;
    if (std::abs(sp) < 1.0 - 1e-12) {
        yaw = std::atan2(R(1, 0), R(0, 0));
        roll = std::atan2(R(2, 1), R(2, 2));
    } else {
        yaw = std::atan2(-R(0, 1), R(1, 1));
        roll = 0.0;
    }
    return {rad_to_deg(yaw), rad_to_deg(pitch), rad_to_deg(roll)};
}

const Mat3& T_cv_rep() {
    static const Mat3 T = [] {
        Mat3 m;
        m << 0, -1, 0,  //
            0, 0, -1,   //
            1, 0, 0;
        return m;
    }();
    return T;
}

Vec3 direction_from_lon_lat(double lon, double lat) {
    const double c = std::cos(lat);
    return {c * std::cos(lon), c * std::sin(lon), std::sin(lat)};
}

Vec2 lon_lat_from_direction(const Vec3& d) {
    const double h = std::hypot(d.x(), d.y());
    return {std::atan2(d.y(), d.x()), std::atan2(d.z(), h)};
}

double rotation_angle_deg(const YprDeg& a, const YprDeg& b) {
    const Eigen::Quaterniond d(rotation_from_ypr(a).transpose() * rotation_from_ypr(b));
    // 2 atan2(|v|, |w|): accurate for small angles, where acos of the trace is not.
    return rad_to_deg(2.0 * std::atan2(d.vec().norm(), std::abs(d.w())));
}

double angle_between(const Vec3& a, const Vec3& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace panoview
