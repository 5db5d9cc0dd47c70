#include <gtest/gtest.h>

#include <cmath>

#include "panoview/core/depth.hpp"
#include "panoview/core/error.hpp"

using namespace panoview;

namespace {

CameraModel icub_like() {
    CameraModel c;
    c.intrinsics = CameraIntrinsics::ideal(640, 480, 60);
    c.intrinsics.k1 = -0.12;
    c.intrinsics.k2 = 0.04;
    c.extrinsics.t_head_eye_m = Vec3(0.054, 0.034, 0.082);
    return c;
}

// A scene of one plane facing the robot at distance `x_m` ahead of the sphere centre
// (the eye's rest position): the range a camera at `c` (relative to the centre) sees
// along world ray `u`.
double plane_range(const Vec3& c, const Vec3& u, double x_m) {
    if (u.x() <= 1e-9) return 0;
    return (x_m - c.x()) / u.x();
}

}  // namespace

TEST(Depth, ModesParseAndNameBadOnes) {
    EXPECT_EQ(parse_depth_mode("off"), DepthMode::Off);
    EXPECT_EQ(parse_depth_mode("stereo"), DepthMode::Stereo);
    EXPECT_EQ(parse_depth_mode("true"), DepthMode::True);
    EXPECT_STREQ(depth_mode_name(DepthMode::Stereo), "stereo");
    try {
        parse_depth_mode("sgbm");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'sgbm'"), std::string::npos);
    }
}

TEST(Depth, ImagesMustDivideTheirFrame) {
    EXPECT_EQ(depth_downscale(DepthImage(320, 240), 640, 480), 2);
    EXPECT_EQ(depth_downscale(DepthImage(640, 480), 640, 480), 1);
    EXPECT_EQ(depth_downscale(DepthImage(160, 120), 640, 480), 4);
    EXPECT_EQ(depth_downscale(DepthImage(300, 240), 640, 480), 0);
    EXPECT_EQ(depth_downscale(DepthImage(), 640, 480), 0);
    DepthImage short_one(320, 240);
    short_one.range_mm.resize(10);
    EXPECT_EQ(depth_downscale(short_one, 640, 480), 0);
    EXPECT_NE(depth_image_problem(short_one, 640, 480).find("10 values"), std::string::npos);
    EXPECT_NE(depth_image_problem(DepthImage(300, 240), 640, 480).find("does not divide"), std::string::npos);
    EXPECT_EQ(depth_image_problem(DepthImage(320, 240), 640, 480), "");
}

TEST(Depth, RangesOutsideTheTrustedSpanAreUnknown) {
    EXPECT_EQ(range_to_mm(0.5, 0.2), 500);
    EXPECT_EQ(range_to_mm(0.1, 0.2), DepthImage::kUnknown);
    EXPECT_EQ(range_to_mm(std::nan(""), 0.2), DepthImage::kUnknown);
    EXPECT_EQ(range_to_mm(1e9, 0.2), DepthImage::kUnknown);
    EXPECT_EQ(range_to_mm(-1, 0.2), DepthImage::kUnknown);
}

// The analytic test: a point at a known depth, captured by an eye turned away from rest
// (so it sits off the sphere centre), spliced with depth, then viewed from another eye
// position, lands where the point truly is seen from there; on the 3 m sphere it does not.
TEST(Depth, APointAtKnownDepthLandsOnThePredictedDirection) {
    const CameraModel cam = icub_like();
    const double R = 3.0, near = 0.2;
    for (double dist : {0.3, 0.5, 1.0, 3.0, 8.0}) {
        const YprDeg capture{25, -10, 5};
        const PlacedCamera pc = place_camera(cam, capture);
        // The point: on the capturing camera's ray through pixel (400, 300), `dist` along it.
        const Vec2 px0(400, 300);
        const Vec3 u = pc.R_world_cam * unproject_pixel(cam.intrinsics, px0).normalized();
        const Vec3 P = pc.centre_rel_m + dist * u;
        const Vec3 dir = P.normalized();
        // Range image: that same distance everywhere (a sphere about the camera).
        const DepthSplice s = splice_with_depth(pc, dir, R, 1e9, [&](const Vec2&) { return dist; }, near);
        ASSERT_TRUE(s.seen);
        ASSERT_TRUE(s.from_depth) << dist;
        EXPECT_NEAR(s.radius_m, P.norm(), 2e-3 * P.norm()) << dist;
        EXPECT_NEAR((s.px - px0).norm(), 0, 0.5) << dist;  // the texel takes the point's own pixel

        // Viewed from an eye moved by a head turn and a 10 cm step sideways.
        const Vec3 eye = (rotation_from_ypr({-20, 5, 0}) * cam.extrinsics.t_head_eye_m - cam.extrinsics.t_head_eye_m) +
                         Vec3(0.02, 0.10, -0.03);
        const Vec3 ray = (P - eye).normalized();
        const double w_true = 1.0 / P.norm();
        const Vec3 seen = view_direction_with_depth(eye, ray, R, [&](const Vec3&) { return w_true; }, near, 2);
        EXPECT_LT(rad_to_deg(angle_between(seen, dir)), 1e-6) << dist;
        // The sphere alone misplaces a near point by degrees.
        const Vec3 on_sphere = sphere_direction(eye, ray, R);
        if (dist < 1.0) {
            EXPECT_GT(rad_to_deg(angle_between(on_sphere, dir)), 1.0) << dist;
        }
    }
}

