#include "panoview/net/clock_sync.hpp"

#include <algorithm>
#include <vector>

namespace panoview::net {

bool ClockSync::add(TimeNs t1, TimeNs t2, TimeNs t3, TimeNs t4) {
    const TimeNs rtt = (t4 - t1) - (t3 - t2);
    if (rtt < 0 || t4 < t1 || t3 < t2) return false;
    // Halves first: the sum of two clock differences may overflow for far-apart clocks.
    const TimeNs offset = (t2 - t1) / 2 + (t3 - t4) / 2;
    std::lock_guard<std::mutex> lk(mu_);
    samples_.push_back({offset, rtt});
    while (samples_.size() > window_) samples_.pop_front();
    update_locked();
    return true;
}

void ClockSync::update_locked() {
    std::vector<Sample> s(samples_.begin(), samples_.end());
    std::sort(s.begin(), s.end(), [](const Sample& a, const Sample& b) { return a.rtt < b.rtt; });
    // The lowest-RTT quarter, and of it only round trips near the best: while a queue stands
    // one way (a slow link the frames fill) most samples wait in it, and each is biased by
    // half its wait; a quarter of the window would take some of those in.
    const std::size_t n = std::max<std::size_t>(1, s.size() / 4);
    const TimeNs near_best = s.front().rtt + std::max<TimeNs>(1'000'000, s.front().rtt / 2);
    std::vector<TimeNs> offs;
    for (std::size_t i = 0; i < n && (i == 0 || s[i].rtt <= near_best); ++i) offs.push_back(s[i].offset);
    std::sort(offs.begin(), offs.end());
    cached_.valid = true;
    cached_.offset_ns = offs[offs.size() / 2];
    cached_.rtt_ns = s.front().rtt;
    cached_.jitter_ns = offs.back() - offs.front();
    cached_.samples = samples_.size();
}

ClockSync::Estimate ClockSync::estimate() const {
    std::lock_guard<std::mutex> lk(mu_);
    return cached_;
}

TimeNs ClockSync::to_operator(TimeNs robot_ns) const {
    std::lock_guard<std::mutex> lk(mu_);
    return cached_.valid ? robot_ns - cached_.offset_ns : robot_ns;
}

void ClockSync::reset() {
    std::lock_guard<std::mutex> lk(mu_);
    samples_.clear();
    cached_ = {};
}

}  // namespace panoview::net
