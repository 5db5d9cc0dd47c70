#pragma once
// The robot's send rate, kept to what the link carries. Past a bottleneck's rate, datagrams
// wait in its queue (a router's, or the emulated link's) and every frame arrives later than
// the one before: at 22 Mbit/s of stereo JPEG into a 15 Mbit/s link, capture-to-arrival
// climbs to the queue's whole depth (a second or more) and stays there. Panoview's rule is
// newest wins, so the robot should send fewer frames, not late ones.
//
// The operator reports, every 100 ms, how many frame bytes arrived and the smallest delay
// from a frame's send to its first datagram, with that frame's send stamp (ReceiverReport:
// the first datagram, so the frame's own serialisation is not counted; the smallest, so
// jitter is not). The delay above the smallest one seen recently is the queue that frame
// met. That is old news by the queue's own length, so the controller carries it forward:
// what the robot sent after that frame queued behind it, and the link drained the queue at
// the rate that arrives while a queue stands (a fluid model of one bottleneck). When the
// queue so estimated exceeds the target in three reports running (a busy receiver's moment
// lasts one or two), or far exceeds it in two while more goes than arrives (the start),
// the rate drops below the link's by enough to drain it within a second, and holds
// while it drains; once drained the rate returns to just below the link's and probes
// upwards slowly near the link's rate, fast beyond it (the link has improved), as
// delay-based congestion control does (e.g. WebRTC's). A token bucket at that rate admits
// frames; a frame it refuses is skipped, never queued. Pure (times passed in), so it is
// tested without a network.
#include <cstddef>
#include <cstdint>
#include <deque>

#include "panoview/core/clock.hpp"
#include "panoview/net/protocol.hpp"

namespace panoview::net {

class RateController {
public:
    struct Config {
        double target_queue_ms = 60;   ///< queueing delay that means over-use...
        int overuse_reports = 3;       ///< ...in this many reports in a row (not a jittery or busy moment)
        double severe_queue_factor = 3;  ///< ...or in two, this many times it while more goes than arrives
        double decrease = 0.85;        ///< on over-use: this fraction of the link's rate...
        double drain_s = 1.0;          ///< ...less what empties the queue in this long
        double probe_per_s = 0.1;      ///< near the link's rate: + this fraction of it per second
        double increase_per_s = 1.5;   ///< beyond 1.2 x the link's rate: x this per second
        double min_mbps = 0.5;         ///< never below (one small frame a second or so)
        TimeNs base_window_ns = 10'000'000'000;  ///< the smallest delay over this long is the base
        TimeNs lift_after_ns = 2'000'000'000;    ///< no frame refused for this long: the limit is lifted
    };
    RateController() : RateController(Config{}) {}
    explicit RateController(Config c) : cfg_(c) {}

    /// A frame's datagrams went at `send_ns` (robot clock, as stamped in the frame): `bytes`.
    void on_sent(TimeNs send_ns, std::size_t bytes);
    /// One receiver report, at `now` (robot clock): ReceiverReport's fields. Its delay is
    /// operator clock minus robot clock, so a one-way delay plus the clocks' offset, which
    /// cancels against the base.
    void on_report(TimeNs now, const ReceiverReport& r);
    /// Whether a frame of about `bytes` may be sent now (it is then charged to the bucket).
    bool admit(TimeNs now, std::size_t bytes);

    /// The current limit in Mbit/s; 0 while nothing has limited it (every frame goes).
    double rate_mbps() const { return limited_ ? rate_bps_ / 1e6 : 0.0; }
    /// The queue as last estimated (ms), carried forward to the report's arrival.
    double queue_ms() const { return queue_ms_; }
    /// The link's rate as last measured under a queue (Mbit/s; 0: not yet).
    double link_mbps() const { return link_bps_ / 1e6; }
    std::uint64_t decreases() const { return decreases_; }
    void reset();

private:
    double queue_now_ms(TimeNs now, const ReceiverReport& r, double queue_then_ms) const;
    double sent_bps(TimeNs now, TimeNs interval_ns) const;  ///< what went over the last interval

    Config cfg_;
    bool limited_ = false;
    double rate_bps_ = 0;
    double link_bps_ = 0;     ///< what arrives while a queue stands: the link's rate
    double cut_link_bps_ = 0; ///< the link's rate at the last over-use (where probing slows)
    double tokens_ = 0;       ///< bits
    TimeNs tokens_at_ = 0;
    TimeNs last_report_ = -1, hold_until_ = 0, last_refused_ = 0;
    double queue_ms_ = 0;
    int overused_ = 0, severe_ = 0;  ///< reports running over the target, over severe_queue_factor x it
    std::uint64_t decreases_ = 0;
    std::deque<std::pair<TimeNs, TimeNs>> delays_;   ///< (time, delay) for the base delay
    std::deque<std::pair<TimeNs, std::size_t>> sent_;  ///< (send stamp, bytes), the last seconds
};

}  // namespace panoview::net
