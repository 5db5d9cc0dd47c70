#include "panoview/operator/display_loop.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <thread>

#include "panoview/operator/status_text.hpp"
#include "panoview/renderer/gl_interop.hpp"
#include "panoview/operator/view_recorder.hpp"

namespace panoview::op {

namespace {
constexpr int kKeyEscape = 256;  // GLFW_KEY_ESCAPE
}

struct DisplayLoop::Impl {
    renderer::PanoramaRenderer& r;
    Compositor& comp;
    const net::OperatorEndpoint* link;
    gl::Window* window;
    DeskPose* desk;
    DisplayLoopConfig cfg;
    std::unique_ptr<ViewRecorder> recorder;
    bool status = true;
    std::uint64_t n = 0, recording_skipped = 0;
    TimeNs next_status = 0, rate_t0 = -1;
    std::uint64_t rate_n0 = 0;

    Impl(renderer::PanoramaRenderer& r_, Compositor& c, const net::OperatorEndpoint* l, gl::Window* w, DeskPose* d,
         DisplayLoopConfig cf)
        : r(r_), comp(c), link(l), window(w), desk(d), cfg(std::move(cf)), status(cfg.status) {
        if (cfg.record_every > 0) {
            ViewRecorder::Options ro;
            ro.video = cfg.video;
            ro.png_dir = cfg.png_dir;
            ro.fps = cfg.refresh_hz / cfg.record_every;
            ro.width = cfg.panel_width_px;
            ro.height = cfg.panel_height_px;
            recorder = std::make_unique<ViewRecorder>(ro);
        }
        // A window of the panel's size (an HMD's, full screen) is drawn straight into;
        // any other size gets the picture scaled into it. Chosen before the loop too, so
        // the new target's warm-up is not in the first frame.
        if (window_fits()) r.set_render_target(renderer::RenderTarget::DefaultFramebuffer);
    }

    bool window_fits() const {
        return window && !cfg.window_mirrors && window->width() == cfg.panel_width_px && window->height() == cfg.panel_height_px;
    }

    // A copied-back picture goes to the in-process viewer and, on its cadence, the recorder.
    void hand_over(std::uint64_t tag, Image img) {
        if (cfg.on_view && tag % std::uint64_t(std::max(1, cfg.view_every)) == 0) cfg.on_view(tag, img);
        if (recorder && tag % std::uint64_t(cfg.record_every) == 0) recorder->add(tag, std::move(img));
    }

    void copy_back() {  // for the recorder and viewer, never waited on
        if (!recorder && !cfg.on_view) return;
        while (auto done = r.poll_output_readback()) hand_over(done->tag, std::move(done->image));
        const bool record = recorder && n % std::uint64_t(cfg.record_every) == 0;
        const bool view = cfg.on_view && n % std::uint64_t(std::max(1, cfg.view_every)) == 0;
        if ((record || view) && !r.start_output_readback(n)) ++recording_skipped;
    }

    // Window events: keys and the desk pose's mouse. False to quit.
    bool handle_events() {
        if (!window) return true;
        if (window->should_close()) return false;
        const auto events = window->poll_events();
        if (desk) {
            const auto [dx, dy] = window->take_drag();
            desk->drag(dx, dy);
            for (int key : events) desk->key(key);
        }
        bool go_on = true;
        for (int key : events) {
            if (key == 'M')
                comp.set_mode(comp.mode() == renderer::ViewMode::Panoramic ? renderer::ViewMode::Direct
                                                                          : renderer::ViewMode::Panoramic);
            if (key == 'R') cfg.on_recentre ? cfg.on_recentre() : comp.recentre();
            if (key == 'W') comp.request_warm_up();
            if (key == 'F') comp.toggle_overlay(renderer::kOverlayFootprint);
            if (key == 'A') comp.toggle_overlay(renderer::kOverlayAgeTint);
            if (key == 'S') {
                status = !status;
                if (!status) r.set_hud({});
                if (!status && cfg.on_status) cfg.on_status({});
            }
            if (key == kKeyEscape) go_on = false;
        }
        return go_on;
    }

