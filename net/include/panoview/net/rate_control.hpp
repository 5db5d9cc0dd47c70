#pragma once
// The robot's send rate, kept to what the link carries. Past a bottleneck's rate, datagrams
// wait in its queue (a router's, or the emulated link's) and every frame arrives later than
// the one before: at 22 Mbit/s of stereo JPEG into a 15 Mbit/s link, capture-to-arrival
// climbs to the queue's whole depth (a second or more) and stays there. Panoview's rule is
// newest wins, so the robot should send fewer frames, not late ones.
//
// The operator reports, every 100 ms, how many frame bytes arrived and the smallest delay
// from a frame's send to its first datagram (ReceiverReport: the first datagram, so the
// frame's own serialisation is not counted; the smallest, so jitter is not). The delay
// above the smallest one seen recently is queueing; when it exceeds the target in several
// reports running (a jittery link or a busy receiver delays a moment, a queue lasts) the
// link is over-used, and the rate drops below what arrived, by enough to drain the queue;
// once it is drained the rate returns to just below the link's and grows multiplicatively
// until the queue builds again (as delay-based congestion control does, e.g. WebRTC's). A token bucket at that rate
// admits frames; a frame it refuses is skipped, never queued. Pure (times passed in), so
// it is tested without a network.
#include <cstddef>
#include <cstdint>
#include <deque>

#include "panoview/core/clock.hpp"

namespace panoview::net {

class RateController {
public:
    struct Config {
        double target_queue_ms = 60;   ///< queueing delay that means over-use...
        int overuse_reports = 3;       ///< ...in this many reports in a row (not a jittery or busy moment)
        double decrease = 0.85;        ///< new rate = decrease x arrival rate, on over-use
        double increase_per_s = 1.5;   ///< growth factor per second while the queue is short
        double min_mbps = 0.5;         ///< never below (one small frame a second or so)
        TimeNs base_window_ns = 10'000'000'000;  ///< the smallest delay over this long is the base
        TimeNs hold_after_decrease_ns = 500'000'000;  ///< let the queue drain before judging again
    };
    RateController() : RateController(Config{}) {}
    explicit RateController(Config c) : cfg_(c) {}

    /// One receiver report: `bytes` of frame datagrams arrived over `interval_ns`, and the
    /// median send-to-complete delay of the frames completed in it (operator clock minus
    /// robot send time, both on the operator's clock; any constant offset cancels). A
    /// delay < 0 means no frame completed.
    void on_report(TimeNs now, std::uint64_t bytes, TimeNs interval_ns, TimeNs delay_ns);
    /// Whether a frame of about `bytes` may be sent now (it is then charged to the bucket).
    bool admit(TimeNs now, std::size_t bytes);

    /// The current limit in Mbit/s; 0 while nothing has limited it (every frame goes).
    double rate_mbps() const { return limited_ ? rate_bps_ / 1e6 : 0.0; }
    double queue_ms() const { return queue_ms_; }
    std::uint64_t decreases() const { return decreases_; }
    void reset();

private:
    Config cfg_;
    bool limited_ = false;
    double rate_bps_ = 0;
    double link_bps_ = 0;  ///< what arrived at the last over-use: the link's rate
    double tokens_ = 0;  ///< bits
    TimeNs tokens_at_ = 0;
    TimeNs last_report_ = -1, hold_until_ = 0;
    double queue_ms_ = 0;
    int overused_ = 0;
    std::uint64_t decreases_ = 0;
    std::deque<std::pair<TimeNs, TimeNs>> delays_;  ///< (time, delay) for the base delay
};

}  // namespace panoview::net