// A plane in front of the robot: the splice finds each texel's surface from a camera off
// the centre, and the view from elsewhere sees the plane's points where they are.
TEST(Depth, APlaneIsRecoveredTexelByTexel) {
    const CameraModel cam = icub_like();
    const double R = 3.0, near = 0.2, plane_x = 0.5;
    const PlacedCamera pc = place_camera(cam, {30, 10, 0});
    auto range_at = [&](const Vec2& px) {
        const Vec3 u = pc.R_world_cam * unproject_pixel(cam.intrinsics, px).normalized();
        return plane_range(pc.centre_rel_m, u, plane_x);
    };
    int tested = 0;
    for (double ya = 15; ya <= 45; ya += 5)
        for (double pa = -10; pa <= 25; pa += 5) {
            const Vec3 dir = direction_from_lon_lat(deg_to_rad(ya), deg_to_rad(pa));
            const DepthSplice s = splice_with_depth(pc, dir, R, 1e9, range_at, near);
            if (!s.seen) continue;
            const auto px = camera_pixel_for_direction(pc, dir, s.radius_m);
            if (!px || px->x() < 0 || px->y() < 0 || px->x() > 639 || px->y() > 479) continue;
            ASSERT_TRUE(s.from_depth);
            // The surface point found lies on the plane.
            EXPECT_NEAR(s.radius_m * dir.x(), plane_x, 2e-3);
            ++tested;
        }
    EXPECT_GT(tested, 20);
}

// Missing, invalid or nonsense depth leaves the sphere, never anything worse.
TEST(Depth, UnknownDepthFallsBackToTheSphere) {
    const CameraModel cam = icub_like();
    const PlacedCamera pc = place_camera(cam, {10, 0, 0});
    const Vec3 dir = direction_from_lon_lat(deg_to_rad(10), 0);
    const auto sphere_px = camera_pixel_for_direction(pc, dir, 3.0);
    for (double bad : {0.0, -1.0, std::nan(""), 0.05}) {
        const DepthSplice s = splice_with_depth(pc, dir, 3.0, 1e9, [&](const Vec2&) { return bad; }, 0.2);
        EXPECT_TRUE(s.seen);
        EXPECT_FALSE(s.from_depth) << bad;
        EXPECT_DOUBLE_EQ(s.radius_m, 3.0);
        EXPECT_NEAR((s.px - *sphere_px).norm(), 0, 1e-9);
    }
    // A frame without depth keeps the texel's prior surface (what the atlas holds there).
    const DepthSplice kept = splice_with_depth(pc, dir, 0.5, 1e9, {}, 0.2);
    EXPECT_TRUE(kept.seen);
    EXPECT_FALSE(kept.from_depth);
    EXPECT_DOUBLE_EQ(kept.radius_m, 0.5);
    EXPECT_NEAR((kept.px - *camera_pixel_for_direction(pc, dir, 0.5)).norm(), 0, 1e-9);
    // A range that flips between two surfaces at every step never converges: the sphere.
    int calls = 0;
    const DepthSplice s = splice_with_depth(pc, dir, 3.0, 1e9, [&](const Vec2&) { return (calls++ % 2) ? 0.3 : 4.0; }, 0.2);
    EXPECT_FALSE(s.from_depth);
    EXPECT_DOUBLE_EQ(s.radius_m, 3.0);
    // The view: an atlas at the sphere's own depth gives the sphere's direction exactly;
    // nonsense (NaN, negative, nearer than near) is clamped, never NaN.
    const Vec3 eye(0.01, 0.05, 0), ray = Vec3(1, 0.2, 0.1).normalized();
    EXPECT_LT(angle_between(view_direction_with_depth(eye, ray, 3.0, [](const Vec3&) { return 1.0 / 3.0; }, 0.2),
                            sphere_direction(eye, ray, 3.0)),
              1e-12);
    for (double w : {-5.0, 1e9}) {
        const Vec3 d = view_direction_with_depth(eye, ray, 3.0, [&](const Vec3&) { return w; }, 0.2);
        EXPECT_TRUE(d.allFinite());
    }
}

// A footprint padded for depth holds every texel a near surface lands on.
TEST(Depth, FootprintCoversNearSurfaces) {
    const CameraModel cam = icub_like();
    const AtlasSize a{4096, 2048};
    const PlacedCamera pc = place_camera(cam, {40, -20, 10});
    const Footprint far = atlas_footprint(a, pc, 3.0);
    const Footprint both = atlas_footprint(a, pc, 3.0, 2, 0.2);
    long long far_area = 0, both_area = 0;
    for (const auto& r : far) far_area += r.area();
    for (const auto& r : both) both_area += r.area();
    EXPECT_GT(both_area, far_area);
    auto inside = [&](const Footprint& f, const Vec2& p) {
        for (const auto& r : f)
            if (p.x() >= r.x0 && p.x() < r.x0 + r.w && p.y() >= r.y0 && p.y() < r.y0 + r.h) return true;
        return false;
    };
    for (double x = 0; x <= 639; x += 71)
        for (double y = 0; y <= 479; y += 53)
            for (double range : {0.2, 0.4, 1.0, 3.0}) {
                const Vec3 u = pc.R_world_cam * unproject_pixel(cam.intrinsics, {x, y}).normalized();
                const Vec3 P = pc.centre_rel_m + range * u;
                EXPECT_TRUE(inside(both, atlas_pixel_from_direction(a, P))) << x << "," << y << " at " << range;
            }
}
