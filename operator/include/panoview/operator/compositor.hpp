#pragma once
// The operator's display loop core, the same for a window and headless. Per refresh:
//   1. take the decoded frames the network delivered (never waits) and splice them,
//      newest first, alternating eyes, within a time box (older ones wait, and the
//      oldest are dropped when too many wait: fresh content beats complete history);
//   2. sample the HMD pose as late as possible; stream the head command if due (the
//      operator's pose, with its sample time, through the same safety guard as the
//      robot's, built from the robot's own description);
//   3. render, for the pose predicted at the photon time where prediction is on (the
//      robot is still commanded with the pose as sampled); presented() after the
//      picture went out marks the present.
// Every stage's time goes to the LatencyLog once the GPU got there (GPU timestamps,
// never a wait in the loop).
#include <deque>
#include <functional>
#include <memory>
#include <optional>

#include "panoview/core/orientation_predictor.hpp"
#include "panoview/io/recording.hpp"
#include "panoview/net/endpoints.hpp"
#include "panoview/operator/latency.hpp"
#include "panoview/operator/pose_source.hpp"
#include "panoview/renderer/panorama_renderer.hpp"
#include "panoview/core/safety_guard.hpp"

namespace panoview::op {

struct CompositorConfig {
    renderer::ViewMode mode = renderer::ViewMode::Panoramic;
    std::uint32_t overlays = renderer::kOverlayFootprint;
    double command_hz = 30;
    double refresh_hz = 75;
    /// Time box for uploads and splices per refresh (CPU time; at least one splice runs
    /// when any waits). Negative: a third of the refresh period.
    double splice_budget_ms = -1;
    int max_splices_per_frame = 16;  ///< hard cap (a GPU's splices cost the CPU little)
    std::size_t max_pending = 8;     ///< per eye; beyond it the oldest are dropped
    TimeNs max_pending_age_ns = 2'000'000'000;  ///< older waiting frames are dropped too
    /// Sample the pose at frame()'s time plus the splices' duration (as late as possible,
    /// for a live run); false: exactly at frame()'s time (replays in virtual time, tests),
    /// whose presents are then not on the poses' clock, so no view error at photon is taken.
    bool sample_pose_late = true;
    /// Render the view for when its picture reaches the eyes (docs/latency.md,
    /// "Prediction"): the HMD orientation extrapolated this many ms past its sample.
    /// Negative: by the measured sample-to-present time (the recent median of
    /// "motion-to-photon"; one refresh before any) plus `scanout_ms`; 0: the pose as
    /// sampled (replays, the evaluation's runs after the paper, tests). At most
    /// `predictor.max_horizon_ns`.
    double predict_ms = 0;
    /// From the present to when the picture is seen: a panel lights row by row after the
    /// swap, so an HMD's window sees its middle half a refresh later; headless, 0. Added
    /// to the measured horizon (auto), and where the view error at photon is taken.
    double scanout_ms = 0;
    PredictorConfig predictor;
    /// Render the view each frame (false where an OpenXR runtime re-projects the atlases
    /// itself: the equirect layer mode); splices, poses and commands go on either way.
    bool render_view = true;
};

struct DisplayFrame {
    std::uint64_t index = 0;
    TimeNs display_ns = 0;       ///< when the pose was sampled (operator clock)
    YprDeg hmd;                  ///< pose rendered (after recentring; predicted where prediction is on)
    YprDeg sampled;              ///< pose as sampled (after recentring): what the robot is commanded
    Vec3 head_position_m = Vec3::Zero();  ///< the head's position the view was drawn from (6-DoF; after recentring)
    double predicted_ms = 0;     ///< how far past display_ns `hmd` was predicted
    renderer::ViewMode mode{};
    int spliced = 0;
    std::size_t waiting = 0;     ///< frames left for later refreshes
    bool warm_up = false;        ///< the robot's warm-up sweep had control
    TimeNs newest_capture_ns[2] = {-1, -1};  ///< per eye; -1 before any frame
    FrameStamp newest_stamp[2];              ///< per eye: what direct mode shows
    double frame_ms = 0;         ///< CPU time of the whole refresh
};

class Compositor {
public:
    /// `link` may be null (a renderer fed by push()). The CSV streams (eye_frames.csv,
    /// frames.csv; may be null) receive one line per completed record.
    Compositor(renderer::PanoramaRenderer& r, net::OperatorEndpoint* link, PoseSource& pose, CompositorConfig cfg,
               std::ostream* eye_csv = nullptr, std::ostream* display_csv = nullptr);

