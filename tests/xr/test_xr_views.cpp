// OpenXR's views and layers as panoview's types, without a runtime: the axes, the pinhole
// layout of the runtime's fields, and the checks that keep bad values from a runtime.
#include <gtest/gtest.h>

#include <cmath>

#include "expect_error.hpp"
#include "panoview/core/error.hpp"
#include "panoview/xr/views.hpp"

using namespace panoview;

namespace {
Eigen::Quaterniond about(const Vec3& axis, double deg) { return Eigen::Quaterniond(Eigen::AngleAxisd(deg_to_rad(deg), axis)); }
}  // namespace

// OpenXR is x right, y up, z back. A turn about its +y is a turn to the left (yaw > 0),
// about its +x a look up (pitch > 0), about its -z (forward) a roll to the right... as
// panoview's frames.md defines each.
TEST(XrViews, OpenXrOrientationsAreReadInPanoviewsAxes) {
    const YprDeg left = xr::ypr_from_xr(about(Vec3::UnitY(), 30));
    EXPECT_NEAR(left.yaw, 30, 1e-9);
    EXPECT_NEAR(left.pitch, 0, 1e-9);
    const YprDeg up = xr::ypr_from_xr(about(Vec3::UnitX(), 20));
    EXPECT_NEAR(up.pitch, 20, 1e-9);
    EXPECT_NEAR(up.yaw, 0, 1e-9);
    // The forward axis looks where panoview's does.
    const Mat3 R = rotation_from_ypr(xr::ypr_from_xr(about(Vec3::UnitY(), 30) * about(Vec3::UnitX(), 20)));
    const Vec3 fwd_rep = R * Vec3::UnitX();
    const Vec3 fwd_xr = (about(Vec3::UnitY(), 30) * about(Vec3::UnitX(), 20)) * Vec3(0, 0, -1);
    EXPECT_LT((xr::rep_from_xr() * fwd_xr - fwd_rep).norm(), 1e-12);
    for (const YprDeg y : {YprDeg{12, -7, 3}, YprDeg{-40, 21, -15}, YprDeg{170, 5, 0}}) {
        const YprDeg back = xr::ypr_from_xr(xr::xr_from_ypr(y));
        EXPECT_LT(rotation_angle_deg(back, y), 1e-9);
    }
}

// Each eye's picture covers exactly the field the layer will declare: the corners of the
// pinhole's image are at the declared angles, and the declared field holds the runtime's.
TEST(XrViews, LayoutCoversTheRuntimesFieldsAtSquarePixels) {
    // Monado's simulated HMD-like fields: mirrored, asymmetric.
    const xr::Fov left{-0.95, 0.80, 0.90, -0.85}, right{-0.80, 0.95, 0.90, -0.85};
    const xr::ViewLayout v = xr::layout_views({left, right}, 1000, 90, {});
    EXPECT_EQ(v.eye_width_px, 1000);
    const double f = 1000 / (std::tan(0.80) + std::tan(0.95));
    EXPECT_EQ(v.eye_height_px, int(std::ceil(f * (std::tan(0.90) + std::tan(0.85)) - 1e-6)));
    EXPECT_FALSE(v.profile.has_distortion());
    for (int e = 0; e < 2; ++e) {
        const xr::Fov& want = e == 0 ? left : right;
        const xr::Fov& got = v.rendered[e];
        EXPECT_LE(got.left, want.left + 1e-9);
        EXPECT_GE(got.right, want.right - 1e-9);
        EXPECT_GE(got.up, want.up - 1e-9);
        EXPECT_LE(got.down, want.down + 1e-9);
        const Vec2 tl = lens_tangent(v.profile, Eye(e), {0, 0}, 1);
        const Vec2 br = lens_tangent(v.profile, Eye(e), {double(v.eye_width_px), double(v.eye_height_px)}, 1);
        EXPECT_NEAR(tl.x(), std::tan(got.left), 1e-9);
        EXPECT_NEAR(tl.y(), std::tan(got.up), 1e-9);
        EXPECT_NEAR(br.x(), std::tan(got.right), 1e-9);
        EXPECT_NEAR(br.y(), std::tan(got.down), 1e-9);
    }
    // A symmetric field is declared as it came.
    const xr::Fov sym{-0.7, 0.7, 0.7, -0.7};
    const xr::ViewLayout s = xr::layout_views({sym, sym}, 800, 60, {});
    EXPECT_EQ(s.eye_height_px, 800);
    for (int e = 0; e < 2; ++e) {
        EXPECT_NEAR(s.rendered[e].left, sym.left, 1e-9);
        EXPECT_NEAR(s.rendered[e].up, sym.up, 1e-9);
    }
}

