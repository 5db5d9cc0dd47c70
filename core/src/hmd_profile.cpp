#include "panoview/core/hmd_profile.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "panoview/core/error.hpp"

namespace panoview {

namespace {

double radial_scale(const HmdProfile& h, double r) {
    const auto& k = h.distortion_k;
    return k[3] + r * (k[2] + r * (k[1] + r * k[0]));
}

// Panel metres relative to the lens centre, y up.
Vec2 panel_m_from_px(const HmdProfile& h, Eye eye, const Vec2& px) {
    const double sx = h.viewport_width_m / h.eye_width_px;
    const double sy = h.viewport_height_m / h.eye_height_px;
    const Vec2& c = h.lens[static_cast<int>(eye)].centre_m;
    return {px.x() * sx - c.x(), c.y() - px.y() * sy};
}

}  // namespace

bool HmdProfile::has_distortion() const {
    return distortion_k[0] != 0 || distortion_k[1] != 0 || distortion_k[2] != 0 ||
           distortion_k[3] != 1;
}

bool HmdProfile::has_aberration() const {
    return aberration[0] != aberration[1] || aberration[2] != aberration[1];
}

void HmdProfile::validate(const std::string& where) const {
    if (eye_width_px <= 0 || eye_height_px <= 0 || eye_width_px > 8192 || eye_height_px > 8192)
        throw Error(where, "eye resolution " + std::to_string(eye_width_px) + "x" +
                               std::to_string(eye_height_px) + " is outside 1..8192");
    if (!(refresh_hz > 0 && refresh_hz <= 1000)) throw Error(where, "refresh_hz must be in (0, 1000]");
    for (double v : {viewport_width_m, viewport_height_m, eye_to_screen_m, warp_scale_m})
        if (!(std::isfinite(v) && v > 0))
            throw Error(where, "screen sizes, eye_to_screen_m and warp scale must be positive");
    for (double v : distortion_k)
        if (!std::isfinite(v)) throw Error(where, "distortion_k contains NaN or inf");
    for (double v : aberration)
        if (!(std::isfinite(v) && v > 0)) throw Error(where, "aberration scales must be positive");
    for (const auto& l : lens)
        if (!l.centre_m.allFinite()) throw Error(where, "lens centre is not finite");
    for (const auto& c : eye_calibration)
        if (!c.is_finite()) throw Error(where, "eye calibration contains NaN or inf");
    if (std::abs(radial_scale(*this, 0.0)) < 1e-6)
        throw Error(where, "distortion_k[3] (the scale at the lens centre) must not be zero");
}

HmdProfile make_hmd_profile(const HmdDescription& d, const std::string& where) {
    HmdProfile h;
    h.name = d.name;
    h.source = d.source;
    h.eye_width_px = d.eye_width_px;
    h.eye_height_px = d.eye_height_px;
    h.refresh_hz = d.refresh_hz;
    h.viewport_width_m = d.screen_width_m / 2;
    h.viewport_height_m = d.screen_height_m;
    h.eye_to_screen_m = d.eye_to_screen_m;
    // The lens height is measured from the panel's bottom edge, as OpenHMD reports it; the
    // profile's lens centres from each eye's top-left corner.
    const double vpos = d.lens_vertical_position_m.value_or(d.screen_height_m / 2);
    h.lens[0].centre_m = {h.viewport_width_m - d.lens_separation_m / 2, d.screen_height_m - vpos};
    h.lens[1].centre_m = {d.lens_separation_m / 2, d.screen_height_m - vpos};
    // OpenHMD's examples normalise the radius by the larger of the two lens-centre x
    // offsets, so that r = 1 at the nasal edge.
    h.warp_scale_m = d.warp_scale_m.value_or(std::max(h.lens[0].centre_m.x(), h.lens[1].centre_m.x()));
    h.distortion_k = d.distortion_k;
    h.aberration = d.aberration;
    h.eye_calibration = d.eye_calibration;
    if (!(std::isfinite(d.screen_width_m) && d.screen_width_m > 0 && std::isfinite(d.screen_height_m) && d.screen_height_m > 0))
        throw Error(where, "screen size " + std::to_string(d.screen_width_m) + " x " + std::to_string(d.screen_height_m) +
                               " m must be positive");
    if (!(std::isfinite(d.lens_separation_m) && d.lens_separation_m > 0 && d.lens_separation_m < d.screen_width_m))
        throw Error(where, "lens separation " + std::to_string(d.lens_separation_m) + " m must lie inside the panel's width");
    if (!(std::isfinite(vpos) && vpos > 0 && vpos < d.screen_height_m))
        throw Error(where, "lens vertical position " + std::to_string(vpos) + " m must lie inside the panel's height");
    h.validate(where);
    return h;
}

HmdProfile HmdProfile::pinhole(int width, int height, double f_px, double cx, double cy,
                               double refresh_hz) {
    // Any pixel pitch works for a pinhole; 1 um keeps numbers readable.
    const double pitch = 1e-6;
    HmdProfile h;
    h.name = "pinhole";
    h.source = "derived from camera intrinsics";
    h.eye_width_px = width;
    h.eye_height_px = height;
    h.refresh_hz = refresh_hz;
    h.viewport_width_m = width * pitch;
    h.viewport_height_m = height * pitch;
    h.eye_to_screen_m = f_px * pitch;
    h.warp_scale_m = 0.5 * width * pitch;
    // OpenCV puts pixel centres at integers; panel coordinates at +0.5.
    for (auto& l : h.lens) l.centre_m = {(cx + 0.5) * pitch, (cy + 0.5) * pitch};
    return h;
}

Vec2 lens_tangent(const HmdProfile& h, Eye eye, const Vec2& panel_px, int channel) {
    const Vec2 r = panel_m_from_px(h, eye, panel_px) / h.warp_scale_m;
    const Vec2 rd = r * (radial_scale(h, r.norm()) * h.aberration[channel]);
    return rd * (h.warp_scale_m / h.eye_to_screen_m);
}

std::optional<Vec2> lens_panel_from_tangent(const HmdProfile& h, Eye eye, const Vec2& t, int channel) {
    // Radial problem: find r >= 0 with r * scale(r) * a = rho.
    const Vec2 rd = t * (h.eye_to_screen_m / h.warp_scale_m) / h.aberration[channel];
    const double rho = rd.norm();
    double r = rho / radial_scale(h, 0.0);
    if (rho > 0) {
        for (int i = 0; i < 50; ++i) {
            const auto& k = h.distortion_k;
            const double f = r * radial_scale(h, r) - rho;
            const double df = k[3] + r * (2 * k[2] + r * (3 * k[1] + r * 4 * k[0]));
            if (df <= 1e-9) return std::nullopt;  // left the monotonic range
            const double step = f / df;
            r -= step;
            if (r < 0) r = 0;
            if (std::abs(step) < 1e-14) break;
        }
        if (std::abs(r * radial_scale(h, r) - rho) > 1e-9) return std::nullopt;
    }
    const Vec2 r_vec = rho > 0 ? Vec2(rd * (r / rho)) : Vec2(0, 0);
    const Vec2 m = r_vec * h.warp_scale_m;
    const Vec2& c = h.lens[static_cast<int>(eye)].centre_m;
    const double sx = h.viewport_width_m / h.eye_width_px;
    const double sy = h.viewport_height_m / h.eye_height_px;
    return Vec2{(m.x() + c.x()) / sx, (c.y() - m.y()) / sy};
}

Vec3 eye_ray_from_tangent(const Vec2& t) { return Vec3(1.0, -t.x(), t.y()).normalized(); }

}  // namespace panoview