    DisplayFrame frame(TimeNs now);
    /// What the last frame() returned (a frame loop someone else paces reads it).
    const DisplayFrame& last_frame() const { return last_; }
    /// The picture of the last frame() went out (after the window's swap; headless right
    /// after frame()). Without it, a frame's present is its render.
    void presented();
    /// End of the run: waits for the GPU once and completes every record it can.
    void finish();
    const LatencyLog& latency() const { return log_; }
    LatencyLog& latency() { return log_; }
    /// Record the run (docs/recording.md): every frame as received with the display frame
    /// that spliced it, head states, poses, commands, clock estimates. Null stops it.
    void set_recorder(io::RecordingWriter* w) { rec_ = w; }
    /// Told every frame spliced (evaluation: which frame covers which direction).
    void set_on_spliced(std::function<void(const FrameStamp&)> f) { on_spliced_ = std::move(f); }
    /// Frames from elsewhere (in-process robots, replays).
    void push(const StampedFrame& f);

    void set_mode(renderer::ViewMode m) { cfg_.mode = m; }
    void toggle_overlay(std::uint32_t bit) { cfg_.overlays ^= bit; }
    std::uint32_t overlays() const { return cfg_.overlays; }
    renderer::ViewMode mode() const { return cfg_.mode; }
    /// The next frame()'s picture is seen at this time (an OpenXR runtime's predicted
    /// display time): its latency records take it as the photon time rather than the
    /// GPU's present.
    void expect_photon_at(TimeNs t) { next_photon_ns_ = t; }
    /// The display's refresh as its pacer measures it (an OpenXR runtime's frame period):
    /// the splice time box follows it unless one was configured. Out-of-range values are
    /// ignored.
    void set_refresh_hz(double hz);
    double refresh_hz() const { return cfg_.refresh_hz; }
    /// Recentre: the current heading (yaw) becomes straight ahead.
    void recentre();
    /// Ask the robot for its warm-up sweep; head commands pause until it reports the end.
    void request_warm_up();
    bool in_warm_up() const { return warm_up_pending_; }
    std::uint64_t dropped_frames() const { return dropped_; }
    std::uint64_t commands_sent() const { return commands_; }
    std::uint64_t rejected_frames() const { return rejected_; }

private:
    DisplayFrame last_;
    renderer::PanoramaRenderer& r_;
    net::OperatorEndpoint* link_;
    PoseSource& pose_;
    CompositorConfig cfg_;
    struct InflightEye {
        EyeFrameLatency rec;
        std::uint64_t spliced_mark = 0;
    };
    struct Inflight {
        DisplayLatency rec;
        YprDeg rendered_raw;  ///< the view rendered, before recentring (for the photon error)
        std::uint64_t render_mark = 0, present_mark = 0;
        TimeNs photon_ns = -1;  ///< given by expect_photon_at; -1: the present
        std::vector<InflightEye> eyes;
    };
    void resolve();
    double prediction_ms() const;
    int splice_pending(std::vector<InflightEye>& spliced);

    void retire(const StampedFrame& f, std::int64_t display_index) {
        if (rec_) rec_->frame(f, display_index);
    }
    io::RecordingWriter* rec_ = nullptr;
    std::function<void(const FrameStamp&)> on_spliced_;
    FrameStamp newest_stamp_[2];
    TimeNs next_clock_record_ = 0;
    std::array<std::deque<StampedFrame>, 2> pending_;
    std::deque<Inflight> inflight_;
    std::vector<InflightEye> spliced_now_;
    LatencyLog log_;
    std::uint64_t index_ = 0;
    int first_eye_ = 0;
    double splice_cost_ms_ = 0;  ///< running estimate for the time box
    bool budget_follows_refresh_ = true;
    TimeNs next_photon_ns_ = -1;
    std::optional<SafetyGuard> guard_;  ///< from the robot description, once known
    double yaw_offset_ = 0;
    bool warm_up_pending_ = false;
    std::uint64_t warm_ups_seen_ = 0;
    YprDeg last_raw_;
    OrientationPredictor predictor_;
    TimeNs next_command_ = 0;
    std::uint64_t dropped_ = 0, commands_ = 0, rejected_ = 0;
    TimeNs newest_[2] = {-1, -1};
};

}  // namespace panoview::op
