#include "panoview/robot/command_tracker.hpp"

#include <cmath>

#include "panoview/core/error.hpp"

namespace panoview::robot {

CommandTracker::CommandTracker(const HeadLimits& limits, double tolerance_deg, TimeNs expiry_ns)
    : limits_(limits), tol_(tolerance_deg), expiry_(expiry_ns) {
    if (!limits.is_valid()) throw Error("command tracker", "invalid head limits");
    if (!(tolerance_deg > 0)) throw Error("command tracker", "tolerance must be positive");
}

void CommandTracker::applied(TimeNs operator_time_ns, const YprDeg& target, TimeNs now) {
    if (!target.is_finite()) return;
    const YprDeg t{std::clamp(target.yaw, limits_.yaw_min, limits_.yaw_max),
                   std::clamp(target.pitch, limits_.pitch_min, limits_.pitch_max),
                   std::clamp(target.roll, limits_.roll_min, limits_.roll_max)};
    open_.push_back({operator_time_ns, now, t});
    while (open_.size() > 512) {  // a head that never gets anywhere must not grow this
        open_.pop_front();
        ++expired_;
    }
}

std::vector<CommandReached> CommandTracker::sample(TimeNs t, const YprDeg& m) {
    std::vector<CommandReached> out;
    while (!open_.empty() && t - open_.front().applied_ns > expiry_) {
        open_.pop_front();
        ++expired_;
    }
    if (!m.is_finite()) return out;
    // The newest command the head stands at; everything before it is behind the head.
    for (std::size_t i = open_.size(); i-- > 0;) {
        const Open& c = open_[i];
        if (c.applied_ns > t) continue;  // applied after this sample was taken
        const double d = std::max({std::abs(m.yaw - c.target.yaw), std::abs(m.pitch - c.target.pitch),
                                   std::abs(m.roll - c.target.roll)});
        if (d <= tol_) {
            out.push_back({c.operator_time_ns, c.applied_ns, std::max(t, c.applied_ns)});
            superseded_ += i;
            open_.erase(open_.begin(), open_.begin() + std::ptrdiff_t(i) + 1);
            break;
        }
    }
    return out;
}

}  // namespace panoview::robot
