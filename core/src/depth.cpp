#include "panoview/core/depth.hpp"

#include <algorithm>
#include <cmath>

#include "panoview/core/error.hpp"

namespace panoview {

const char* depth_mode_name(DepthMode m) {
    switch (m) {
        case DepthMode::Off: return "off";
        case DepthMode::Stereo: return "stereo";
        case DepthMode::True: return "true";
    }
    return "?";
}

DepthMode parse_depth_mode(const std::string& s) {
    if (s == "off") return DepthMode::Off;
    if (s == "stereo") return DepthMode::Stereo;
    if (s == "true") return DepthMode::True;
    throw Error("depth", "unknown depth mode '" + s + "' (off, stereo or true)");
}

std::size_t DepthImage::known() const {
    return std::size_t(std::count_if(range_mm.begin(), range_mm.end(), [](std::uint16_t v) { return v != kUnknown; }));
}

int depth_downscale(const DepthImage& d, int image_w, int image_h) {
    if (d.width <= 0 || d.height <= 0 || d.width > DepthImage::kMaxSide || d.height > DepthImage::kMaxSide) return 0;
    if (d.range_mm.size() != std::size_t(d.width) * std::size_t(d.height)) return 0;
    for (int f : {1, 2, 4})
        if (d.width * f == image_w && d.height * f == image_h) return f;
    return 0;
}

std::string depth_image_problem(const DepthImage& d, int image_w, int image_h) {
    if (d.width <= 0 || d.height <= 0 || d.width > DepthImage::kMaxSide || d.height > DepthImage::kMaxSide)
        return "depth image of " + std::to_string(d.width) + "x" + std::to_string(d.height) + " pixels";
    if (d.range_mm.size() != std::size_t(d.width) * std::size_t(d.height))
        return "depth image holds " + std::to_string(d.range_mm.size()) + " values for " + std::to_string(d.width) +
               "x" + std::to_string(d.height) + " pixels";
    if (depth_downscale(d, image_w, image_h) == 0)
        return "depth image of " + std::to_string(d.width) + "x" + std::to_string(d.height) + " does not divide the " +
               std::to_string(image_w) + "x" + std::to_string(image_h) + " image by 1, 2 or 4";
    return {};
}

std::uint16_t range_to_mm(double range_m, double near_m) {
    if (!std::isfinite(range_m) || range_m < near_m || range_m > 65.535) return DepthImage::kUnknown;
    return std::uint16_t(std::clamp(std::lround(range_m * 1000.0), 1L, 65535L));
}

DepthSplice splice_with_depth(const PlacedCamera& pc, const Vec3& dir, double radius, double r2_limit,
                              const std::function<double(const Vec2&)>& range_at, double near_m, int iterations) {
    DepthSplice out;
    const Vec3 d = dir.normalized();
    const Vec3& c = pc.centre_rel_m;
    const auto prior_px = camera_pixel_for_direction(pc, d, radius, r2_limit);
    if (!prior_px) return out;
    out.seen = true;
    out.px = *prior_px;
    out.radius_m = radius;
    if (!range_at) return out;
    // The fixed point from `start`: the converged radius, or 0.
    auto search = [&](double r) -> double {
        for (int i = 0; i < iterations; ++i) {
            const auto px = camera_pixel_for_direction(pc, d, r, r2_limit);
            if (!px) return 0;
            const double range = range_at(*px);
            if (!(range >= near_m)) return 0;  // unknown (or NaN)
            const double r_next = (c + range * (r * d - c).normalized()).norm();
            // Converged: the surface point lies on the direction within a hundredth of its range.
            const bool done = std::abs(r_next - r) <= 0.01 * r_next;
            r = r_next;
            if (done) return r;
        }
        return 0;  // no consistent surface from there (an occlusion edge)
    };
    // Along the direction there may be two consistent surfaces where the camera, off the
    // centre, sees past a near object's edge that the centre would not: from the prior
    // (usually the far one) and from the nearest trusted range. The nearer is the one
    // the centre sees first.
    const double from_prior = search(radius), from_near = search(near_m * 1.02);
    double r = from_prior > 0 && from_near > 0 ? std::min(from_prior, from_near) : std::max(from_prior, from_near);
    if (!(r > 0)) return out;  // none: the prior surface
    const auto final_px = camera_pixel_for_direction(pc, d, r, r2_limit);
    if (!final_px) return out;
    out.px = *final_px;
    out.radius_m = r;
    out.from_depth = true;
    return out;
}

Vec3 seated_sway_m(double t_s, double a) {
    return {0.3 * a * std::sin(2 * kPi * t_s / 3.1), a * std::sin(2 * kPi * t_s / 4.3), 0.2 * a * std::sin(2 * kPi * t_s / 5.7)};
}

Vec3 view_direction_with_depth(const Vec3& eye, const Vec3& ray, double radius,
                               const std::function<double(const Vec3&)>& inverse_range_at, double near_m,
                               int iterations) {
    const double w_max = 1.0 / near_m;
    auto w_at = [&](const Vec3& dir) { return std::clamp(inverse_range_at(dir), 0.0, w_max); };
    Vec3 d = sphere_direction(eye, ray, radius);
    double wa = 0;
    for (int i = 0; i < iterations; ++i) {
        wa = w_at(d);
        d = sphere_direction(eye, ray, wa > 0 ? 1.0 / wa : 0.0);
    }
    // From the nearest trusted surface too: a near object the ray meets first is a
    // consistent surface nearer than the one found from the sphere behind it.
    Vec3 db = sphere_direction(eye, ray, near_m);
    const double wb = w_at(db);
    db = sphere_direction(eye, ray, wb > 0 ? 1.0 / wb : 0.0);
    const double wb2 = w_at(db);
    if (wb > wa * 1.05 && std::abs(wb2 - wb) <= 0.03 * wb) return db;
    return d;
}

}  // namespace panoview
