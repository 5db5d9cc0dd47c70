#include "panoview/robot/icub_kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace panoview::robot {

namespace {

struct Dh {
    double a, d, alpha, offset;  ///< metres, metres, radians, radians
};

constexpr double kPi = 3.14159265358979323846;
constexpr double h = kPi / 2;

// Torso pitch/roll/yaw, neck pitch/roll/yaw, eyes tilt, eye pan (the published values).
std::array<Dh, 8> links(Eye eye, IcubHeadVersion v) {
    const double pan_d = eye == Eye::Left ? -0.034 : 0.034;
    if (v == IcubHeadVersion::V1)
        return {{{0.032, 0.0, h, 0.0},
                 {0.0, -0.0055, h, -h},
                 {0.00231, -0.1933, -h, -h},
                 {0.033, 0.0, h, h},
                 {0.0, 0.001, -h, -h},
                 {-0.054, 0.0825, -h, h},
                 {0.0, pan_d, -h, 0.0},
                 {0.0, 0.0, h, -h}}};
    return {{{0.032, 0.0, h, 0.0},
             {0.0, -0.0055, h, -h},
             {0.0, -0.2233, -h, -h},
             {0.0095, 0.0, h, h},
             {0.0, 0.0, -h, -h},
             {-0.0509, 0.08205, -h, h},
             {0.0, pan_d, -h, 0.0},
             {0.0, 0.0, h, -h}}};
}

Eigen::Matrix4d dh(const Dh& l, double theta) {
    const double c = std::cos(theta + l.offset), s = std::sin(theta + l.offset);
    const double ca = std::cos(l.alpha), sa = std::sin(l.alpha);
    Eigen::Matrix4d T;
    T << c, -s * ca, s * sa, l.a * c,  //
        s, c * ca, -c * sa, l.a * s,   //
        0, sa, ca, l.d,                //
        0, 0, 0, 1;
    return T;
}

}  // namespace

IcubEyePose icub_eye_pose(const std::array<double, 6>& q_deg, Eye eye, IcubHeadVersion v, const TorsoJoints& torso) {
    const double d2r = kPi / 180;
    const double pan = eye == Eye::Left ? q_deg[4] + q_deg[5] / 2 : q_deg[4] - q_deg[5] / 2;
    // The chain's torso links run pitch, roll, yaw; the torso part reports yaw, roll, pitch.
    const std::array<double, 8> theta{torso[2] * d2r, torso[1] * d2r, torso[0] * d2r, q_deg[0] * d2r, q_deg[1] * d2r, q_deg[2] * d2r, q_deg[3] * d2r, pan * d2r};
    // The base transform of the published chain (the torso's first frame in the root frame).
    Eigen::Matrix4d T = Eigen::Matrix4d::Zero();
    T(0, 1) = -1;
    T(1, 2) = -1;
    T(2, 0) = 1;
    T(3, 3) = 1;
    const auto L = links(eye, v);
    for (std::size_t i = 0; i < L.size(); ++i) T = T * dh(L[i], theta[i]);
    return {T.block<3, 3>(0, 0), T.block<3, 1>(0, 3)};
}

YprDeg icub_eye_ypr(const std::array<double, 6>& q, Eye eye, IcubHeadVersion v, const TorsoJoints& torso) {
    const IcubEyePose p = icub_eye_pose(q, eye, v, torso);
    // Root (x back, y right, z up) to panoview's head frame (x forward, y left, z up), and
    // the camera frame's axes (x right, y down, z forward) to the eye's own forward/left/up.
    Mat3 R_rep_root;
    R_rep_root << -1, 0, 0, 0, -1, 0, 0, 0, 1;
    Mat3 R_cam_eye;  // columns: the eye's forward, left, up in camera coordinates
    R_cam_eye << 0, -1, 0, 0, 0, -1, 1, 0, 0;
    return ypr_from_rotation(R_rep_root * p.R_root_eye * R_cam_eye);
}

namespace {
Mat3 Rx(double a) { return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix(); }
Mat3 Ry(double a) { return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(); }
Mat3 Rz(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }
}  // namespace

// In panoview's head frame the neck is Ry(-pitch) Rx(roll) Rz(yaw) (pitch up positive,
// as the published chain gives; checked against it in the tests).
YprDeg icub_neck_ypr_from_joints(double p, double r, double y) {
    const double d2r = kPi / 180;
    return ypr_from_rotation(Ry(-p * d2r) * Rx(r * d2r) * Rz(y * d2r));
}

std::array<double, 3> icub_neck_joints_from_ypr(const YprDeg& ypr) {
    const Mat3 M = rotation_from_ypr(ypr);
    const double r2d = 180 / kPi;
    const double b = std::asin(std::clamp(-M(1, 2), -1.0, 1.0));
    const double a = std::atan2(M(0, 2), M(2, 2));
    const double c = std::atan2(M(1, 0), M(1, 1));
    return {-a * r2d, b * r2d, c * r2d};
}

}  // namespace panoview::robot
