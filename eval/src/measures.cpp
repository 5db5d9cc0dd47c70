#include "panoview/eval/measures.hpp"

#include "panoview/core/depth.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "panoview/core/error.hpp"
#include "panoview/core/panorama_geometry.hpp"

namespace panoview::eval {

YprDeg sample_at(const Track& s, TimeNs t) {
    if (s.empty()) throw Error("eval", "sample_at: an empty track");
    return interpolate_at(s.begin(), s.end(), t, [](const PoseSample& x) { return x.t; },
                          [](const PoseSample& x) { return x.ypr; });
}

BetaOff beta_off(const YprDeg& shown, const YprDeg& truth) {
    return {std::remainder(shown.yaw - truth.yaw, 360.0), shown.pitch - truth.pitch, rotation_angle_deg(shown, truth)};
}

double beta_with_parallax(const CameraModel& cam, const YprDeg& truth, const YprDeg& shown, const YprDeg& hmd,
                          bool direct, double radius_m, double depth_m, const Vec3& head_position_m) {
    const Vec3 t = cam.extrinsics.t_head_eye_m;
    const Vec3 axis = rotation_from_ypr(cam.extrinsics.R_head_eye_deg) * Vec3(1, 0, 0);
    const Mat3 Rt = rotation_from_ypr(truth), Rh = rotation_from_ypr(hmd);
    const Vec3 eye_now = Rh * t - t + head_position_m;
    const Vec3 u = Rt * axis;
    const Vec3 belongs = depth_m > 0 ? Vec3(Rt * t - t + depth_m * u - eye_now) : u;
    Vec3 drawn;
    if (direct) {
        drawn = Rh * axis;  // head-locked, straight along the eye's axis
    } else {
        // Spliced from the stamped pose onto the sphere, viewed from the eye now.
        const Mat3 Rs = rotation_from_ypr(shown);
        drawn = radius_m * sphere_direction(Rs * t - t, Rs * axis, radius_m) - eye_now;
    }
    return rad_to_deg(angle_between(drawn, belongs));
}

double beta_with_depth(const CameraModel& cam, const YprDeg& truth, const YprDeg& shown, const YprDeg& hmd,
                       double radius_m, double depth_m, double estimated_m, const Vec3& head_position_m) {
    if (!(estimated_m > 0)) return beta_with_parallax(cam, truth, shown, hmd, false, radius_m, depth_m, head_position_m);
    const Vec3 t = cam.extrinsics.t_head_eye_m;
    const Vec3 axis = rotation_from_ypr(cam.extrinsics.R_head_eye_deg) * Vec3(1, 0, 0);
    const Mat3 Rt = rotation_from_ypr(truth), Rh = rotation_from_ypr(hmd), Rs = rotation_from_ypr(shown);
    const Vec3 eye_now = Rh * t - t + head_position_m;
    const Vec3 belongs = depth_m > 0 ? Vec3(Rt * t - t + depth_m * (Rt * axis) - eye_now) : Vec3(Rt * axis);
    // The splice takes the pixel's range along the ray of the camera where the stamp says
    // it was: the point goes that far from there.
    const Vec3 drawn = Rs * t - t + estimated_m * (Rs * axis) - eye_now;
    return rad_to_deg(angle_between(drawn, belongs));
}

Vec3 head_sway_m(double t_s) { return seated_sway_m(t_s, 0.10); }

TimeNs look_back_ns(const Track& hmd, TimeNs t, const YprDeg& looks, double tolerance_deg, TimeNs step_ns,
                    TimeNs horizon_ns) {
    if (hmd.empty() || step_ns <= 0) throw Error("eval", "look_back_ns: an empty track or a step of 0");
    TimeNs best_t = t;
    double best = 1e9;
    for (TimeNs s = t; s >= std::max(t - horizon_ns, hmd.front().t); s -= step_ns) {
        const double a = rotation_angle_deg(sample_at(hmd, s), looks);
        if (a < best) {
            best = a;
            best_t = s;
        }
        if (a < tolerance_deg) break;
    }
    return t - best_t;
}

Signature signature(const Image& rgba) {
    Signature sig{};
    const int ew = rgba.width / 2, eh = rgba.height;
    if (ew < 32 || eh < 32 || rgba.format != PixelFormat::Rgba8) throw Error("eval", "signature: expected an RGBA side-by-side picture");
    const int x0 = ew / 4, y0 = eh / 4, bw = std::max(1, ew / 32), bh = std::max(1, eh / 32);
    for (int by = 0; by < 16; ++by)
        for (int bx = 0; bx < 16; ++bx) {
            double sum = 0;
            for (int y = y0 + by * bh; y < y0 + (by + 1) * bh; ++y) {
                const std::uint8_t* row = rgba.pixels.data() + (std::size_t(y) * rgba.width + x0 + bx * bw) * 4;
                for (int x = 0; x < bw; ++x) sum += 0.299 * row[4 * x] + 0.587 * row[4 * x + 1] + 0.114 * row[4 * x + 2];
            }
            sig[std::size_t(by * 16 + bx)] = float(sum / (bw * bh));
        }
    return sig;
}

double signature_diff(const Signature& a, const Signature& b) {
    double d = 0;
    for (std::size_t i = 0; i < a.size(); ++i) d += std::abs(a[i] - b[i]);
    return d / double(a.size());
}

FilmResult film(const std::vector<View>& views, const std::vector<YprDeg>& hmd_at, TimeNs t0) {
    constexpr std::size_t kStill = 30;  // film frames at rest before an onset: half a second
    FilmResult res;
    std::vector<const Signature*> shown;
    std::size_t v = 0;
    for (std::size_t k = 0; k < hmd_at.size(); ++k) {
        const TimeNs t = t0 + TimeNs(k) * kFilmFrameNs;
        while (v + 1 < views.size() && views[v + 1].t <= t) ++v;
        shown.push_back(views.empty() || views[v].t > t ? nullptr : &views[v].sig);
    }
    std::size_t still = 0;
    for (std::size_t k = 1; k < hmd_at.size(); ++k) {
        if (rotation_angle_deg(hmd_at[k], hmd_at[k - 1]) < 0.01) {
            ++still;
            continue;
        }
        if (still < kStill) {
            still = 0;
            continue;
        }
        const std::size_t rest = k - 1;
        still = 0;
        std::size_t onset = k;
        while (onset < hmd_at.size() && rotation_angle_deg(hmd_at[onset], hmd_at[rest]) < 0.5) ++onset;
        if (onset >= hmd_at.size() || !shown[rest]) continue;
        double settled = 0;  // the picture's own change over the still half second
        for (std::size_t j = rest - kStill + 1; j <= rest; ++j)
            if (shown[j] && shown[j - 1]) settled = std::max(settled, signature_diff(*shown[j], *shown[j - 1]));
        // Panoramic pictures shimmer a little at rest (frames keep arriving, each placed by
        // its own slightly noisy encoder stamp); a robot still turning changes them far more.
        if (settled > 4.0) {
            ++res.discarded;
            continue;
        }
        const double threshold = std::max(2.0, 3 * settled);
        for (std::size_t j = onset; j < std::min(hmd_at.size(), onset + 180); ++j)
            if (shown[j] && signature_diff(*shown[j], *shown[rest]) > threshold) {
                res.latency_ms.push_back(double(j - onset) * 1000.0 / 60.0);
                break;
            }
    }
    return res;
}

std::vector<double> fill_episodes_ms(const std::vector<std::pair<TimeNs, bool>>& covered) {
    std::vector<double> out;
    std::optional<TimeNs> unseen_since;
    for (const auto& [t, c] : covered) {
        if (!c) {
            if (!unseen_since) unseen_since = t;
        } else if (unseen_since) {
            out.push_back(ns_to_ms(t - *unseen_since));
            unseen_since.reset();
        }
    }
    return out;
}

double quantile(std::vector<double> v, double q) {
    if (v.empty()) throw Error("eval", "quantile of no values");
    if (!(q >= 0 && q <= 1)) throw Error("eval", "quantile must be in [0, 1]");
    std::sort(v.begin(), v.end());
    const double pos = q * double(v.size() - 1);
    const std::size_t i = std::size_t(pos);
    if (i + 1 >= v.size()) return v.back();
    return v[i] + (pos - double(i)) * (v[i + 1] - v[i]);
}

SignedRange signed_range(const std::vector<double>& v) {
    SignedRange r;
    r.n = v.size();
    if (v.empty()) return r;
    r.p2_5 = quantile(v, 0.025);
    r.p97_5 = quantile(v, 0.975);
    r.min = *std::min_element(v.begin(), v.end());
    r.max = *std::max_element(v.begin(), v.end());
    return r;
}

Stat stat(const std::vector<double>& v) {
    Stat s;
    s.n = v.size();
    if (v.empty()) return s;
    s.min = *std::min_element(v.begin(), v.end());
    s.max = *std::max_element(v.begin(), v.end());
    double sum = 0, sq = 0;
    for (double x : v) {
        sum += x;
        sq += x * x;
    }
    s.mean = sum / double(v.size());
    s.rms = std::sqrt(sq / double(v.size()));
    s.sd = std::sqrt(std::max(0.0, sq / double(v.size()) - s.mean * s.mean));
    return s;
}

}  // namespace panoview::eval
