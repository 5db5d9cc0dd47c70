#pragma once
// The one orientation convention of panoview (docs/frames.md):
//   axes as ROS REP-103: x forward, y left, z up;
//   R_world_head = Rz(yaw) * Ry(-pitch) * Rx(roll);
//   yaw > 0 turns left, pitch > 0 looks up, roll about the forward axis.
// Degrees at every interface (YprDeg), radians and matrices inside.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace panoview {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double deg_to_rad(double d) { return d * kPi / 180.0; }
constexpr double rad_to_deg(double r) { return r * 180.0 / kPi; }

/// Orientation as it crosses interfaces: files, wire, command line.
struct YprDeg {
    double yaw = 0.0;
    double pitch = 0.0;
    double roll = 0.0;

    bool is_finite() const {
        return std::isfinite(yaw) && std::isfinite(pitch) && std::isfinite(roll);
    }
    /// Axis i of a per-axis vector (limits, velocities): 0 yaw, 1 pitch, 2 roll.
    double& axis(int i) { return i == 0 ? yaw : i == 1 ? pitch : roll; }
    double axis(int i) const { return i == 0 ? yaw : i == 1 ? pitch : roll; }
};

/// R_world_head for a head (or HMD, or eye) orientation.
Mat3 rotation_from_ypr(const YprDeg& ypr);

/// Inverse of rotation_from_ypr for |pitch| < 90 deg (the gimbal-lock case returns roll = 0).
YprDeg ypr_from_rotation(const Mat3& R_world_head);

/// REP-103 frame (x fwd, y left, z up) -> OpenCV camera frame (x right, y down, z fwd).
/// p_cv = kT_cv_rep * p_rep.
const Mat3& T_cv_rep();

/// Unit direction for a longitude (azimuth, > 0 to the left) and latitude (> 0 up), radians.
Vec3 direction_from_lon_lat(double lon_rad, double lat_rad);

/// Longitude in (-pi, pi] and latitude in [-pi/2, pi/2] of a (not necessarily unit) direction.
Vec2 lon_lat_from_direction(const Vec3& d);

/// Angle between two directions in radians (robust near 0 and pi).
double angle_between(const Vec3& a, const Vec3& b);

/// The angle of the rotation between two orientations, in degrees (robust near 0).
double rotation_angle_deg(const YprDeg& a, const YprDeg& b);

/// Component-wise linear interpolation (for samples close in time; no wrap handling).
inline YprDeg lerp(const YprDeg& a, const YprDeg& b, double f) {
    return {a.yaw + f * (b.yaw - a.yaw), a.pitch + f * (b.pitch - a.pitch), a.roll + f * (b.roll - a.roll)};
}

/// The orientation at time t from time-ordered samples [first, last): linear between
/// neighbours, held at the ends. time_of / ypr_of read a sample's time and orientation.
template <typename It, typename TimeOf, typename YprOf>
YprDeg interpolate_at(It first, It last, std::int64_t t, TimeOf time_of, YprOf ypr_of) {
    if (first == last) return {};
    if (t <= time_of(*first)) return ypr_of(*first);
    const It b = std::lower_bound(first, last, t, [&](const auto& s, std::int64_t x) { return time_of(s) < x; });
    if (b == last) return ypr_of(*(last - 1));
    It a = b - 1;
    return lerp(ypr_of(*a), ypr_of(*b), double(t - time_of(*a)) / double(time_of(*b) - time_of(*a)));
}

}  // namespace panoview