TEST(XrViews, FieldsNoPinholeCanRenderAreRefusedByName) {
    const xr::Fov ok{-0.7, 0.7, 0.7, -0.7};
    EXPECT_TRUE(test::fails_with([&] { xr::layout_views({xr::Fov{NAN, 0.7, 0.7, -0.7}, ok}, 800, 60, {}); }, "xr: views: the runtime's left field"));
    EXPECT_TRUE(test::fails_with([&] { xr::layout_views({ok, xr::Fov{0.7, -0.7, 0.7, -0.7}}, 800, 60, {}); }, "right field"));
    EXPECT_TRUE(test::fails_with([&] { xr::layout_views({ok, xr::Fov{-1.58, 0.7, 0.7, -0.7}}, 800, 60, {}); }, "right field"));
    EXPECT_TRUE(test::fails_with([&] { xr::layout_views({ok, ok}, 0, 60, {}); }, "recommended width 0 px"));
    EXPECT_TRUE(test::fails_with([&] { xr::layout_views({ok, ok}, 800, 60, {YprDeg{NAN, 0, 0}, YprDeg{}}); }, "left view rotation"));
}

// Monado does not check an equirect2 layer's radius; panoview does, and a NaN pose.
TEST(XrViews, BadLayerValuesAreCaughtBeforeTheRuntime) {
    xr::EquirectGeometry g;
    EXPECT_NO_THROW(xr::check_equirect(g));
    g.radius_m = INFINITY;
    EXPECT_NO_THROW(xr::check_equirect(g));
    for (double bad : {-3.0, 0.0, double(NAN), 1e7, -double(INFINITY)}) {
        g.radius_m = bad;
        EXPECT_TRUE(test::fails_with([&] { xr::check_equirect(g); }, "xr: equirect layer: radius"));
    }
    g.radius_m = 3;
    g.pose.orientation = Eigen::Quaterniond(NAN, 0, 0, 0);
    EXPECT_TRUE(test::fails_with([&] { xr::check_equirect(g); }, "xr: equirect layer: pose"));
    g.pose.orientation = Eigen::Quaterniond(2, 0, 0, 0);  // not unit
    EXPECT_TRUE(test::fails_with([&] { xr::check_equirect(g); }, "xr: equirect layer: pose"));
    g.pose = {};
    g.pose.position_m.x() = INFINITY;
    EXPECT_TRUE(test::fails_with([&] { xr::check_equirect(g); }, "xr: equirect layer: pose"));
    g.pose = {};
    g.lower_vertical_angle = 1.6;  // above the upper angle
    EXPECT_TRUE(test::fails_with([&] { xr::check_equirect(g); }, "vertical angles"));

    xr::QuadGeometry q;
    EXPECT_TRUE(test::fails_with([&] { xr::check_quad(q); }, "xr: quad layer: size 0 x 0"));
    q.width_m = 0.4;
    q.height_m = NAN;
    EXPECT_TRUE(test::fails_with([&] { xr::check_quad(q); }, "xr: quad layer: size"));
    q.height_m = 0.1;
    EXPECT_NO_THROW(xr::check_quad(q));
}

// Recentring's heading: the yaw alone, whatever the pitch and roll with it.
TEST(XrViews, TheHeadingIsTheTurnAboutUpAlone) {
    EXPECT_NEAR(rad_to_deg(xr::heading_rad(about(Vec3::UnitY(), 30))), 30, 1e-9);
    EXPECT_NEAR(rad_to_deg(xr::heading_rad(about(Vec3::UnitY(), -120))), -120, 1e-9);
    const Eigen::Quaterniond q = about(Vec3::UnitY(), 30) * about(Vec3::UnitX(), 25) * about(Vec3::UnitZ(), -10);
    EXPECT_NEAR(rad_to_deg(xr::heading_rad(q)), 30, 1e-9);
    EXPECT_NEAR(xr::ypr_from_xr(q).yaw, 30, 1e-9);  // panoview's yaw agrees
    // Undoing it leaves the pitch and roll: the view straight ahead.
    const YprDeg rest = xr::ypr_from_xr(about(Vec3::UnitY(), -30) * q);
    EXPECT_NEAR(rest.yaw, 0, 1e-9);
    EXPECT_NEAR(rest.pitch, 25, 1e-9);
}

TEST(XrViews, LayerModesByName) {
    EXPECT_EQ(xr::parse_layer_mode("projection"), xr::LayerMode::Projection);
    EXPECT_EQ(xr::parse_layer_mode("equirect"), xr::LayerMode::Equirect);
    EXPECT_TRUE(test::fails_with([] { xr::parse_layer_mode("cube"); }, "xr: layers: unknown layer mode 'cube'"));
}
