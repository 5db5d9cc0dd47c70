#include "panoview/operator/xr_display.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include <nlohmann/json.hpp>

#include "panoview/core/error.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/renderer/gl_interop.hpp"

namespace panoview::op {
namespace {

bool same_layout(const xr::ViewLayout& a, const xr::ViewLayout& b) {
    if (a.eye_width_px != b.eye_width_px || a.eye_height_px != b.eye_height_px) return false;
    for (int e = 0; e < 2; ++e) {
        if ((a.profile.lens[e].centre_m - b.profile.lens[e].centre_m).norm() > 1e-9) return false;
        if (rotation_angle_deg(a.profile.eye_calibration[e], b.profile.eye_calibration[e]) > 0.01) return false;
    }
    return std::abs(a.profile.eye_to_screen_m - b.profile.eye_to_screen_m) < 1e-12;
}

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5))];
}

}  // namespace

YprDeg XrHeadPose::sample(TimeNs) {
    if (!frame_) return ypr_;
    const auto p = session_.locate_head(*frame_);
    located_ns_ = monotonic_now_ns();
    located_ = p;
    if (p) ypr_ = xr::ypr_from_xr(p->orientation);
    return ypr_;
}

Vec3 XrHeadPose::position(TimeNs) {
    if (!located_) return Vec3::Zero();
    return xr::rep_from_xr() * located_->position_m;
}

std::string XrSummary::json() const {
    nlohmann::json j{{"layers", xr::layer_mode_name(layers)},
                     {"frames_waited", frames_waited},
                     {"frames_submitted", frames_submitted},
                     {"frames_not_rendered", frames_not_rendered},
                     {"layers_refused", layers_refused},
                     {"validation_errors", validation_errors},
                     {"atlas_texels_copied", atlas_texels_copied},
                     {"states", states},
                     {"end", end},
                     {"lost", lost},
                     {"horizon_ms", {{"p50", quantile(horizon_ms, 0.5)}, {"p95", quantile(horizon_ms, 0.95)}, {"n", horizon_ms.size()}}},
                     {"frame_work_ms", {{"p50", quantile(frame_work_ms, 0.5)}, {"p95", quantile(frame_work_ms, 0.95)}}}};
    return j.dump();
}

struct XrDisplay::Impl {
    renderer::PanoramaRenderer& r;
    Compositor& comp;
    DisplayLoop& display;
    XrHeadPose& pose;
    xr::Session& session;
    XrDisplayConfig cfg;
    xr::LayerMode layers;
    std::optional<xr::ViewLayout> layout;
    std::unique_ptr<xr::Swapchain> projection;
    std::array<std::unique_ptr<xr::Swapchain>, 2> equirect;
    /// Per eye, per swapchain image: the atlas rectangles it has not had yet.
    std::array<std::vector<std::vector<TexelRect>>, 2> pending;
    std::unique_ptr<gl::FlippedCopier> copier;
    std::unique_ptr<xr::Swapchain> quad;
    Image status;
    bool status_changed = false;
    bool recentre = false;
    std::uint64_t n = 0;

    Impl(renderer::PanoramaRenderer& r_, Compositor& c, DisplayLoop& d, XrHeadPose& p, xr::Session& s, XrDisplayConfig cf)
        : r(r_), comp(c), display(d), pose(p), session(s), cfg(std::move(cf)), layers(cfg.layers) {
        if (layers == xr::LayerMode::Equirect && !session.equirect()) {
            spdlog::warn("xr: the runtime lacks XR_KHR_composition_layer_equirect2: projection layers instead");
            layers = xr::LayerMode::Projection;
        }
    }

    void update_layout(const std::array<xr::View, 2>& views, const xr::XrPoseData& head) {
        // Each view's rotation relative to the head, in the head's REP-103 frame.
        std::array<YprDeg, 2> rot;
        const Mat3 C = xr::rep_from_xr();
        const Mat3 R_head = C * head.orientation.toRotationMatrix() * C.transpose();
        for (int e = 0; e < 2; ++e) {
            const Mat3 R_view = C * views[e].pose.orientation.normalized().toRotationMatrix() * C.transpose();
            rot[e] = ypr_from_rotation(R_head.transpose() * R_view);
        }
        xr::ViewLayout next = xr::layout_views({views[0].fov, views[1].fov}, session.recommended_eye_size().first,
                                               r.hmd().refresh_hz, rot);
        if (layout && same_layout(*layout, next)) return;
        spdlog::info("xr: views {} x {} per eye, fields L {:.1f}/{:.1f}/{:.1f}/{:.1f} deg (left/right/up/down)",
                     next.eye_width_px, next.eye_height_px, rad_to_deg(next.rendered[0].left), rad_to_deg(next.rendered[0].right),
                     rad_to_deg(next.rendered[0].up), rad_to_deg(next.rendered[0].down));
        r.set_hmd(next.profile);
        layout = std::move(next);
        if (!projection || projection->width() != 2 * layout->eye_width_px || projection->height() != layout->eye_height_px)
            projection = session.make_swapchain(2 * layout->eye_width_px, layout->eye_height_px);
    }

