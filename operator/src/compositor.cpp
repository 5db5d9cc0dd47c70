#include "panoview/operator/compositor.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "panoview/core/error.hpp"

namespace panoview::op {

Compositor::Compositor(renderer::PanoramaRenderer& r, net::OperatorEndpoint* link, PoseSource& pose, CompositorConfig cfg)
    : r_(r), link_(link), pose_(pose), cfg_(cfg) {
    if (!(cfg_.command_hz > 0 && cfg_.command_hz <= 1000)) throw Error("compositor", "command rate must be in (0, 1000] Hz");
    if (cfg_.max_splices_per_frame < 1) throw Error("compositor", "splice budget must be at least one frame");
}

void Compositor::push(const StampedFrame& f) {
    pending_.push_back(f);
    while (pending_.size() > cfg_.max_pending) {
        pending_.pop_front();
        ++dropped_;
    }
}

void Compositor::recentre() { yaw_offset_ = last_raw_.yaw; }

void Compositor::request_warm_up() {
    if (!link_) return;
    warm_ups_seen_ = link_->warm_ups_done();
    warm_up_pending_ = true;
    link_->send_control(net::ControlCommand::WarmUp);
}

DisplayFrame Compositor::frame(TimeNs now) {
    const auto t0 = std::chrono::steady_clock::now();
    DisplayFrame out;
    if (link_)
        for (auto& f : link_->take_frames()) push(f);
    for (int n = 0; n < cfg_.max_splices_per_frame && !pending_.empty(); ++n) {
        const StampedFrame f = std::move(pending_.front());
        pending_.pop_front();
        try {
            r_.splice(f);
            ++out.spliced;
            const int e = int(f.stamp.eye);
            newest_[e] = std::max(newest_[e], f.stamp.capture_time_ns);
        } catch (const Error& e) {
            ++rejected_;  // counted by the renderer too; the loop goes on
            spdlog::warn("compositor: {}", e.what());
        }
    }

    // The pose, sampled after the splices so it is as fresh as possible for the render.
    YprDeg raw = pose_.sample(now);
    if (!raw.is_finite()) raw = last_raw_;  // a broken pose source never reaches the renderer
    last_raw_ = raw;
    YprDeg view = raw;
    view.yaw = std::remainder(view.yaw - yaw_offset_, 360.0);

    if (warm_up_pending_ && link_ && link_->warm_ups_done() > warm_ups_seen_) warm_up_pending_ = false;  // handed over
    if (link_ && !warm_up_pending_ && now >= next_command_) {
        if (!guard_) {
            if (const auto d = link_->description()) {
                robot::GuardConfig g;
                g.limits = d->limits;
                guard_.emplace(g);
            }
        }
        if (guard_ && link_->connected()) {
            // Clamped to the robot's limits here too: the robot never gets a command
            // outside them, whatever the operator's head does.
            if (guard_->command(view, now)) {
                link_->send_head_command(guard_->target());
                ++commands_;
            }
        }
        next_command_ = now + TimeNs(1e9 / cfg_.command_hz);
    }

    renderer::ViewParams v;
    v.hmd = view;
    v.mode = cfg_.mode;
    v.overlays = cfg_.overlays;
    v.display_time_ns = now;
    r_.render(v);
    out.display_ns = now;
    out.hmd = view;
    out.mode = cfg_.mode;
    out.newest_capture_ns[0] = newest_[0];
    out.newest_capture_ns[1] = newest_[1];
    out.frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace panoview::op
