#include "panoview/net/rate_control.hpp"

#include <algorithm>
#include <cmath>

namespace panoview::net {

namespace {
constexpr TimeNs kSentHistoryNs = 5'000'000'000;  // beyond this a report is too old to carry forward
constexpr std::size_t kSentHistoryMax = 4096;
}  // namespace

void RateController::on_sent(TimeNs send_ns, std::size_t bytes) {
    sent_.emplace_back(send_ns, bytes);
    while (!sent_.empty() && (send_ns - sent_.front().first > kSentHistoryNs || sent_.size() > kSentHistoryMax))
        sent_.pop_front();
}

double RateController::queue_now_ms(TimeNs now, const ReceiverReport& r, double queue_then_ms) const {
    // Not knowing the link's rate (no queue has stood yet), or a stamp this robot did not
    // send lately: the queue as that frame met it is all there is.
    if (link_bps_ <= 0 || r.frame_send_ns > now || now - r.frame_send_ns > kSentHistoryNs) return queue_then_ms;
    // The queue the newest frame met: that frame's, plus what went from it on until the
    // newest (all queued behind its first datagram), less what the link carried meanwhile.
    // (The same measure as a report's, so the newest frame's own bits are not counted:
    // into a slow link one frame takes longer than a report's interval to go.)
    if (sent_.empty() || sent_.back().first < r.frame_send_ns) return queue_then_ms;
    const TimeNs newest = sent_.back().first;
    double bits = 0;
    for (auto it = sent_.rbegin(); it != sent_.rend() && it->first >= r.frame_send_ns; ++it)
        if (it->first < newest) bits += double(it->second) * 8;
    return std::max(0.0, queue_then_ms + (bits / link_bps_ - double(newest - r.frame_send_ns) * 1e-9) * 1e3);
}

double RateController::sent_bps(TimeNs now, TimeNs interval_ns) const {
    double bits = 0;
    for (auto it = sent_.rbegin(); it != sent_.rend() && now - it->first < interval_ns; ++it) bits += double(it->second) * 8;
    return bits / (double(interval_ns) * 1e-9);
}

void RateController::on_report(TimeNs now, const ReceiverReport& r) {
    if (r.interval_ns <= 0) return;
    const double arrival_bps = double(r.bytes) * 8.0 / (double(r.interval_ns) * 1e-9);
    // Nothing completed: no delay to judge by. (A delay is a one-way delay plus the clocks'
    // offset, so any value, negative too; the protocol bounds its magnitude.)
    if (r.delay_ns == ReceiverReport::kNoDelay) return;
    // Growth is per second since the last report that could be judged (at a low rate most
    // reports carry no frame).
    const double dt_s = last_report_ < 0 ? 0.1 : std::clamp(double(now - last_report_) * 1e-9, 0.0, 1.0);
    last_report_ = now;
    // The base delay: the smallest over the window (propagation, no queue).
    while (!delays_.empty() && now - delays_.front().first > cfg_.base_window_ns) delays_.pop_front();
    while (!delays_.empty() && delays_.back().second >= r.delay_ns) delays_.pop_back();  // monotonic deque of minima
    delays_.emplace_back(now, r.delay_ns);
    const double queue_then_ms = ns_to_ms(r.delay_ns - delays_.front().second);
    // While a queue stands, what arrives is what the link carries. Without one, what
    // arrives is what was sent, which the link evidently carries too. (A busy receiver's
    // moment of delay is no standing queue: below the target, what arrives says nothing.)
    if (queue_then_ms > cfg_.target_queue_ms)
        link_bps_ = link_bps_ > 0 ? 0.5 * (link_bps_ + arrival_bps) : arrival_bps;
    else if (link_bps_ > 0 && arrival_bps > link_bps_)
        link_bps_ = 0.5 * (link_bps_ + arrival_bps);
    queue_ms_ = queue_now_ms(now, r, queue_then_ms);
    if (now < hold_until_) return;  // draining after a decrease
    overused_ = queue_ms_ > cfg_.target_queue_ms ? overused_ + 1 : 0;
    // A queue of several targets while far more goes than arrives, twice: no busy moment (a
    // stalled receiver reads all it missed at once, into one report), act without a third.
    severe_ = queue_ms_ > cfg_.severe_queue_factor * cfg_.target_queue_ms &&
                      sent_bps(now, r.interval_ns) > 1.25 * arrival_bps
                  ? severe_ + 1
                  : 0;
    if (overused_ >= cfg_.overuse_reports || severe_ >= 2) {
        // Over-use: below the link's rate, by enough to drain the queue (its delay's worth
        // of the link's bits) within drain_s; judged again once that should have happened.
        const double link = std::max(cfg_.min_mbps * 1e6, link_bps_ > 0 ? link_bps_ : arrival_bps);
        const double queued_bits = queue_ms_ * 1e-3 * link;
        rate_bps_ = std::max(cfg_.min_mbps * 1e6, cfg_.decrease * link - queued_bits / cfg_.drain_s);
        cut_link_bps_ = link;
        const double drain_s = std::min(2.0, queued_bits / std::max(link - rate_bps_, 0.05 * link));
        hold_until_ = now + TimeNs(drain_s * 1e9) + 100'000'000;
        if (!limited_) tokens_at_ = now;
        limited_ = true;
        last_refused_ = now;
        overused_ = severe_ = 0;
        ++decreases_;
    } else if (limited_ && queue_ms_ < cfg_.target_queue_ms / 2) {
        // Drained: back to just below the link's rate; probing slowly near it (where the
        // queue built last), fast beyond (the link has become faster).
        rate_bps_ = std::max(rate_bps_, cfg_.decrease * link_bps_);
        if (rate_bps_ < 1.2 * cut_link_bps_)
            rate_bps_ += cfg_.probe_per_s * cut_link_bps_ * dt_s;
        else
            rate_bps_ *= std::pow(cfg_.increase_per_s, dt_s);
        // No frame refused for a while: the limit limits nothing, let every frame go again.
        if (now - last_refused_ > cfg_.lift_after_ns) limited_ = false;
    }
}

bool RateController::admit(TimeNs now, std::size_t bytes) {
    if (!limited_) return true;
    // Tokens accrue at the rate, at most a tenth of a second's worth (no bursts after a lull).
    tokens_ = std::min(tokens_ + rate_bps_ * double(std::max<TimeNs>(0, now - tokens_at_)) * 1e-9, rate_bps_ * 0.1);
    tokens_at_ = now;
    if (tokens_ < 0) {
        last_refused_ = now;
        return false;
    }
    tokens_ -= double(bytes) * 8.0;  // may go negative: the average holds, a large frame still goes
    return true;
}

void RateController::reset() { *this = RateController(cfg_); }

}  // namespace panoview::net
