#pragma once
// The simulated robot head: the safety guard that every command passes (core's), a
// mechanical response model, and encoders. Pure C++ on a simulated clock (deterministic for a seed).
//
// Axes and angles follow docs/frames.md; all per-axis vectors are (yaw, pitch, roll), deg.
#include <cstdint>
#include <deque>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "panoview/core/clock.hpp"
#include "panoview/core/head_limits.hpp"
#include "panoview/core/safety_guard.hpp"

namespace panoview::robot {

// The guard is core's (it is pure, and the operator uses it too); the head's users see it here.
using panoview::GuardConfig;
using panoview::SafetyGuard;

/// How the joints follow the guarded setpoint: a pure delay, a slew-rate limit per axis
/// (0 = off) and a first-order lag.
struct MechanicsConfig {
    TimeNs delay_ns = 0;
    YprDeg slew_deg_s{0, 0, 0};
    double lag_tau_s = 0;
    /// The iCub's stock position controller: slew-rate limited, slowest vertically (the
    /// paper saw up to 500 ms of delay on the vertical axis).
    static MechanicsConfig stock();
    /// The direct position controller the paper used: slew limiter off.
    static MechanicsConfig direct();
    static MechanicsConfig preset(const std::string& name);  ///< "stock" or "direct"
    void validate(const std::string& where) const;
};

struct EncoderConfig {
    double rate_hz = 100;
    double noise_deg = 0;        ///< Gaussian standard deviation
    double quantum_deg = 0;      ///< quantisation step (0 = none)
    TimeNs stamp_offset_ns = 0;  ///< added to every stamp (camera/encoder clock misalignment)
    std::uint64_t seed = 1;
    void validate(const std::string& where) const;
};

struct EncoderSample {
    TimeNs time_ns;
    YprDeg ypr;
};

class SimulatedHead {
public:
    SimulatedHead(const GuardConfig& g, const MechanicsConfig& m, const EncoderConfig& e, TimeNs start_ns);
    bool command(const YprDeg& target, TimeNs now) { return guard_.command(target, now); }
    /// Integrate (1 ms steps) up to `now`; encoder samples due meanwhile are queued.
    void advance_to(TimeNs now);
    TimeNs now_ns() const { return now_; }
    /// True joint orientation at time t (interpolated; t within the last 10 s).
    YprDeg actual_at(TimeNs t) const;
    YprDeg actual() const { return actual_; }
    std::vector<EncoderSample> take_encoder_samples();
    const SafetyGuard& guard() const { return guard_; }

private:
    static constexpr TimeNs kStepNs = 1'000'000;
    void step();
    SafetyGuard guard_;
    MechanicsConfig mech_;
    EncoderConfig enc_;
    TimeNs now_;
    YprDeg slewed_, actual_;
    std::deque<std::pair<TimeNs, YprDeg>> setpoints_;  ///< for the pure delay
    std::deque<std::pair<TimeNs, YprDeg>> history_;    ///< actual, for interpolation
    TimeNs next_sample_;
    std::mt19937_64 rng_;
    std::vector<EncoderSample> samples_;
};

}  // namespace panoview::robot
