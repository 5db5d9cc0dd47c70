#include "panoview/operator/pose_source.hpp"

#include "panoview/core/depth.hpp"

#include <algorithm>
#include <cmath>

#include "panoview/core/error.hpp"

namespace panoview::op {

ScriptedMotion::ScriptedMotion(Kind kind, double amplitude, double period, TimeNs start)
    : kind_(kind), amplitude_(amplitude), period_(period), start_(start) {
    if (!(std::isfinite(amplitude) && std::abs(amplitude) <= 90)) throw Error("scripted motion", "amplitude must be within 90 deg");
    if (!(period > 0.05 && period < 3600)) throw Error("scripted motion", "period must be in (0.05, 3600) s");
}

ScriptedMotion::Kind ScriptedMotion::parse_kind(const std::string& s) {
    if (s == "still") return Kind::Still;
    if (s == "horizontal") return Kind::Horizontal;
    if (s == "vertical") return Kind::Vertical;
    if (s == "freeform") return Kind::Freeform;
    if (s == "step") return Kind::Step;
    throw Error("motion", "unknown motion '" + s + "' (still, horizontal, vertical, freeform, step)");
}

std::string ScriptedMotion::name() const {
    const char* k[] = {"still", "horizontal", "vertical", "freeform", "step"};
    return std::string(k[int(kind_)]) + (kind_ == Kind::Step ? " turns" : " sweep");
}

Vec3 ScriptedMotion::position(TimeNs now) {
    if (sway_m_ == 0) return Vec3::Zero();
    return seated_sway_m(double(now - start_) * 1e-9, sway_m_);
}

YprDeg ScriptedMotion::sample(TimeNs now) {
    const double t = double(now - start_) * 1e-9, w = 2 * kPi / period_;
    switch (kind_) {
        case Kind::Still: return {0, 0, 0};
        case Kind::Horizontal: return {amplitude_ * std::sin(w * t), 0, 0};
        case Kind::Vertical: return {0, 0.6 * amplitude_ * std::sin(w * t), 0};
        case Kind::Freeform: return {amplitude_ * std::sin(w * t), 0.6 * amplitude_ * std::sin(w * t / 1.7), 0};
        case Kind::Step: {
            if (t < 0) return {0, 0, 0};
            const double ramp = std::min(kStepTurnS, period_ / 4);
            auto smooth = [](double x) {
                x = std::clamp(x, 0.0, 1.0);
                return x * x * (3 - 2 * x);
            };
            const double ph = std::fmod(t, period_);
            const double at = ph >= period_ / 2 ? smooth((ph - period_ / 2) / ramp)   // turning out
                                                : (t >= period_ ? 1 - smooth(ph / ramp) : 0.0);  // back
            return {amplitude_ * at, 0, 0};
        }
    }
    return {};
}

void DeskPose::drag(double dx, double dy) {
    if (!std::isfinite(dx) || !std::isfinite(dy)) return;
    pose_.yaw = std::remainder(pose_.yaw - 0.15 * dx, 360.0);  // drag right: look right
    pose_.pitch = std::clamp(pose_.pitch - 0.15 * dy, -89.0, 89.0);
}

void DeskPose::key(int k) {
    // GLFW key codes: 262 right, 263 left, 264 down, 265 up.
    if (k == 262) drag(5 / 0.15, 0);
    if (k == 263) drag(-5 / 0.15, 0);
    if (k == 264) drag(0, 5 / 0.15);
    if (k == 265) drag(0, -5 / 0.15);
}

TrackPose::TrackPose(const std::filesystem::path& csv, TimeNs start)
    : file_(csv.string()), start_(start), track_(io::OrientationTrack::load(csv)) {}

YprDeg TrackPose::sample(TimeNs now) { return track_.at(now - start_); }

}  // namespace panoview::op
