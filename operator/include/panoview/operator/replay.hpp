#pragma once
// A recording fed through the operator again (docs/recording.md). Time is the
// recording's own: the display frames run at their recorded times (or at the HMD's
// refresh over the recording's span when it has none), frames enter when they arrived,
// so the output depends only on the recording and the chosen view — never on how fast
// this machine is. Paced to the recorded timing, or as fast as possible.
//
// With the recorded HMD poses and schedule (the defaults), each frame is spliced in the
// display frame that spliced it live: the replay reproduces the live run's pictures.
#include <functional>

#include "panoview/io/recording.hpp"
#include "panoview/operator/compositor.hpp"

namespace panoview::op {

/// Timed orientations as a pose source, interpolated between samples and held at the ends.
class SampledPose : public PoseSource {
public:
    SampledPose(std::string name, std::vector<io::TimedYpr> samples);
    std::string name() const override { return name_; }
    YprDeg sample(TimeNs now) override;

private:
    std::string name_;
    std::vector<io::TimedYpr> samples_;
};

/// The robot's own head as the view (recordings without HMD poses, e.g. imports): head
/// states if recorded, else the left frames' stamps.
SampledPose follow_head_pose(const io::Recording& rec);
/// The recorded HMD poses, exactly at their display times.
SampledPose recorded_hmd_pose(const io::Recording& rec);

struct ReplayOptions {
    bool realtime = true;        ///< sleep to the recorded timing; false: as fast as possible
    bool keep_schedule = true;   ///< splice in the recorded display frames (when known)
    bool keep_mode = true;       ///< the recorded mode per display frame (when known)
    renderer::ViewMode mode = renderer::ViewMode::Panoramic;
    std::uint32_t overlays = renderer::kOverlayFootprint;
    PoseSource* pose = nullptr;  ///< null: recorded HMD poses, else the robot's head
    double refresh_hz = 75;      ///< display rate for recordings without HMD poses
    double max_seconds = 0;      ///< stop after this much recorded time (0: all)
    /// After each display frame (recording pictures, progress).
    std::function<void(const DisplayFrame&)> on_frame;
};

struct ReplayResult {
    std::uint64_t display_frames = 0, frames_spliced = 0, frames_unreadable = 0;
    std::vector<std::string> problems;  ///< the recording's damage, and images that did not decode
};

ReplayResult replay(const io::Recording& rec, renderer::PanoramaRenderer& r, const ReplayOptions& o);

}  // namespace panoview::op
