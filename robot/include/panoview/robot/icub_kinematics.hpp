#pragma once
// The iCub head's forward kinematics to each eye camera: standard Denavit-Hartenberg
// links with the parameters published in the iCub software's kinematics library
// (robotology/icub-main, iKin, class iCubEye, types "left"/"right" = head v1, and
// "left_v2"/"right_v2"; documented on the iCub wiki as ICubForwardKinematics). The chain
// is torso (pitch, roll, yaw: the reverse of the torso part's joint order), neck pitch,
// roll, yaw, eyes tilt, and the eye's own pan (left: version + vergence/2, right: version
// - vergence/2). docs/icub.md.
#include <array>

#include "panoview/core/hmd_profile.hpp"
#include "panoview/core/orientation.hpp"

namespace panoview::robot {

enum class IcubHeadVersion { V1, V2 };

struct IcubEyePose {
    Mat3 R_root_eye;     ///< the camera frame (x right, y down, z out of the lens) in the root frame
    Vec3 t_root_eye_m;   ///< the camera centre in the root frame (x back, y right, z up)
};

/// The torso part's joints in degrees, in its own order (/ROBOT/torso/state:o): yaw, roll,
/// pitch. Zero: upright and facing forward.
using TorsoJoints = std::array<double, 3>;
/// Head joints in degrees: neck pitch, roll, yaw, eyes tilt, version, vergence.
IcubEyePose icub_eye_pose(const std::array<double, 6>& head_deg, Eye eye, IcubHeadVersion v = IcubHeadVersion::V2,
                          const TorsoJoints& torso_deg = {0, 0, 0});

/// The eye camera's orientation in panoview's convention (REP-103 yaw, pitch, roll of its
/// viewing direction, relative to the robot's root frame turned to face forward).
YprDeg icub_eye_ypr(const std::array<double, 6>& head_deg, Eye eye, IcubHeadVersion v = IcubHeadVersion::V2,
                    const TorsoJoints& torso_deg = {0, 0, 0});

/// The neck applies pitch first, then roll, then yaw (the chain's order), while
/// panoview's orientations are yaw-pitch-roll: the neck joints (pitch, roll, yaw, degrees)
/// that point the head at `ypr`, and back.
std::array<double, 3> icub_neck_joints_from_ypr(const YprDeg& ypr);
YprDeg icub_neck_ypr_from_joints(double pitch_deg, double roll_deg, double yaw_deg);

}  // namespace panoview::robot
