#include "panoview/net/rate_control.hpp"

#include <algorithm>
#include <cmath>

namespace panoview::net {

void RateController::on_report(TimeNs now, std::uint64_t bytes, TimeNs interval_ns, TimeNs delay_ns) {
    if (interval_ns <= 0) return;
    const double arrival_bps = double(bytes) * 8.0 / (double(interval_ns) * 1e-9);
    if (delay_ns < 0) return;  // nothing completed: no delay to judge by
    // Growth is per second since the last report that could be judged (at a low rate most
    // reports carry no frame).
    const double dt_s = last_report_ < 0 ? 0.1 : std::clamp(double(now - last_report_) * 1e-9, 0.0, 1.0);
    last_report_ = now;
    // The base delay: the smallest over the window (propagation, no queue).
    while (!delays_.empty() && now - delays_.front().first > cfg_.base_window_ns) delays_.pop_front();
    while (!delays_.empty() && delays_.back().second >= delay_ns) delays_.pop_back();  // monotonic deque of minima
    delays_.emplace_back(now, delay_ns);
    const TimeNs base = delays_.front().second;
    queue_ms_ = ns_to_ms(delay_ns - base);
    if (now < hold_until_) return;
    overused_ = queue_ms_ > cfg_.target_queue_ms ? overused_ + 1 : 0;
    if (overused_ >= cfg_.overuse_reports) {
        // Over-use: what arrived is what the link carries. Below it, by enough to drain the
        // queue that built up (its delay's worth of the link's bits) within a second.
        link_bps_ = arrival_bps;
        const double drain_bps = queue_ms_ * 1e-3 * arrival_bps;
        rate_bps_ = std::max(cfg_.min_mbps * 1e6, arrival_bps * cfg_.decrease - drain_bps);
        if (!limited_) tokens_at_ = now;
        limited_ = true;
        hold_until_ = now + cfg_.hold_after_decrease_ns;
        overused_ = 0;
        ++decreases_;
    } else if (limited_ && queue_ms_ < cfg_.target_queue_ms / 2) {
        // Drained: back to just below what the link carried, then probing upwards.
        rate_bps_ = std::max(rate_bps_ * std::pow(cfg_.increase_per_s, dt_s), cfg_.decrease * link_bps_);
        // Far above what arrives, the limit limits nothing: let every frame go again.
        if (rate_bps_ > 4 * std::max(arrival_bps, cfg_.min_mbps * 1e6)) limited_ = false;
    }
}

bool RateController::admit(TimeNs now, std::size_t bytes) {
    if (!limited_) return true;
    // Tokens accrue at the rate, at most a tenth of a second's worth (no bursts after a lull).
    tokens_ = std::min(tokens_ + rate_bps_ * double(std::max<TimeNs>(0, now - tokens_at_)) * 1e-9, rate_bps_ * 0.1);
    tokens_at_ = now;
    if (tokens_ < 0) return false;
    tokens_ -= double(bytes) * 8.0;  // may go negative: the average holds, a large frame still goes
    return true;
}

void RateController::reset() { *this = RateController(cfg_); }

}  // namespace panoview::net
