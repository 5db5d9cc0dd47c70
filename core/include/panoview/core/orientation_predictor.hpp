#pragma once
// Where the head will be when the picture reaches the eyes (docs/latency.md, "Prediction").
// A compositor that renders the pose it sampled shows it one sample-to-photon time late:
// a head turning at 100 deg/s is drawn 2 deg behind after 20 ms. Every VR runtime renders
// for the predicted photon time instead; this is that predictor, for orientation only
// (the operator's view turns; it does not translate).
//
// Constant angular velocity, fitted by least squares over the samples of a short window
// (their rotation vectors relative to the newest sample, against time), so one noisy
// sample does not swing it; extrapolated from the newest sample, never further than a
// bound, never faster than a head turns. Anything odd (a non-finite sample, time going
// backwards, a long gap) restarts the fit: prediction falls back to the newest sample.
#include <cstddef>
#include <deque>

#include "panoview/core/clock.hpp"
#include "panoview/core/orientation.hpp"

namespace panoview {

struct PredictorConfig {
    TimeNs window_ns = 60'000'000;       ///< samples this much older than the newest fit the velocity
    TimeNs max_horizon_ns = 60'000'000;  ///< never predicts further ahead than this
    double max_rate_deg_s = 600.0;       ///< a fitted speed beyond this is scaled down to it
    TimeNs max_gap_ns = 100'000'000;     ///< a gap this long between samples restarts the fit
};

class OrientationPredictor {
public:
    explicit OrientationPredictor(PredictorConfig cfg = {});

    /// A sample at t_ns. A non-finite one is ignored and restarts the fit; one at or before
    /// the newest sample's time, or after a gap longer than max_gap_ns, restarts the fit
    /// with itself as the first sample.
    void observe(TimeNs t_ns, const YprDeg& ypr);

    /// The orientation at t_ns: extrapolated from the newest sample at the fitted angular
    /// velocity, the horizon clamped to [0, max_horizon_ns]; the newest sample itself
    /// while fewer than two samples fit; {0, 0, 0} before any.
    YprDeg predict(TimeNs t_ns) const;

    /// The fitted angular velocity, world frame, deg/s (zero while fewer than two samples).
    Vec3 angular_velocity_deg_s() const { return omega_deg_s_; }
    std::size_t samples() const { return samples_.size(); }
    void reset();

private:
    struct Sample {
        TimeNs t_ns;
        Mat3 R_world_head;
    };
    void fit();

    PredictorConfig cfg_;
    std::deque<Sample> samples_;
    Vec3 omega_deg_s_ = Vec3::Zero();
};

}  // namespace panoview
