#include "panoview/operator/compositor.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "panoview/core/error.hpp"

namespace panoview::op {

namespace {
double elapsed_ms(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

Compositor::Compositor(renderer::PanoramaRenderer& r, net::OperatorEndpoint* link, PoseSource& pose, CompositorConfig cfg,
                       std::ostream* eye_csv, std::ostream* display_csv)
    : r_(r), link_(link), pose_(pose), cfg_(cfg), log_(eye_csv, display_csv) {
    if (!(cfg_.command_hz > 0 && cfg_.command_hz <= 1000)) throw Error("compositor", "command rate must be in (0, 1000] Hz");
    if (!(cfg_.refresh_hz > 0 && cfg_.refresh_hz <= 1000)) throw Error("compositor", "refresh rate must be in (0, 1000] Hz");
    if (cfg_.max_splices_per_frame < 1) throw Error("compositor", "splice budget must be at least one frame");
    if (cfg_.max_pending < 1) throw Error("compositor", "at least one frame per eye must be able to wait");
    if (!(cfg_.splice_budget_ms < 0 || std::isfinite(cfg_.splice_budget_ms)))
        throw Error("compositor", "splice time box must be finite");
    budget_follows_refresh_ = cfg_.splice_budget_ms < 0;
    if (cfg_.splice_budget_ms < 0) cfg_.splice_budget_ms = 1000.0 / cfg_.refresh_hz / 3;
    if (!std::isfinite(cfg_.predict_ms) || cfg_.predict_ms > 1000)
        throw Error("compositor", "prediction must be a finite time of at most 1000 ms (negative: measured)");
    if (!(cfg_.scanout_ms >= 0 && cfg_.scanout_ms <= 1000))
        throw Error("compositor", "scan-out time must be within [0, 1000] ms");
    predictor_ = OrientationPredictor(cfg_.predictor);
}

double Compositor::prediction_ms() const {
    if (cfg_.predict_ms >= 0) return cfg_.predict_ms;
    const double measured = log_.recent("motion-to-photon");
    return (measured > 0 ? measured : 1000.0 / cfg_.refresh_hz) + cfg_.scanout_ms;
}

void Compositor::push(const StampedFrame& f) {
    const int e = int(f.stamp.eye);
    if (e != 0 && e != 1) {
        ++rejected_;
        spdlog::warn("compositor: a frame with eye {} ignored", e);
        return;
    }
    auto& q = pending_[e];
    q.push_back(f);
    while (q.size() > cfg_.max_pending) {
        retire(q.front(), -1);
        q.pop_front();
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

int Compositor::splice_pending(std::vector<InflightEye>& spliced) {
    const auto t0 = std::chrono::steady_clock::now();
    int n = 0;
    int eye = first_eye_;
    first_eye_ ^= 1;  // neither eye always goes first
    while (n < cfg_.max_splices_per_frame && (!pending_[0].empty() || !pending_[1].empty())) {
        if (pending_[eye].empty()) eye ^= 1;
        // The time box: the first splice always runs, later ones only if they fit.
        if (n > 0 && elapsed_ms(t0) + splice_cost_ms_ > cfg_.splice_budget_ms) break;
        // Newest first: the operator sees the freshest view of wherever the robot looks
        // even when the time box leaves older frames for later; those then go under it
        // (the splice composites a late frame beneath newer content).
        StampedFrame f = std::move(pending_[eye].back());
        pending_[eye].pop_back();
        const auto s0 = std::chrono::steady_clock::now();
        try {
            const auto marks = r_.splice(f);
            retire(f, std::int64_t(index_ - 1));  // frame() numbered this refresh already
            ++n;
            if (f.stamp.capture_time_ns >= newest_[eye]) newest_stamp_[eye] = f.stamp;
            newest_[eye] = std::max(newest_[eye], f.stamp.capture_time_ns);
            if (on_spliced_) on_spliced_(f.stamp);
            InflightEye x;
            x.rec.eye = f.stamp.eye;
            x.rec.sequence = f.stamp.sequence;
            x.rec.capture_ns = f.stamp.capture_time_ns;
            x.rec.send_ns = f.times.send_ns;
            x.rec.receive_ns = f.times.receive_ns;
            x.rec.decoded_ns = f.times.decoded_ns;
            x.rec.uploaded_ns = marks.uploaded_ns;
            x.spliced_mark = marks.spliced_mark;
            spliced.push_back(x);
        } catch (const Error& e) {
            retire(f, -1);
            ++rejected_;  // counted by the renderer too; the loop goes on
            spdlog::warn("compositor: {}", e.what());
        }
        const double cost = elapsed_ms(s0);
        splice_cost_ms_ = splice_cost_ms_ == 0 ? cost : 0.8 * splice_cost_ms_ + 0.2 * cost;
        eye ^= 1;
    }
    return n;
}

void Compositor::set_refresh_hz(double hz) {
    if (!(hz > 0 && hz <= 1000)) return;  // a runtime's odd period keeps the last good rate
    cfg_.refresh_hz = hz;
    if (budget_follows_refresh_) cfg_.splice_budget_ms = 1000.0 / hz / 3;
}

DisplayFrame Compositor::frame(TimeNs now_hint) {
    const auto t0 = std::chrono::steady_clock::now();
    resolve();
    DisplayFrame out;
    out.index = index_++;
    if (link_) {
        for (auto& f : link_->take_frames()) push(f);
        for (const auto& c : link_->take_command_echoes()) log_.command(c.sampled_ns, c.applied_ns, c.reached_ns);
        const auto states = link_->take_head_states();
        if (rec_) {
            for (const auto& h : states) rec_->head_state(h.time_ns, h.ypr);
            if (now_hint >= next_clock_record_) {
                const auto c = link_->clock_estimate();
                rec_->clock(now_hint, c.offset_ns, c.rtt_ns, c.valid);
                next_clock_record_ = now_hint + 1'000'000'000;
            }
        }
    }
    // Frames that waited too long (newer ones kept overtaking them) are history by now.
    const TimeNs now0 = now_hint;
    for (auto& q : pending_)
        while (!q.empty() && now0 - q.front().stamp.capture_time_ns > cfg_.max_pending_age_ns) {
            retire(q.front(), -1);
            q.pop_front();
            ++dropped_;
        }
    spliced_now_.clear();
    out.spliced = splice_pending(spliced_now_);
    out.waiting = pending_[0].size() + pending_[1].size();

    // The pose, sampled after the splices so it is as fresh as possible for the render.
    // `now_hint` is the refresh's start; the splices took part of it.
    const TimeNs now = now_hint + (cfg_.sample_pose_late ? TimeNs(elapsed_ms(t0) * 1e6) : 0);
    YprDeg raw = pose_.sample(now);
    if (!raw.is_finite()) raw = last_raw_;  // a broken pose source never reaches the renderer
    last_raw_ = raw;
    YprDeg view = raw;
    view.yaw = std::remainder(view.yaw - yaw_offset_, 360.0);
    // The view is drawn for when it will be seen. The predictor holds the newest sample
    // whenever its history is broken; its result is checked all the same, as the pose is.
    predictor_.observe(now, raw);
    // (The predictor never goes further ahead than its bound: neither does what is logged.)
    const double ahead_ms =
        pose_.predictable() ? std::min(prediction_ms(), ns_to_ms(cfg_.predictor.max_horizon_ns)) : 0.0;
    YprDeg rendered_raw = raw;
    if (ahead_ms > 0) {
        const YprDeg p = predictor_.predict(now + ms_to_ns(ahead_ms));
        if (p.is_finite()) rendered_raw = p;
    }
    YprDeg shown = rendered_raw;
    shown.yaw = std::remainder(shown.yaw - yaw_offset_, 360.0);

    if (warm_up_pending_ && link_ && link_->warm_ups_done() > warm_ups_seen_) warm_up_pending_ = false;  // handed over
    if (link_ && !warm_up_pending_ && now >= next_command_) {
        if (!guard_) {
            if (const auto d = link_->description()) {
                GuardConfig g;
                g.limits = d->limits;
                guard_.emplace(g);
            }
        }
        if (guard_ && link_->connected()) {
            // Clamped to the robot's limits here too: the robot never gets a command
            // outside them, whatever the operator's head does.
            if (guard_->command(view, now)) {
                link_->send_head_command(guard_->target(), now);
                if (rec_) rec_->command(now, guard_->target());
                ++commands_;
            }
        }
        next_command_ = now + TimeNs(1e9 / cfg_.command_hz);
    }

    renderer::ViewParams v;
    v.hmd = shown;
    // The head's position in the view's frame (recentring turned the view by the yaw
    // offset); one that is not a position, or beyond arm's length, is not drawn.
    Vec3 pos = Eigen::AngleAxisd(-deg_to_rad(yaw_offset_), Vec3::UnitZ()) * pose_.position(now);
    if (!pos.allFinite() || pos.norm() > 0.5) pos = Vec3::Zero();
    v.head_position_m = pos;
    v.mode = cfg_.mode;
    v.overlays = cfg_.overlays;
    v.display_time_ns = now;
    if (cfg_.render_view) r_.render(v);
    // The view rendered (predicted where prediction is on): a replay shows what was seen.
    if (rec_) rec_->hmd_pose(out.index, now, shown, cfg_.mode == renderer::ViewMode::Direct);

    Inflight inf;
    inf.rec.index = out.index;
    inf.rec.direct = cfg_.mode == renderer::ViewMode::Direct;
    inf.rec.pose_ns = now;
    inf.rec.newest_capture_ns = {newest_[0], newest_[1]};
    inf.rec.dt1_ms = log_.recent("dt1");
    inf.rec.predicted_ms = ahead_ms;
    inf.rendered_raw = rendered_raw;
    inf.render_mark = r_.mark_gpu();
    inf.photon_ns = next_photon_ns_;
    next_photon_ns_ = -1;
    inf.eyes = std::move(spliced_now_);
    for (auto& e : inf.eyes) e.rec.display_index = out.index;
    inflight_.push_back(std::move(inf));
    while (inflight_.size() > 64) {  // a GPU that stopped answering must not grow this
        inflight_.pop_front();
        log_.lost("GPU timestamps not answered");
    }

    out.display_ns = now;
    out.warm_up = warm_up_pending_;
    out.hmd = shown;
    out.head_position_m = pos;
    out.sampled = view;
    out.predicted_ms = ahead_ms;
    out.mode = cfg_.mode;
    out.newest_capture_ns[0] = newest_[0];
    out.newest_capture_ns[1] = newest_[1];
    out.newest_stamp[0] = newest_stamp_[0];
    out.newest_stamp[1] = newest_stamp_[1];
    out.frame_ms = elapsed_ms(t0);
    last_ = out;
    return out;
}

void Compositor::presented() {
    if (!inflight_.empty() && inflight_.back().present_mark == 0) inflight_.back().present_mark = r_.mark_gpu();
}

void Compositor::resolve() {
    while (!inflight_.empty()) {
        Inflight& f = inflight_.front();
        const std::uint64_t last = f.present_mark ? f.present_mark : f.render_mark;
        const auto presented = r_.gpu_time(last);
        if (!presented) {
            if (r_.gpu_mark_pending(last)) return;  // the GPU is not there yet: later
            log_.lost("GPU timestamp forgotten");
            inflight_.pop_front();
            continue;
        }
        const auto rendered = r_.gpu_time(f.render_mark);
        f.rec.rendered_ns = rendered ? *rendered : -1;
        // A runtime that says when the picture is seen gives the photon time itself.
        f.rec.presented_ns = f.photon_ns >= 0 ? f.photon_ns : *presented;
        // Panoramic mode only (direct mode's image is head-locked, wherever the view points),
        // and live runs only (in a replay's virtual time the present is not on the poses' clock).
        const TimeNs seen = f.rec.presented_ns + ms_to_ns(cfg_.scanout_ms);
        const bool knowable = !f.rec.direct && cfg_.sample_pose_late;
        if (const auto truth = knowable ? pose_.truth(seen) : std::nullopt; truth && truth->is_finite())
            f.rec.photon_error_deg = rotation_angle_deg(f.rendered_raw, *truth);
        for (auto& e : f.eyes) {
            const auto s = r_.gpu_time(e.spliced_mark);
            e.rec.spliced_ns = s ? *s : -1;
            e.rec.displayed_ns = f.rec.presented_ns;
            log_.eye_frame(e.rec);
        }
        log_.display(f.rec);
        inflight_.pop_front();
    }
}

void Compositor::finish() {
    for (auto& q : pending_) {
        for (const auto& f : q) retire(f, -1);
        q.clear();
    }
    r_.wait_idle();
    resolve();
    if (!inflight_.empty()) log_.lost("unresolved at the end");
    inflight_.clear();
}

}  // namespace panoview::op
