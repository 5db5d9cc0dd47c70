#include <gtest/gtest.h>

#include <cmath>

#include "panoview/core/depth.hpp"
#include "panoview/renderer/cpu/depth_parallax.hpp"

using namespace panoview;
using renderer::ParallaxFit;

namespace {
// Angle between two normalised atlas coordinates' directions, degrees.
double uv_angle_deg(const Vec2& a, const Vec2& b) {
    auto dir = [](const Vec2& uv) { return direction_from_lon_lat((0.5 - uv.x()) * 2 * kPi, (0.5 - uv.y()) * kPi); };
    return rad_to_deg(angle_between(dir(a), dir(b)));
}
}  // namespace

// The quartic stands in for the ray's trigonometry: for eyes up to 10 cm off the centre
// (a head turn plus a step) and every surface from the nearest trusted 0.25 m to
// infinity it misplaces a lookup by a few hundredths of a degree; at 15 cm, by a third of
// one at most. Its reach bounds every move.
TEST(DepthParallax, TheQuarticFollowsTheExactMove) {
    const double R = 3.0, near = 0.25;
    const ParallaxFit fit(R, near);
    for (double offset : {0.1, 0.15}) {
        double worst = 0;
        for (const Vec3& e : {Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(0.3, 0.7, 0.2), Vec3(-0.5, -0.5, 0.5), Vec3(1, 1, 0)}) {
            const Vec3 eye = e.normalized() * offset;
            for (double lon = -60; lon <= 60; lon += 20)
                for (double lat = -50; lat <= 50; lat += 25) {
                    const Vec3 d = direction_from_lon_lat(deg_to_rad(lon), deg_to_rad(lat));
                    float c[8], reach[2];
                    fit.coefficients(eye, d, c, reach);
                    const Vec3 ray = (R * d - eye).normalized();
                    const Vec2 uv0 = ParallaxFit::exact_uv(eye, ray, 1.0 / R);
                    for (double range : {0.25, 0.3, 0.4, 0.5, 0.7, 1.0, 2.0, 5.0, 50.0}) {
                        const double w = 1.0 / range;
                        const Vec2 fitted = uv0 + ParallaxFit::shift(c, w - fit.w_sphere());
                        const Vec2 exact = ParallaxFit::exact_uv(eye, ray, w);
                        worst = std::max(worst, uv_angle_deg(fitted, exact));
                        EXPECT_LE(std::abs(std::remainder(exact.x() - uv0.x(), 1.0)), reach[0]);
                        EXPECT_LE(std::abs(exact.y() - uv0.y()), reach[1]);
                    }
                }
        }
        EXPECT_LT(worst, offset <= 0.1 ? 0.05 : 0.35) << "degrees, eye " << offset << " m off the centre";
    }
}

// The pixel's fixed point (two lookups, as the shader) on a plane 0.3-1 m ahead, seen by
// an eye 10 cm to the side: the surface is found within a small fraction of a degree.
TEST(DepthParallax, TwoLookupsFindAPlane) {
    const double R = 3.0, near = 0.25;
    for (double plane_x : {0.3, 0.5, 1.0}) {
        const Vec3 eye(0.0, 0.1, 0.0);
        auto w_at = [&](const Vec3& d) { return d.x() > 1e-6 ? d.x() / plane_x : 0.0; };  // 1/|P| for P on the plane along d
        double worst = 0;
        for (double lon = -30; lon <= 30; lon += 10)
            for (double lat = -20; lat <= 20; lat += 10) {
                const Vec3 d = direction_from_lon_lat(deg_to_rad(lon), deg_to_rad(lat));
                const Vec3 ray = (R * d - eye).normalized();
                // Truth: where the ray meets the plane, seen from the centre.
                const double t = (plane_x - eye.x()) / ray.x();
                const Vec3 truth = (eye + t * ray).normalized();
                const Vec3 seen = view_direction_with_depth(eye, ray, R, w_at, near, 2);
                worst = std::max(worst, rad_to_deg(angle_between(seen, truth)));
            }
        EXPECT_LT(worst, 0.5) << plane_x;
    }
}

TEST(DepthParallax, RefusesNonsenseNodes) {
    EXPECT_THROW(ParallaxFit(3.0, 0.0), std::exception);
    EXPECT_THROW(ParallaxFit(0.0, 0.2), std::exception);
    EXPECT_THROW(ParallaxFit(0.2, 0.3), std::exception);
}