    void refresh_status(TimeNs now) {
        if (!status || now < next_status) return;
        if (rate_t0 < 0) rate_t0 = now;
        StatusInputs in;
        in.rate_hz = double(n - rate_n0) / std::max(1e-9, double(now - rate_t0) * 1e-9);
        rate_t0 = now;
        rate_n0 = n;
        in.mode = renderer::view_mode_name(comp.mode());
        in.warm_up = comp.in_warm_up();
        in.refresh_hz = cfg.refresh_hz;
        if (link) {
            const auto st = link->stats();
            const auto* fr = st.channel("frames");
            in.clock_offset_ms = ns_to_ms(link->clock_estimate().offset_ns);
            in.dropped_link = fr ? fr->dropped_total() : 0;
        }
        in.dropped_waiting = comp.dropped_frames();
        in.latency = &comp.latency();
        in.shader_error = r.shader_error();
        for (int e = 0; e < 2; ++e) {
            const auto newest = r.newest(Eye(e));
            in.eye_age_ms[e] = newest ? ns_to_ms(now - newest->capture_time_ns) : -1;
        }
        Image panel = render_status_panel(status_lines(in));
        if (cfg.on_status) cfg.on_status(panel);
        r.set_hud(panel);
        next_status = now + 250'000'000;
    }
};

DisplayLoop::DisplayLoop(renderer::PanoramaRenderer& r, Compositor& comp, const net::OperatorEndpoint* link,
                         gl::Window* window, DeskPose* desk, DisplayLoopConfig cfg)
    : impl_(std::make_unique<Impl>(r, comp, link, window, desk, std::move(cfg))) {}

DisplayLoop::~DisplayLoop() = default;

bool DisplayLoop::step(TimeNs now) {
    Impl& m = *impl_;
    if (m.r.poll_hot_reload() == renderer::PanoramaRenderer::ReloadResult::Failed)
        spdlog::error("operator: {}", m.r.shader_error());
    const bool go_on = m.handle_events();
    m.refresh_status(now);
    const bool into_window = m.window_fits();
    m.r.set_render_target(into_window ? renderer::RenderTarget::DefaultFramebuffer : renderer::RenderTarget::Output);
    const DisplayFrame shown = m.comp.frame(monotonic_now_ns());
    if (m.cfg.on_frame) m.cfg.on_frame(shown);
    if (m.window && !into_window) m.window->draw(renderer::GlAccess::output(m.r));
    if (into_window) m.copy_back();  // from the back buffer, so before the swap
    if (m.window) m.window->swap();
    m.comp.presented();
    if (!into_window) m.copy_back();
    ++m.n;
    return go_on;
}

DisplaySummary DisplayLoop::run(std::stop_token stop) {
    Impl& m = *impl_;
    DisplaySummary s;
    const TimeNs start = monotonic_now_ns();
    const TimeNs period = TimeNs(1e9 / m.cfg.refresh_hz);
    m.next_status = start;
    for (TimeNs next = start; !stop.stop_requested() && (m.cfg.duration_ns <= 0 || monotonic_now_ns() - start < m.cfg.duration_ns);) {
        if (!step(monotonic_now_ns())) break;
        if (m.cfg.until_spliced > 0 && m.r.stats().frames_spliced >= m.cfg.until_spliced) break;
        next += period;
        const TimeNs now = monotonic_now_ns();
        if (now > next) {
            s.missed += std::uint64_t((now - next) / period) + 1;
            next = now;  // late: start again from now rather than bursting to catch up
        } else {
            std::this_thread::sleep_for(std::chrono::nanoseconds(next - now));
        }
    }
    m.comp.finish();
    for (auto& done : m.r.drain_output_readbacks()) m.hand_over(done.tag, std::move(done.image));
    if (m.recorder) {
        s.recording_dropped = m.recorder->dropped();
        m.recorder.reset();  // writes what is queued
    }
    s.recording_skipped = m.recording_skipped;
    if (s.recording_dropped + s.recording_skipped)
        spdlog::warn("operator: recording kept up with all but {} pictures ({} copy slots busy, {} writer behind)",
                     s.recording_dropped + s.recording_skipped, s.recording_skipped, s.recording_dropped);
    s.frames = m.n;
    s.seconds = double(monotonic_now_ns() - start) * 1e-9;
    return s;
}

void DisplayLoop::log_summary(const DisplaySummary& s) const {
    const Impl& m = *impl_;
    const auto& lat = m.comp.latency();
    auto p50 = [&](const char* k) {
        const auto it = lat.series().find(k);
        return it == lat.series().end() ? -1.0 : it->second.summary().p50;
    };
    spdlog::info("operator: {} display frames ({:.1f} Hz of {:.0f}), {} refreshes missed, {} frames spliced, "
                 "{} dropped waiting, {} commands sent; p50 dt1 {:.0f} ms, dt2 {:.0f} ms, dt3 {:.0f} ms, "
                 "content age {:.0f} ms, perceived {:.0f} ms{}",
                 s.frames, double(s.frames) / std::max(1e-9, s.seconds), m.cfg.refresh_hz, s.missed,
                 m.r.stats().frames_spliced, m.comp.dropped_frames(), m.comp.commands_sent(), p50("dt1"), p50("dt2"),
                 p50("dt3"), p50("content age left"),
                 p50(m.comp.mode() == renderer::ViewMode::Direct ? "perceived direct" : "perceived panoramic"),
                 m.link ? m.link->stats().format() : std::string());
    spdlog::info("operator: latency summary (ms, operator clock):\n{}", lat.format_summary());
}

std::string DisplayLoop::summary_json(const DisplaySummary& s, const std::string& hmd_name, const std::string& mode) const {
    const Impl& m = *impl_;
    nlohmann::json j = nlohmann::json::parse(m.comp.latency().summary_json());
    const double seconds = std::max(1e-9, s.seconds);
    j["display"] = {{"frames", s.frames},
                    {"seconds", s.seconds},
                    {"rate_hz", double(s.frames) / seconds},
                    {"refresh_hz", m.cfg.refresh_hz},
                    {"missed", s.missed},
                    {"hmd", hmd_name},
                    {"mode", mode},
                    {"frames_spliced", m.r.stats().frames_spliced},
                    {"frames_rejected", m.r.stats().frames_rejected},
                    {"dropped_waiting", m.comp.dropped_frames()},
                    {"commands_sent", m.comp.commands_sent()}};
    return j.dump(2);
}

}  // namespace panoview::op
