#pragma once
// The one orientation convention of panoview (docs/frames.md):
//   axes as ROS REP-103: x forward, y left, z up;
//   R_world_head = Rz(yaw) * Ry(-pitch) * Rx(roll);
//   yaw > 0 turns left, pitch > 0 looks up, roll about the forward axis.
// Degrees at every interface (YprDeg), radians and matrices inside.
#include <Eigen/Geometry>
#include <cmath>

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

}  // namespace panoview
