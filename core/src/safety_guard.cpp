#include "panoview/core/safety_guard.hpp"

#include <algorithm>
#include <cmath>

#include "panoview/core/error.hpp"

namespace panoview {

namespace {
bool positive_finite(const YprDeg& v) { return v.is_finite() && v.yaw > 0 && v.pitch > 0 && v.roll > 0; }
}  // namespace

void GuardConfig::validate(const std::string& where) const {
    if (!limits.is_valid()) throw Error(where, "joint limits must be finite, ordered and within the angle ranges");
    if (!(margin_deg >= 0 && margin_deg < 10)) throw Error(where, "margin must be in [0, 10) degrees");
    for (int i = 0; i < 3; ++i) {
        const auto [lo, hi] = limits.axis_range(i);
        if (hi - lo < 2 * margin_deg) throw Error(where, "margin leaves no room between the limits");
    }
    if (!positive_finite(max_velocity_deg_s) || !positive_finite(max_accel_deg_s2))
        throw Error(where, "velocity and acceleration limits must be positive");
    if (watchdog_ns <= 0) throw Error(where, "watchdog timeout must be positive");
    if (!(return_velocity_deg_s > 0 && std::isfinite(return_velocity_deg_s)))
        throw Error(where, "return velocity must be positive");
}

HeadLimits SafetyGuard::safe_limits() const {
    const HeadLimits& l = cfg_.limits;
    const double m = cfg_.margin_deg;
    return {l.yaw_min + m, l.yaw_max - m, l.pitch_min + m, l.pitch_max - m, l.roll_min + m, l.roll_max - m};
}

SafetyGuard::SafetyGuard(const GuardConfig& cfg) : cfg_(cfg) {
    cfg_.validate("safety guard");
    // Start at the centre of the safe range (0 for a range that contains it).
    const HeadLimits s = safe_limits();
    for (int i = 0; i < 3; ++i) {
        const auto [lo, hi] = s.axis_range(i);
        setpoint_.axis(i) = std::clamp(0.0, lo, hi);
    }
    target_ = setpoint_;
}

bool SafetyGuard::command(const YprDeg& t, TimeNs now) {
    if (!t.is_finite()) {
        ++rejected_["non-finite"];
        return false;
    }
    if (std::abs(t.yaw) > 180 || std::abs(t.pitch) > 90 || std::abs(t.roll) > 180) {
        ++rejected_["outside the angle ranges"];
        return false;
    }
    if (have_command_ && now < last_command_ns_) {
        ++rejected_["older than the last command"];
        return false;
    }
    const HeadLimits s = safe_limits();
    YprDeg c = t;
    bool clamped = false;
    for (int i = 0; i < 3; ++i) {
        const auto [lo, hi] = s.axis_range(i);
        const double v = std::clamp(c.axis(i), lo, hi);
        clamped |= v != c.axis(i);
        c.axis(i) = v;
    }
    clamped_ += clamped;
    target_ = c;
    last_command_ns_ = now;
    have_command_ = true;
    watchdog_ = false;
    return true;
}

void SafetyGuard::hold_at(const YprDeg& measured) {
    if (!measured.is_finite()) return;
    const HeadLimits s = safe_limits();
    YprDeg m = measured;
    for (int i = 0; i < 3; ++i) {
        const auto [lo, hi] = s.axis_range(i);
        setpoint_.axis(i) = std::clamp(m.axis(i), lo, hi);
        velocity_.axis(i) = 0;
    }
    // Without a live command, the target is where the head stands (nothing to move to).
    if (!have_command_ || watchdog_) target_ = setpoint_;
}

void SafetyGuard::step(TimeNs now, double dt) {
    if (!(dt > 0)) return;
    YprDeg goal = target_;
    YprDeg vmax = cfg_.max_velocity_deg_s;
    // The watchdog: commands stopped arriving. Hold where we are, or drift back to centre.
    if (!have_command_ || now - last_command_ns_ > cfg_.watchdog_ns) {
        if (have_command_ && !watchdog_) {
            watchdog_ = true;
            // Hold: brake at the acceleration limit and stay where the head comes to rest.
            if (cfg_.watchdog == GuardConfig::Watchdog::Hold) {
                const HeadLimits sl = safe_limits();
                for (int i = 0; i < 3; ++i) {
                    const double v = velocity_.axis(i);
                    const auto [lo, hi] = sl.axis_range(i);
                    target_.axis(i) = std::clamp(setpoint_.axis(i) + v * std::abs(v) / (2 * cfg_.max_accel_deg_s2.axis(i)), lo, hi);
                }
            }
        }
        if (watchdog_ && cfg_.watchdog == GuardConfig::Watchdog::ReturnToCentre) {
            goal = {0, 0, 0};
            const HeadLimits s = safe_limits();
            for (int i = 0; i < 3; ++i) {
                const auto [lo, hi] = s.axis_range(i);
                goal.axis(i) = std::clamp(0.0, lo, hi);
                vmax.axis(i) = std::min(vmax.axis(i), cfg_.return_velocity_deg_s);
            }
            target_ = goal;
        } else if (watchdog_) {
            goal = target_;
        }
    }
    const HeadLimits s = safe_limits();
    for (int i = 0; i < 3; ++i) {
        const double a = cfg_.max_accel_deg_s2.axis(i), vm = vmax.axis(i);
        double& x = setpoint_.axis(i);
        double& v = velocity_.axis(i);
        const double e = goal.axis(i) - x;
        // Fastest speed from which the discrete motion (steps of dt, braking by a*dt per
        // step) still stops at the goal without passing it: no overshoot, no snapping.
        const double adt = a * dt;
        const double v_stop = adt * (std::sqrt(0.25 + 2 * std::abs(e) / (adt * dt)) - 0.5);
        const double v_des = std::abs(e) < 1e-12 ? 0.0 : std::copysign(std::min(vm, v_stop), e);
        v += std::clamp(v_des - v, -adt, adt);
        double nx = x + v * dt;
        const auto [lo, hi] = s.axis_range(i);
        if (nx < lo || nx > hi) {
            // Safety first: the setpoint never leaves the safe range, even if braking
            // has to be harder than the acceleration limit for that one step.
            nx = std::clamp(nx, lo, hi);
            v = 0;
        }
        x = nx;
    }
}

}  // namespace panoview
