#pragma once
// The stereo pass's depth on interpolated lens-grid cells (docs/depth.md): per grid vertex a
// quartic in x = w - w_sphere (w the surface's inverse range, 1/m) that gives how far the
// green ray's atlas coordinates move from the sphere's, fitted through the exact moves at
// w = 0 (infinitely far) and at 0.35, 0.7 and 1 times the nearest trusted w. Each pixel then finds its
// surface with two depth lookups and two multiply-adds per iteration instead of the ray's
// trigonometry (shaders/stereo.frag.glsl's surface_shift); the CPU reference here.
#include <Eigen/Dense>

#include "panoview/core/panorama_geometry.hpp"

namespace panoview::renderer {

/// The fit's nodes for one view (the same for every vertex): sphere radius and the nearest
/// trusted range.
class ParallaxFit {
public:
    ParallaxFit(double sphere_radius_m, double near_m);
    double w_sphere() const { return w_sphere_; }
    double w_near() const { return w_near_; }

    /// One vertex: the ray from `eye` (relative to the sphere centre) through the sphere
    /// point in direction `sphere_dir`. out: a.xy, b.xy, c.xy, d.xy of
    /// shift(x) = x (a + x (b + x (c + x d)))
    /// in normalised atlas coordinates (u unwrapped); reach (optional): the largest |du|, |dv|
    /// a surface between infinity and the nearest trusted range moves the lookup.
    void coefficients(const Vec3& eye, const Vec3& sphere_dir, float out[8], float reach[2] = nullptr) const;

    /// shift(x) for a vertex's coefficients.
    static Vec2 shift(const float c[8], double x);
    /// The exact atlas coordinates of the ray at inverse range w (what the fit stands in for).
    static Vec2 exact_uv(const Vec3& eye, const Vec3& ray, double w);

private:
    double radius_, w_sphere_, w_near_;
    static constexpr int kNodes = 4;
    double x_[kNodes];
    Eigen::Matrix4d inverse_;  ///< of the nodes' Vandermonde rows (x, x^2, x^3, x^4)
};

}  // namespace panoview::renderer
