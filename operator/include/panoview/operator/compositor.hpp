#pragma once
// The operator's display loop core (headless for now; the window, OpenHMD and overlays'
// text come with the rest of issue #5). One call per display refresh:
//   1. take the decoded frames the network delivered (never waits) and splice them,
//      oldest first, up to a per-frame budget (the rest wait for the next refresh);
//   2. stream the head command if due: the operator's pose through the same safety
//      guard as the robot's, built from the robot's own description;
//   3. sample the HMD pose as late as possible and render.
// It records, per display frame, what was shown and how old it was.
#include <deque>
#include <memory>
#include <optional>

#include "panoview/net/endpoints.hpp"
#include "panoview/operator/pose_source.hpp"
#include "panoview/renderer/panorama_renderer.hpp"
#include "panoview/robot/head.hpp"

namespace panoview::op {

struct CompositorConfig {
    renderer::ViewMode mode = renderer::ViewMode::Panoramic;
    std::uint32_t overlays = renderer::kOverlayFootprint;
    double command_hz = 30;
    int max_splices_per_frame = 4;  ///< upload/splice budget per refresh
    std::size_t max_pending = 16;   ///< frames waiting beyond this are dropped, oldest first
};

struct DisplayFrame {
    TimeNs display_ns = 0;       ///< when the pose was sampled (operator clock)
    YprDeg hmd;                  ///< pose rendered (after recentring)
    renderer::ViewMode mode{};
    int spliced = 0;
    TimeNs newest_capture_ns[2] = {-1, -1};  ///< per eye; -1 before any frame
    double frame_ms = 0;         ///< CPU time of the whole refresh
};

class Compositor {
public:
    /// `link` may be null (a renderer fed by push()).
    Compositor(renderer::PanoramaRenderer& r, net::OperatorEndpoint* link, PoseSource& pose, CompositorConfig cfg);

    DisplayFrame frame(TimeNs now);
    /// Frames from elsewhere (in-process robots, replays).
    void push(const StampedFrame& f);

    void set_mode(renderer::ViewMode m) { cfg_.mode = m; }
    void toggle_overlay(std::uint32_t bit) { cfg_.overlays ^= bit; }
    std::uint32_t overlays() const { return cfg_.overlays; }
    renderer::ViewMode mode() const { return cfg_.mode; }
    /// Recentre: the current heading (yaw) becomes straight ahead.
    void recentre();
    /// Ask the robot for its warm-up sweep; head commands pause until it reports the end.
    void request_warm_up();
    bool in_warm_up() const { return warm_up_pending_; }
    std::uint64_t dropped_frames() const { return dropped_; }
    std::uint64_t commands_sent() const { return commands_; }
    std::uint64_t rejected_frames() const { return rejected_; }

private:
    renderer::PanoramaRenderer& r_;
    net::OperatorEndpoint* link_;
    PoseSource& pose_;
    CompositorConfig cfg_;
    std::deque<StampedFrame> pending_;
    std::optional<robot::SafetyGuard> guard_;  ///< from the robot description, once known
    double yaw_offset_ = 0;
    bool warm_up_pending_ = false;
    std::uint64_t warm_ups_seen_ = 0;
    YprDeg last_raw_;
    TimeNs next_command_ = 0;
    std::uint64_t dropped_ = 0, commands_ = 0, rejected_ = 0;
    TimeNs newest_[2] = {-1, -1};
};

}  // namespace panoview::op
