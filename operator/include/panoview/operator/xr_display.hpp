#pragma once
// The display loop driven by an OpenXR runtime (docs/openxr.md): xrWaitFrame paces it, the
// head pose located for each frame's predicted display time is the pose the compositor
// renders and commands, and each frame's picture goes to the runtime as
//   - projection layers: the stereo pass renders each eye's undistorted view (atlas,
//     overlays, status panel) at the located views' poses and fields, or
//   - equirect layers: each eye's atlas is an equirect2 layer for that eye only, at the
//     panorama sphere's radius, and the runtime re-projects it with its own newest pose
//     (the paper's method at the runtime's latency); only the atlas rectangles the splices
//     changed are copied into each swapchain image; the status panel is a quad layer.
// A runtime without equirect2 gets projection layers, and the log says so.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include "panoview/operator/compositor.hpp"
#include "panoview/operator/display_loop.hpp"
#include "panoview/operator/pose_source.hpp"
#include "panoview/xr/session.hpp"

namespace panoview::op {

/// The head as the runtime locates it for the frame being made: sampled as late as the
/// compositor samples any pose (after the splices), for that frame's predicted display
/// time. Without a frame, or where the runtime has no orientation, the last one holds.
class XrHeadPose : public PoseSource {
public:
    explicit XrHeadPose(xr::Session& session) : session_(session) {}
    std::string name() const override { return "OpenXR head"; }
    YprDeg sample(TimeNs now) override;
    /// The runtime predicted it for the display time already.
    bool predictable() const override { return false; }
    /// The head's position in the app's space (6-DoF runtimes), REP-103 axes, located with
    /// the orientation: the eyes move with it (docs/depth.md).
    Vec3 position(TimeNs) override;
    /// The frame whose display time sample() locates for.
    void for_frame(const xr::FrameTiming& t) { frame_ = t; }
    /// The pose sample() last located (OpenXR's axes) and when.
    const std::optional<xr::XrPoseData>& located() const { return located_; }
    TimeNs located_ns() const { return located_ns_; }

private:
    xr::Session& session_;
    std::optional<xr::FrameTiming> frame_;
    std::optional<xr::XrPoseData> located_;
    TimeNs located_ns_ = -1;
    YprDeg ypr_;
};

struct XrDisplayConfig {
    xr::LayerMode layers = xr::LayerMode::Projection;
    TimeNs duration_ns = 0;           ///< 0: until stopped or the runtime ends the session
    /// End once this many frames were submitted and this many eye frames spliced (each 0:
    /// not asked; both 0: no such end; the duration is then a deadline).
    std::uint64_t until_frames = 0;
    std::uint64_t until_spliced = 0;
    /// The status panel's quad (equirect mode): head-locked, this far ahead and below.
    double quad_distance_m = 1.0, quad_drop_m = 0.25, quad_width_m = 0.45;
    /// After each frame submitted (tests read the swapchain images back here).
    std::function<void(const struct XrFrameInfo&)> on_submitted;
};

struct XrFrameInfo {
    std::uint64_t index = 0;
    xr::FrameTiming timing;
    xr::LayerMode layers = xr::LayerMode::Projection;  ///< what this frame submitted
    std::optional<std::array<xr::View, 2>> views;
    YprDeg head;                  ///< the pose rendered and commanded
    Vec3 head_position_m = Vec3::Zero();  ///< the head's position the view was drawn from
    TimeNs pose_located_ns = -1;  ///< when the runtime was asked for it
    bool rendered = false;        ///< layers were submitted (shouldRender, views known)
};

struct XrSummary {
    std::uint64_t frames_waited = 0, frames_submitted = 0, frames_not_rendered = 0;
    std::uint64_t layers_refused = 0, validation_errors = 0;
    std::uint64_t atlas_texels_copied = 0;  ///< equirect mode: into swapchain images, all eyes
    std::vector<std::string> states;
    std::string end;  ///< why it ended
    bool lost = false;  ///< the session or the runtime was lost (not asked to end)
    xr::LayerMode layers = xr::LayerMode::Projection;
    /// Per frame: from locating the pose to its predicted display (the runtime's
    /// prediction horizon: the view is rendered for when it is seen), and from xrWaitFrame's
    /// return to xrEndFrame (the frame's own work), ms.
    std::vector<double> horizon_ms, frame_work_ms;
    std::string json() const;
};

class XrDisplay {
public:
    /// `display` runs the compositor each frame (its own pacing unused); `pose` is the
    /// compositor's pose source.
    XrDisplay(renderer::PanoramaRenderer& r, Compositor& comp, DisplayLoop& display, XrHeadPose& pose,
              xr::Session& session, XrDisplayConfig cfg);
    ~XrDisplay();
    /// Frames until `stop`, the duration, a count, or the runtime ends the session; then
    /// asks the runtime to end it and waits (a second at most) until it has.
    XrSummary run(std::stop_token stop);
    /// The status panel to show (DisplayLoopConfig::on_status feeds it).
    void set_status(const Image& panel);
    /// Recentre at the next frame (xr::Session::recentre; DisplayLoopConfig::on_recentre).
    void request_recentre();
    const xr::Swapchain* projection_swapchain() const;
    const xr::Swapchain* equirect_swapchain(Eye e) const;
    /// The status panel's quad layer image (equirect mode, once a panel was set).
    const xr::Swapchain* quad_swapchain() const;
    /// The views' layout last rendered (projection mode).
    const std::optional<xr::ViewLayout>& layout() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace panoview::op
