#pragma once
// A real camera rig without a simulator: any OpenCV VideoCapture source per eye (a V4L2
// camera "/dev/video0" or index "0", a video file, an image sequence "dir/%04d.png"), with
// the head orientation from a time-stamped CSV (time_ms,yaw_deg,pitch_deg,roll_deg,
// interpolated; times from the first frame) or fixed. Both eyes of one grab share a stamp.
// The rig has no head to move: commands are accepted and ignored.
#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>
#include <thread>
#include <optional>

#include "panoview/io/orientation_track.hpp"
#include "panoview/robot/source.hpp"

namespace panoview::robot {

struct VideoSourceConfig {
    std::string left, right;  ///< VideoCapture URIs; right empty + side_by_side: one stream split in halves
    bool side_by_side = false;
    std::filesystem::path orientation_csv;  ///< empty: `fixed`
    /// A live orientation source: a FIFO (or "-" for standard input) carrying lines
    /// "yaw_deg,pitch_deg,roll_deg", each taking effect when it arrives (e.g. from a
    /// pan-tilt unit or an IMU on the rig). Takes precedence over orientation_csv.
    std::string orientation_stream;
    YprDeg fixed;
    std::array<CameraModel, 2> cameras;
    double fps = 30;  ///< for files and image sequences: the recording's rate
    bool live = false;  ///< live cameras: stamp with the clock at grab, not the stream position
    bool loop = false;  ///< restart a file at its end
};

class VideoSource : public RobotSource {
public:
    VideoSource(const VideoSourceConfig& cfg, TimeNs start_ns);
    ~VideoSource() override;
    std::string name() const override;
    std::array<CameraModel, 2> cameras() const override { return cfg_.cameras; }
    HeadLimits limits() const override { return {}; }
    double frame_rate_hz() const override { return cfg_.fps; }
    double encoder_rate_hz() const override { return cfg_.fps; }
    bool command(const YprDeg&, TimeNs) override { return true; }
    void advance_to(TimeNs now, std::vector<StampedFrame>& frames, std::vector<EncoderSample>& states) override;
    bool finished() const { return finished_; }
    /// Orientation of the rig `t` ns after the first frame (from the CSV or fixed).
    YprDeg orientation_at(TimeNs t) const;
    /// Lines of the live stream refused so far (malformed or non-finite).
    std::uint64_t rejected_orientation_lines() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    VideoSourceConfig cfg_;
    TimeNs start_, next_;
    std::uint64_t sequence_ = 0;
    bool finished_ = false;
    io::OrientationTrack track_;
};

}  // namespace panoview::robot
