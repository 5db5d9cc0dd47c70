#include "panoview/core/orientation_predictor.hpp"

#include <algorithm>
#include <cmath>

namespace panoview {

namespace {
// Rotation vector (axis times angle, radians) of a rotation matrix.
Vec3 log_so3(const Mat3& R) {
    const Eigen::AngleAxisd aa(R);
    return aa.axis() * aa.angle();
}
}  // namespace

OrientationPredictor::OrientationPredictor(PredictorConfig cfg) : cfg_(cfg) {
    cfg_.window_ns = std::max<TimeNs>(cfg_.window_ns, 0);
    cfg_.max_horizon_ns = std::max<TimeNs>(cfg_.max_horizon_ns, 0);
    if (!(cfg_.max_rate_deg_s >= 0)) cfg_.max_rate_deg_s = 0;
}

void OrientationPredictor::reset() {
    samples_.clear();
    omega_deg_s_.setZero();
}

void OrientationPredictor::observe(TimeNs t_ns, const YprDeg& ypr) {
    if (!ypr.is_finite()) {
        reset();
        return;
    }
    if (!samples_.empty() && (t_ns <= samples_.back().t_ns || t_ns - samples_.back().t_ns > cfg_.max_gap_ns)) reset();
    samples_.push_back({t_ns, rotation_from_ypr(ypr)});
    while (samples_.size() > 2 && t_ns - samples_.front().t_ns > cfg_.window_ns) samples_.pop_front();
    fit();
}

void OrientationPredictor::fit() {
    omega_deg_s_.setZero();
    const std::size_t n = samples_.size();
    if (n < 2) return;
    // phi_i = log(R_i R_newest^T) ~ omega (t_i - t_newest): the world-frame rotation from the
    // newest sample to sample i. Least squares with an intercept: the slope is the velocity,
    // from running sums (no storage: this runs every display frame).
    const Sample& last = samples_.back();
    double st = 0, stt = 0;
    Vec3 sp = Vec3::Zero(), stp = Vec3::Zero();
    for (const auto& s : samples_) {
        const double t = double(s.t_ns - last.t_ns) * 1e-9;
        const Vec3 phi = log_so3(s.R_world_head * last.R_world_head.transpose());
        st += t;
        stt += t * t;
        sp += phi;
        stp += t * phi;
    }
    const double dn = double(n);
    stt -= st * st / dn;  // sum of (t - mean t)^2
    stp -= st * sp / dn;  // sum of (t - mean t) (phi - mean phi)
    if (!(stt > 0)) return;
    Vec3 omega = rad_to_deg(1.0) * stp / stt;
    const double rate = omega.norm();
    if (!std::isfinite(rate)) return;
    if (rate > cfg_.max_rate_deg_s) omega *= cfg_.max_rate_deg_s / rate;
    omega_deg_s_ = omega;
}

YprDeg OrientationPredictor::predict(TimeNs t_ns) const {
    if (samples_.empty()) return {};
    const Sample& last = samples_.back();
    const TimeNs h_ns = std::clamp<TimeNs>(t_ns - last.t_ns, 0, cfg_.max_horizon_ns);
    const Vec3 phi = deg_to_rad(1.0) * omega_deg_s_ * (double(h_ns) * 1e-9);
    const double angle = phi.norm();
    if (angle == 0) return ypr_from_rotation(last.R_world_head);
    const Mat3 step = Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
    return ypr_from_rotation(step * last.R_world_head);
}

}  // namespace panoview
