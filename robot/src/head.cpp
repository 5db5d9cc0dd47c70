#include "panoview/robot/head.hpp"

#include <algorithm>
#include <cmath>

#include "panoview/core/error.hpp"

namespace panoview::robot {

namespace {

double& axis(YprDeg& o, int i) { return i == 0 ? o.yaw : i == 1 ? o.pitch : o.roll; }

void lohi(const HeadLimits& l, int i, double& lo, double& hi) {
    lo = i == 0 ? l.yaw_min : i == 1 ? l.pitch_min : l.roll_min;
    hi = i == 0 ? l.yaw_max : i == 1 ? l.pitch_max : l.roll_max;
}

bool positive_finite(const YprDeg& v) {
    return v.is_finite() && v.yaw > 0 && v.pitch > 0 && v.roll > 0;
}

}  // namespace

void GuardConfig::validate(const std::string& where) const {
    if (!limits.is_valid()) throw Error(where, "joint limits must be finite, ordered and within the angle ranges");
    if (!(margin_deg >= 0 && margin_deg < 10)) throw Error(where, "margin must be in [0, 10) degrees");
    for (int i = 0; i < 3; ++i) {
        double lo, hi;
        lohi(limits, i, lo, hi);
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
        double lo, hi;
        lohi(s, i, lo, hi);
        axis(setpoint_, i) = std::clamp(0.0, lo, hi);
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
        double lo, hi;
        lohi(s, i, lo, hi);
        const double v = std::clamp(axis(c, i), lo, hi);
        clamped |= v != axis(c, i);
        axis(c, i) = v;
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
        double lo, hi;
        lohi(s, i, lo, hi);
        axis(setpoint_, i) = std::clamp(axis(m, i), lo, hi);
        axis(velocity_, i) = 0;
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
                    const double v = axis(velocity_, i);
                    double lo, hi;
                    lohi(sl, i, lo, hi);
                    axis(target_, i) = std::clamp(axis(setpoint_, i) + v * std::abs(v) / (2 * axis(cfg_.max_accel_deg_s2, i)), lo, hi);
                }
            }
        }
        if (watchdog_ && cfg_.watchdog == GuardConfig::Watchdog::ReturnToCentre) {
            goal = {0, 0, 0};
            const HeadLimits s = safe_limits();
            for (int i = 0; i < 3; ++i) {
                double lo, hi;
                lohi(s, i, lo, hi);
                axis(goal, i) = std::clamp(0.0, lo, hi);
                axis(vmax, i) = std::min(axis(vmax, i), cfg_.return_velocity_deg_s);
            }
            target_ = goal;
        } else if (watchdog_) {
            goal = target_;
        }
    }
    const HeadLimits s = safe_limits();
    for (int i = 0; i < 3; ++i) {
        const double a = axis(cfg_.max_accel_deg_s2, i), vm = axis(vmax, i);
        double& x = axis(setpoint_, i);
        double& v = axis(velocity_, i);
        const double e = axis(goal, i) - x;
        // Fastest speed from which the discrete motion (steps of dt, braking by a*dt per
        // step) still stops at the goal without passing it: no overshoot, no snapping.
        const double adt = a * dt;
        const double v_stop = adt * (std::sqrt(0.25 + 2 * std::abs(e) / (adt * dt)) - 0.5);
        const double v_des = std::abs(e) < 1e-12 ? 0.0 : std::copysign(std::min(vm, v_stop), e);
        v += std::clamp(v_des - v, -adt, adt);
        double nx = x + v * dt;
        double lo, hi;
        lohi(s, i, lo, hi);
        if (nx < lo || nx > hi) {
            // Safety first: the setpoint never leaves the safe range, even if braking
            // has to be harder than the acceleration limit for that one step.
            nx = std::clamp(nx, lo, hi);
            v = 0;
        }
        x = nx;
    }
}

MechanicsConfig MechanicsConfig::stock() {
    MechanicsConfig m;
    m.delay_ns = 40'000'000;
    m.slew_deg_s = {60, 25, 40};  // vertical slowest: a 12 deg nod takes ~500 ms
    m.lag_tau_s = 0.05;
    return m;
}

MechanicsConfig MechanicsConfig::direct() {
    MechanicsConfig m;
    m.delay_ns = 20'000'000;
    m.slew_deg_s = {0, 0, 0};
    m.lag_tau_s = 0.03;
    return m;
}

