#pragma once
// The safety guard every head command passes, whoever commands (the simulated head, a real
// iCub over YARP, the operator's own preview of where the head will go). Pure: a setpoint
// on a clock the caller gives. Axes and angles follow docs/frames.md; every per-axis vector
// is (yaw, pitch, roll) in degrees.
#include <cstdint>
#include <map>
#include <string>

#include "panoview/core/clock.hpp"
#include "panoview/core/head_limits.hpp"

namespace panoview {

struct GuardConfig {
    HeadLimits limits = HeadLimits::icub();
    double margin_deg = 1.0;                ///< stay this far inside the limits
    YprDeg max_velocity_deg_s{120, 120, 90};
    YprDeg max_accel_deg_s2{600, 600, 400};
    TimeNs watchdog_ns = 500'000'000;       ///< no command for this long: watchdog engages
    enum class Watchdog { Hold, ReturnToCentre } watchdog = Watchdog::Hold;
    double return_velocity_deg_s = 10;      ///< for ReturnToCentre
    void validate(const std::string& where) const;
};

/// Every command passes here. Whatever it is sent, its setpoint stays inside the limits
/// (minus the margin) and within the velocity and acceleration limits.
class SafetyGuard {
public:
    explicit SafetyGuard(const GuardConfig& cfg);
    /// Returns false (and counts the reason) for a command it refuses outright.
    bool command(const YprDeg& target, TimeNs now);
    /// Advance the setpoint by dt towards the (clamped) target.
    void step(TimeNs now, double dt_s);
    /// The head stands at `measured` (its encoders), and nothing is streaming to it: the
    /// setpoint moves there (clamped into the safe limits), at rest, so that the next
    /// command starts from where the head is rather than from where the guard last was.
    /// A non-finite reading is ignored.
    void hold_at(const YprDeg& measured);
    const YprDeg& setpoint() const { return setpoint_; }
    const YprDeg& target() const { return target_; }
    bool watchdog_engaged() const { return watchdog_; }
    const std::map<std::string, std::uint64_t>& rejections() const { return rejected_; }
    std::uint64_t clamped() const { return clamped_; }
    const GuardConfig& config() const { return cfg_; }
    /// The limits shrunk by the margin: where the setpoint may go.
    HeadLimits safe_limits() const;

private:
    GuardConfig cfg_;
    YprDeg target_, setpoint_, velocity_;
    TimeNs last_command_ns_ = 0;
    bool have_command_ = false, watchdog_ = false;
    std::map<std::string, std::uint64_t> rejected_;
    std::uint64_t clamped_ = 0;
};

}  // namespace panoview
