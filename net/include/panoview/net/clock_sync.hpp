#pragma once
// NTP-style clock synchronisation: each ping/pong gives (t1, t2, t3, t4) with t1, t4 on
// the operator's clock and t2, t3 on the robot's; offset = ((t2 - t1) + (t3 - t4)) / 2 and
// round trip = (t4 - t1) - (t3 - t2). Samples with the shortest round trips carry the
// least queueing error (NTP's clock filter), so the estimate is the median offset of the
// lowest-RTT quarter of a sliding window, less those whose round trip is well above the
// best (over max(1 ms, half the best)): a queue one way biases all it delays. An asymmetric path biases every NTP-style
// estimate by half the asymmetry; that limit is documented, not hidden.
#include <cstddef>
#include <deque>
#include <mutex>

#include "panoview/core/clock.hpp"

namespace panoview::net {

class ClockSync {
public:
    struct Estimate {
        bool valid = false;
        TimeNs offset_ns = 0;  ///< robot clock minus operator clock
        TimeNs rtt_ns = 0;     ///< best (lowest) round trip in the window
        TimeNs jitter_ns = 0;  ///< spread of the offsets of the chosen samples
        std::size_t samples = 0;
    };
    explicit ClockSync(std::size_t window = 32) : window_(window) {}

    /// Returns false (and ignores the sample) if it is inconsistent (negative round trip).
    bool add(TimeNs t1, TimeNs t2, TimeNs t3, TimeNs t4);
    Estimate estimate() const;
    /// Robot time -> operator time with the current estimate (identity until valid).
    TimeNs to_operator(TimeNs robot_ns) const;
    void reset();

private:
    struct Sample {
        TimeNs offset, rtt;
    };
    std::size_t window_;
    mutable std::mutex mu_;
    std::deque<Sample> samples_;
    Estimate cached_;
    void update_locked();
};

}  // namespace panoview::net
