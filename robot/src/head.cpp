#include "panoview/robot/head.hpp"

#include <algorithm>
#include <cmath>

#include "panoview/core/error.hpp"

namespace panoview::robot {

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
        const double slew = mech_.slew_deg_s.axis(i);
        double& s = slewed_.axis(i);
        const double e = in.axis(i) - s;
        s += slew > 0 ? std::clamp(e, -slew * dt, slew * dt) : e;
        double& y = actual_.axis(i);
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
            double& x = v.axis(i);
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