MechanicsConfig MechanicsConfig::preset(const std::string& name) {
    if (name == "stock") return stock();
    if (name == "direct") return direct();
    throw Error("mechanics", "unknown preset '" + name + "' (stock or direct)");
}

void MechanicsConfig::validate(const std::string& where) const {
    if (delay_ns < 0 || delay_ns > 10'000'000'000) throw Error(where, "delay must be 0..10 s");
    if (!slew_deg_s.is_finite() || slew_deg_s.yaw < 0 || slew_deg_s.pitch < 0 || slew_deg_s.roll < 0)
        throw Error(where, "slew rates must be >= 0 (0 = off)");
    if (!(lag_tau_s >= 0 && lag_tau_s < 10)) throw Error(where, "lag time constant must be 0..10 s");
}

void EncoderConfig::validate(const std::string& where) const {
    if (!(rate_hz > 0 && rate_hz <= 10000)) throw Error(where, "encoder rate must be in (0, 10000] Hz");
    if (!(noise_deg >= 0 && noise_deg < 10) || !(quantum_deg >= 0 && quantum_deg < 10))
        throw Error(where, "encoder noise and quantum must be 0..10 degrees");
    if (std::abs(stamp_offset_ns) > 10'000'000'000) throw Error(where, "stamp offset must be within 10 s");
}

SimulatedHead::SimulatedHead(const GuardConfig& g, const MechanicsConfig& m, const EncoderConfig& e, TimeNs start)
    : guard_(g), mech_(m), enc_(e), now_(start), rng_(e.seed) {
    mech_.validate("mechanics");
    enc_.validate("encoders");
    slewed_ = actual_ = guard_.setpoint();
    history_.emplace_back(now_, actual_);
    next_sample_ = now_;
}

void SimulatedHead::advance_to(TimeNs t) {
    while (now_ + kStepNs <= t) step();
}

void SimulatedHead::step() {
    const double dt = kStepNs * 1e-9;
    now_ += kStepNs;
    guard_.step(now_, dt);
    setpoints_.emplace_back(now_, guard_.setpoint());
    // The pure delay: the mechanism sees the setpoint of delay_ns ago.
    YprDeg in = setpoints_.front().second;
    while (setpoints_.size() > 1 && setpoints_[1].first <= now_ - mech_.delay_ns) {
        setpoints_.pop_front();
        in = setpoints_.front().second;
    }
    if (setpoints_.front().first > now_ - mech_.delay_ns) in = slewed_;  // nothing old enough yet: stay
    for (int i = 0; i < 3; ++i) {
        const double slew = axis(mech_.slew_deg_s, i);
        double& s = axis(slewed_, i);
        const double e = axis(in, i) - s;
        s += slew > 0 ? std::clamp(e, -slew * dt, slew * dt) : e;
        double& y = axis(actual_, i);
        y += mech_.lag_tau_s > 0 ? (s - y) * std::min(1.0, dt / mech_.lag_tau_s) : (s - y);
    }
    // Slew and lag interpolate between safe setpoints, so the joints stay inside the
    // limits; the clamp below only guards against rounding.
    const HeadLimits& L = guard_.config().limits;
    actual_.yaw = std::clamp(actual_.yaw, L.yaw_min, L.yaw_max);
    actual_.pitch = std::clamp(actual_.pitch, L.pitch_min, L.pitch_max);
    actual_.roll = std::clamp(actual_.roll, L.roll_min, L.roll_max);
    history_.emplace_back(now_, actual_);
    while (history_.size() > 10'000) history_.pop_front();
    const TimeNs period = TimeNs(1e9 / enc_.rate_hz);
    while (next_sample_ <= now_) {
        YprDeg v = actual_at(next_sample_);
        std::normal_distribution<double> noise(0, enc_.noise_deg);
        for (int i = 0; i < 3; ++i) {
            double& x = axis(v, i);
            if (enc_.noise_deg > 0) x += noise(rng_);
            if (enc_.quantum_deg > 0) x = std::round(x / enc_.quantum_deg) * enc_.quantum_deg;
        }
        samples_.push_back({next_sample_ + enc_.stamp_offset_ns, v});
        next_sample_ += period;
    }
}

YprDeg SimulatedHead::actual_at(TimeNs t) const {
    return interpolate_at(history_.begin(), history_.end(), t, [](const auto& h) { return h.first; },
                          [](const auto& h) { return h.second; });
}

std::vector<EncoderSample> SimulatedHead::take_encoder_samples() {
    std::vector<EncoderSample> out;
    out.swap(samples_);
    return out;
}

}  // namespace panoview::robot
