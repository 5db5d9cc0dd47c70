#pragma once
// The operator's display loop: at the display's refresh, handle the window's keys, refresh
// the status panel, run one Compositor frame, present (into the window, or headless), copy
// pictures back for the recorder and in-process viewers without waiting, and keep the pace
// (a late refresh starts again from now rather than bursting to catch up). The same loop
// for a window on an HMD's monitor, a desk window and headless runs; step() is one refresh,
// for a frame loop paced by someone else.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <stop_token>
#include <string>

#include "panoview/core/image.hpp"
#include "panoview/gl/window.hpp"
#include "panoview/net/endpoints.hpp"
#include "panoview/operator/compositor.hpp"
#include "panoview/operator/pose_source.hpp"

namespace panoview::op {

struct DisplayLoopConfig {
    double refresh_hz = 75;
    TimeNs duration_ns = 0;  ///< 0: until stopped (or the window closes, or Esc)
    /// End once this many eye frames were spliced (0: no such end; the duration is then a
    /// deadline): runs that must see a given amount of content, on any machine.
    std::uint64_t until_spliced = 0;
    bool status = true;      ///< the status panel (S toggles)
    /// Every Nth refresh to the recorder (0: none): PNGs in png_dir, or an MJPG video.
    int record_every = 0;
    std::filesystem::path png_dir;
    std::filesystem::path video;
    int panel_width_px = 0, panel_height_px = 0;  ///< the recorder's picture size
    /// In-process users (the evaluation): every DisplayFrame, on the display thread.
    std::function<void(const DisplayFrame&)> on_frame;
    /// In-process users: every view_every-th picture (RGBA, top row first) with its
    /// refresh index, copied back without stalling the loop; called on the display thread
    /// a refresh or two later, so keep it brief.
    std::function<void(std::uint64_t, const Image&)> on_view;
    int view_every = 1;
    /// Every new status panel (RGBA, straight alpha, top row first; empty when switched
    /// off), besides its drawing by the renderer: an OpenXR quad layer shows it.
    std::function<void(const Image&)> on_status;
    /// The window only mirrors the output (an OpenXR runtime shows the picture): the
    /// renderer always draws into its output texture, never straight into the window.
    bool window_mirrors = false;
    /// R recentres through this instead of the compositor (an OpenXR runtime recentres
    /// with a reference space, so that its layers agree).
    std::function<void()> on_recentre;
};

struct DisplaySummary {
    std::uint64_t frames = 0;  ///< refreshes run
    std::uint64_t missed = 0;  ///< refreshes the loop was too late for
    double seconds = 0;
    std::uint64_t recording_skipped = 0;  ///< pictures not copied back (every slot busy)
    std::uint64_t recording_dropped = 0;  ///< pictures the recorder's writer was behind for
};

class DisplayLoop {
public:
    /// `link` feeds the status panel (may be null); `window` and `desk` may be null
    /// (headless; no mouse-and-keyboard pose).
    DisplayLoop(renderer::PanoramaRenderer& r, Compositor& comp, const net::OperatorEndpoint* link, gl::Window* window,
                DeskPose* desk, DisplayLoopConfig cfg);
    ~DisplayLoop();
    /// One refresh; `now` is its start (it paces the status panel). The compositor samples
    /// the pose from the clock itself, as late as it can. False once the window closed or
    /// Esc was pressed.
    bool step(TimeNs now);
    /// Refreshes at the display's rate until `stop`, the duration, or step() says so; then
    /// finishes (the GPU's last records, queued pictures written).
    DisplaySummary run(std::stop_token stop);
    /// The run's figures and the latency summary as JSON (summary.json's display part).
    std::string summary_json(const DisplaySummary& s, const std::string& hmd_name, const std::string& mode) const;
    /// The one-line summary and the latency table, logged.
    void log_summary(const DisplaySummary& s) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace panoview::op
