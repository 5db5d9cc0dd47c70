#pragma once
// Bringing what robots already record into panoview recordings (docs/recording.md):
// yarpdatadumper dumps of the two eye cameras and the head state, and plain videos with
// a CSV of timed orientations. Each image gets the head orientation at its time stamp,
// interpolated between encoder samples; the report says how many matched and how far the
// stamps were apart. Damage in the inputs is reported and skipped, never fatal.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "panoview/core/camera_model.hpp"
#include "panoview/core/clock.hpp"
#include "panoview/core/hmd_profile.hpp"
#include "panoview/robot/icub_kinematics.hpp"
#include "panoview/robot/video_source.hpp"

namespace panoview::robot {

/// Which entries of the iCub head's state vector are which joint (degrees). The stock
/// head: 0 neck pitch, 1 neck roll, 2 neck yaw, 3 eyes tilt, 4 eyes version, 5 vergence.
struct IcubJointMap {
    int neck_pitch = 0, neck_roll = 1, neck_yaw = 2;
    int eyes_tilt = 3, eyes_version = 4, eyes_vergence = 5;  ///< -1: not present (held at 0)
    double pitch_sign = 1, roll_sign = 1, yaw_sign = 1;      ///< to panoview's convention
    IcubHeadVersion head = IcubHeadVersion::V2;              ///< which published kinematics
    int joints_needed() const;
};

/// Neck orientation from a head-state vector (throws panoview::Error when it is short).
YprDeg icub_neck_orientation(const std::vector<double>& joints_deg, const IcubJointMap& m = {});
/// One eye camera's orientation through the iCub's published head kinematics
/// (icub_kinematics.hpp): neck, eyes' tilt, and that eye's pan (version +/- half the
/// vergence). The eye centre's small shift with the joints is left to the camera model's
/// fixed extrinsics (docs/icub.md). `torso_deg`: the torso's joints (its own order: yaw,
/// roll, pitch), which move the whole head; zero where the torso is still.
YprDeg icub_eye_orientation(const std::vector<double>& joints_deg, Eye eye, const IcubJointMap& m = {},
                            const TorsoJoints& torso_deg = {0, 0, 0});

struct ImportReport {
    std::array<std::uint64_t, 2> images{0, 0}, matched{0, 0};
    double mean_gap_ms = 0, max_gap_ms = 0;  ///< image stamp to the nearest head sample
    std::uint64_t head_samples = 0;
    std::vector<std::string> problems;
    std::string summary() const;
};

struct YarpImportOptions {
    std::filesystem::path left, right, head;  ///< dumper directories (right may be empty)
    std::filesystem::path out;
    std::array<CameraModel, 2> cameras;       ///< scaled to the images' size when it differs
    TimeNs stamp_offset_ns = 0;               ///< added to image stamps (camera vs encoder clocks)
    TimeNs max_gap_ns = 200'000'000;          ///< images farther from any head sample are skipped
    IcubJointMap joints;
};
ImportReport import_yarp_dump(const YarpImportOptions& o);

struct VideoImportOptions {
    VideoSourceConfig video;  ///< files (not live), with an orientation CSV
    std::filesystem::path out;  ///< frames are written losslessly (PNG)
};
ImportReport import_video(const VideoImportOptions& o);

}  // namespace panoview::robot
