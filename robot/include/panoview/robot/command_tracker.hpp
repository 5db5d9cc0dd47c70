#pragma once
// Δt1 on the robot side: which operator command has the head reached, and when.
// Each applied command is remembered with its target (clamped into the head's limits:
// the head can only reach what the guard lets it). An encoder sample within the tolerance
// of an outstanding target completes that command; older outstanding commands are then
// superseded (the head went past them), and commands nobody reaches expire.
#include <deque>
#include <vector>

#include "panoview/core/clock.hpp"
#include "panoview/core/head_limits.hpp"

namespace panoview::robot {

struct CommandReached {
    TimeNs operator_time_ns = 0;  ///< the command's own stamp (operator clock)
    TimeNs applied_ns = 0;        ///< robot clock
    TimeNs reached_ns = 0;        ///< robot clock: the encoder sample that stood at the target
};

class CommandTracker {
public:
    explicit CommandTracker(const HeadLimits& limits, double tolerance_deg = 0.5, TimeNs expiry_ns = 5'000'000'000);

    void applied(TimeNs operator_time_ns, const YprDeg& target, TimeNs now);
    /// An encoder sample; returns the commands it completes (at most one: the newest).
    std::vector<CommandReached> sample(TimeNs t, const YprDeg& measured);

    std::size_t outstanding() const { return open_.size(); }
    std::uint64_t superseded() const { return superseded_; }
    std::uint64_t expired() const { return expired_; }

private:
    struct Open {
        TimeNs operator_time_ns, applied_ns;
        YprDeg target;
    };
    HeadLimits limits_;
    double tol_;
    TimeNs expiry_;
    std::deque<Open> open_;
    std::uint64_t superseded_ = 0, expired_ = 0;
};

}  // namespace panoview::robot