    std::uint64_t refresh_equirect() {
        const AtlasSize a = r.config().atlas;
        if (!copier) copier = std::make_unique<gl::FlippedCopier>();
        std::uint64_t texels = 0;
        for (int e = 0; e < 2; ++e) {
            if (!equirect[e]) {
                equirect[e] = session.make_swapchain(a.width, a.height);
                pending[e].assign(equirect[e]->image_count(), {TexelRect{0, 0, a.width, a.height}});
                r.take_atlas_changes(Eye(e));  // every image starts from the whole atlas
            }
            const std::vector<TexelRect> fresh = r.take_atlas_changes(Eye(e));
            for (auto& p : pending[e]) {
                p.insert(p.end(), fresh.begin(), fresh.end());
                // A union is cheaper to copy than many rectangles.
                if (p.size() > 32) p.assign(1, bounding_rect(p));
            }
            const auto [index, tex] = equirect[e]->acquire();
            const gl::Texture2D& atlas = renderer::GlAccess::atlas(r, Eye(e));
            for (const TexelRect& t : pending[e][index]) {
                copier->copy(atlas, tex, a.height, t.x0, t.y0, t.w, t.h);
                texels += std::uint64_t(t.area());
            }
            pending[e][index].clear();
            equirect[e]->release();
        }
        return texels;
    }

    bool refresh_quad() {
        if (status.pixels.empty()) return false;
        if (!status_changed) return bool(quad);
        if (!quad || quad->width() != status.width || quad->height() != status.height)
            quad = session.make_swapchain(status.width, status.height);
        const auto [index, tex] = quad->acquire();
        (void)index;
        gl::upload_texture_rgba8(tex, status);
        quad->release();
        status_changed = false;
        return true;
    }
};

XrDisplay::XrDisplay(renderer::PanoramaRenderer& r, Compositor& comp, DisplayLoop& display, XrHeadPose& pose,
                     xr::Session& session, XrDisplayConfig cfg)
    : impl_(std::make_unique<Impl>(r, comp, display, pose, session, std::move(cfg))) {}
XrDisplay::~XrDisplay() = default;

void XrDisplay::request_recentre() { impl_->recentre = true; }

void XrDisplay::set_status(const Image& panel) {
    impl_->status = panel;
    impl_->status_changed = true;
}
const xr::Swapchain* XrDisplay::projection_swapchain() const { return impl_->projection.get(); }
const xr::Swapchain* XrDisplay::equirect_swapchain(Eye e) const { return impl_->equirect[int(e)].get(); }
const std::optional<xr::ViewLayout>& XrDisplay::layout() const { return impl_->layout; }
const xr::Swapchain* XrDisplay::quad_swapchain() const { return impl_->quad.get(); }

