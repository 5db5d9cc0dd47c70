#include "panoview/renderer/cpu/depth_parallax.hpp"

#include <cmath>

#include "panoview/core/error.hpp"

namespace panoview::renderer {

namespace {
Vec2 uv_of(const Vec3& d) {
    const Vec2 ll = lon_lat_from_direction(d);
    return {0.5 - ll.x() / (2 * kPi), 0.5 - ll.y() / kPi};
}
}  // namespace

ParallaxFit::ParallaxFit(double radius, double near) : radius_(radius) {
    if (!(radius > 0) || !(near > 0) || !(near < radius)) throw Error("depth parallax", "needs 0 < nearest range < sphere radius");
    w_sphere_ = 1.0 / radius;
    w_near_ = 1.0 / near;
    const double w[kNodes] = {0.0, 0.35 * w_near_, 0.7 * w_near_, w_near_};
    Eigen::Matrix4d V;
    for (int i = 0; i < kNodes; ++i) {
        x_[i] = w[i] - w_sphere_;
        for (int j = 0; j < kNodes; ++j) V(i, j) = std::pow(x_[i], j + 1);
    }
    inverse_ = V.inverse();
}

Vec2 ParallaxFit::exact_uv(const Vec3& eye, const Vec3& ray, double w) {
    return uv_of(sphere_direction(eye, ray, w > 0 ? 1.0 / w : 0.0));
}

void ParallaxFit::coefficients(const Vec3& eye, const Vec3& sphere_dir, float out[6], float reach[2]) const {
    const Vec3 ray = (radius_ * sphere_dir - eye).normalized();
    const Vec2 uv0 = uv_of(sphere_dir);
    Eigen::Matrix<double, kNodes, 2> o;
    for (int i = 0; i < kNodes; ++i) {
        const Vec2 uv = exact_uv(eye, ray, x_[i] + w_sphere_);
        o(i, 0) = std::remainder(uv.x() - uv0.x(), 1.0);
        o(i, 1) = uv.y() - uv0.y();
    }
    const Eigen::Matrix<double, kNodes, 2> k = inverse_ * o;  // rows: a, b, c, d
    for (int r = 0; r < kNodes; ++r) {
        out[2 * r] = float(k(r, 0));
        out[2 * r + 1] = float(k(r, 1));
    }
    if (!reach) return;
    reach[0] = reach[1] = 0;
    // The move need not be monotone (the lookup follows an arc): its extremes from the
    // quartic at a dozen points across the span, plus the fit's own error.
    constexpr int kSamples = 12;
    constexpr float kFitSlack = 2e-4f;  // ~0.07 deg: above TheCubicFollowsTheExactMove's bound
    for (int i = 0; i <= kSamples; ++i) {
        const Vec2 m = shift(out, x_[0] + (x_[kNodes - 1] - x_[0]) * i / kSamples);
        reach[0] = std::max(reach[0], float(std::abs(m.x())));
        reach[1] = std::max(reach[1], float(std::abs(m.y())));
    }
    reach[0] += kFitSlack;
    reach[1] += kFitSlack;
}

Vec2 ParallaxFit::shift(const float c[8], double x) {
    const Vec2 a(c[0], c[1]), b(c[2], c[3]), cc(c[4], c[5]), d(c[6], c[7]);
    return x * (a + x * (b + x * (cc + x * d)));
}

}  // namespace panoview::renderer