XrSummary XrDisplay::run(std::stop_token stop) {
    Impl& m = *impl_;
    XrSummary s;
    s.layers = m.layers;
    const TimeNs start = monotonic_now_ns();
    TimeNs exit_asked = -1;
    spdlog::info("xr: {} layers", xr::layer_mode_name(m.layers));
    while (!m.session.done()) {
        m.session.poll_events();
        if (m.session.done()) break;
        const TimeNs now = monotonic_now_ns();
        // Counts end the run once each one asked for is reached.
        const bool counted = (m.cfg.until_frames > 0 || m.cfg.until_spliced > 0) &&
                             s.frames_submitted >= m.cfg.until_frames && m.r.stats().frames_spliced >= m.cfg.until_spliced;
        const bool enough = stop.stop_requested() || (m.cfg.duration_ns > 0 && now - start >= m.cfg.duration_ns) || counted;
        if (enough && exit_asked < 0) {
            exit_asked = now;
            m.session.request_exit();
            continue;
        }
        // A runtime that never answers the request does not hold the program.
        if (exit_asked >= 0 && now - exit_asked > 2'000'000'000) {
            s.end = "the runtime did not end the session within 2 s of the request";
            break;
        }
        if (!m.session.running()) {
            // Not begun yet (IDLE, waiting for READY) or stopped: the network's frames
            // wait in the compositor's queues meanwhile.
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
            if (exit_asked < 0 && m.cfg.duration_ns <= 0 && now - start > 30'000'000'000 && s.frames_waited == 0)
                throw Error("xr", "the runtime never made the session ready (30 s)");
            continue;
        }
        auto frame = [&] {  // one frame; a lost session throws out of any call in it
            const xr::FrameTiming t = m.session.begin_frame();
            ++s.frames_waited;
            // The runtime's period is the refresh: the splice time box follows it (the null
            // compositor's 20 Hz leaves three times the time of a provisional 60 Hz).
            if (t.period_ns > 0) {
                const double hz = 1e9 / double(t.period_ns);
                if (std::abs(hz - m.comp.refresh_hz()) > 0.01 * hz) {
                    spdlog::info("xr: the runtime displays at {:.1f} Hz", hz);
                    m.comp.set_refresh_hz(hz);
                }
            }
            if (m.recentre) {
                m.session.recentre(t);
                m.recentre = false;
            }
            XrFrameInfo info;
            info.index = m.n;
            info.timing = t;
            info.layers = m.layers;
            m.pose.for_frame(t);
            // The views and the head together, for the views' place relative to the head; the
            // head is located again, later, when the compositor samples it.
            info.views = m.session.locate_views(t);
            const auto head_at_views = m.session.locate_head(t);
            xr::FrameLayers layers;
            bool render = t.should_render && info.views && head_at_views;
            if (render && m.layers == xr::LayerMode::Projection) m.update_layout(*info.views, *head_at_views);
            // The compositor's frame: splices, the pose (located now, for the display time),
            // the head command, and in projection mode the view rendered into the output. Its
            // latency records take the predicted display time as the photon time.
            m.comp.expect_photon_at(t.predicted_display_ns);
            m.display.step(monotonic_now_ns());
            info.head_position_m = m.comp.last_frame().head_position_m;
            const auto& head = m.pose.located();
            info.pose_located_ns = m.pose.located_ns();
            info.head = head ? xr::ypr_from_xr(head->orientation) : YprDeg{};
            render = render && head;
            if (render) {
                if (m.layers == xr::LayerMode::Projection) {
                    const auto [index, tex] = m.projection->acquire();
                    (void)index;
                    const gl::Texture2D& out = renderer::GlAccess::output(m.r);
                    gl::copy_texture_region(out, tex, 0, 0, out.width(), out.height(), 0, 0);
                    m.projection->release();
                    xr::FrameLayers::Projection p;
                    p.image = m.projection.get();
                    // Each view where the rendered head puts it: the views' place relative to
                    // the head, from the runtime, after the head the picture was rendered for.
                    const Eigen::Quaterniond q_rel = head->orientation * head_at_views->orientation.conjugate();
                    for (int e = 0; e < 2; ++e) {
                        const xr::XrPoseData& v = (*info.views)[e].pose;
                        p.pose[e].orientation = (q_rel * v.orientation).normalized();
                        p.pose[e].position_m = head->position_m + q_rel * (v.position_m - head_at_views->position_m);
                        p.fov[e] = m.layout->rendered[e];
                    }
                    p.eye_width_px = m.layout->eye_width_px;
                    p.eye_height_px = m.layout->eye_height_px;
                    layers.projection = p;
                } else {
                    s.atlas_texels_copied += m.refresh_equirect();
                    xr::FrameLayers::Equirect e;
                    e.image = {m.equirect[0].get(), m.equirect[1].get()};
                    e.geometry.pose.position_m = head->position_m;
                    const double radius = m.r.config().sphere_radius_m;
                    e.geometry.radius_m = radius > 0 ? radius : INFINITY;
                    layers.equirect = e;
                    if (m.refresh_quad()) {
                        xr::FrameLayers::Quad q;
                        q.image = m.quad.get();
                        q.geometry.width_m = m.cfg.quad_width_m;
                        q.geometry.height_m = m.cfg.quad_width_m * double(m.quad->height()) / double(m.quad->width());
                        q.geometry.pose.position_m = {0, -m.cfg.quad_drop_m, -m.cfg.quad_distance_m};
                        layers.quad = q;
                    }
                }
                s.horizon_ms.push_back(double(t.predicted_display_ns - info.pose_located_ns) * 1e-6);
            } else {
                ++s.frames_not_rendered;
            }
            m.session.end_frame(t, layers);
            // The OpenXR stages, beside the compositor's own in the latency log.
            const TimeNs ended = monotonic_now_ns();
            auto& log = m.comp.latency();
            log.stage("xr wait->display", t.waited_ns, t.predicted_display_ns);
            if (render) log.stage("xr pose->display", info.pose_located_ns, t.predicted_display_ns);
            log.stage("xr wait->end frame", t.waited_ns, ended);
            log.stage("xr end frame->display", ended, t.predicted_display_ns);
            info.rendered = render;
            s.frame_work_ms.push_back(double(monotonic_now_ns() - t.waited_ns) * 1e-6);
            ++s.frames_submitted;
            ++m.n;
            if (m.cfg.on_submitted) m.cfg.on_submitted(info);
        };
        try {
            frame();
        } catch (const Error& e) {
            // A lost session fails the call it was lost in: the run ends, with the reason.
            if (!m.session.done()) throw;
            spdlog::warn("xr: {}", e.what());
            break;
        }
    }
    if (s.end.empty()) s.end = m.session.done() ? m.session.done_reason() : "stopped";
    s.lost = m.session.lost();
    m.comp.finish();
    for (auto st : m.session.history()) s.states.push_back(xr::session_state_name(st));
    s.layers_refused = m.session.layers_refused();
    s.validation_errors = m.session.validation_errors();
    spdlog::info("xr: {} frames submitted ({} not rendered), {} layers refused, {} validation errors; {}", s.frames_submitted,
                 s.frames_not_rendered, s.layers_refused, s.validation_errors, s.end);
    return s;
}

}  // namespace panoview::op
