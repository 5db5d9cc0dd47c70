#include <gtest/gtest.h>

#include <random>

#include "panoview/core/panorama_geometry.hpp"

using namespace panoview;

namespace {

CameraModel camera(bool offset) {
    CameraModel c;
    c.intrinsics = CameraIntrinsics::ideal(640, 480, 60);
    c.intrinsics.k1 = -0.12;
    c.intrinsics.k2 = 0.04;
    if (offset) c.extrinsics.t_head_eye_m = Vec3(0.054, 0.034, 0.082);
    return c;
}

bool in_rects(const Footprint& rs, int x, int y) {
    for (const auto& r : rs)
        if (x >= r.x0 && x < r.x0 + r.w && y >= r.y0 && y < r.y0 + r.h) return true;
    return false;
}

}  // namespace

// docs/frames.md: the atlas layout, pinned to pixels.
TEST(PanoramaGeometry, AtlasLayoutIsTheStandardEquirectangular) {
    const AtlasSize a{4096, 2048};
    const Vec2 fwd = atlas_pixel_from_direction(a, Vec3::UnitX());
    EXPECT_NEAR(fwd.x(), 2048, 1e-9);
    EXPECT_NEAR(fwd.y(), 1024, 1e-9);
    EXPECT_NEAR(atlas_pixel_from_direction(a, Vec3::UnitY()).x(), 1024, 1e-9);   // left: left of centre
    EXPECT_NEAR(atlas_pixel_from_direction(a, -Vec3::UnitY()).x(), 3072, 1e-9);  // right
    EXPECT_NEAR(atlas_pixel_from_direction(a, Vec3(0, 0, 1)).y(), 0, 1e-9);      // up: top row
    EXPECT_NEAR(atlas_pixel_from_direction(a, Vec3(0, 0, -1)).y(), 2048, 1e-9);
    const double back = atlas_pixel_from_direction(a, Vec3(-1, 1e-12, 0)).x();     // behind, a hair left
    EXPECT_NEAR(back, 0, 1e-6);
}

TEST(PanoramaGeometry, AtlasPixelRoundTrip) {
    const AtlasSize a{4096, 2048};
    for (double y = 0.5; y < 2048; y += 97.3)
        for (double x = 0.5; x < 4096; x += 101.7) {
            const Vec2 p = atlas_pixel_from_direction(a, atlas_direction_from_pixel(a, {x, y}));
            EXPECT_NEAR(p.x(), x, 1e-8);
            EXPECT_NEAR(p.y(), y, 1e-8);
        }
}

TEST(PanoramaGeometry, SphereDirectionHitsTheSphere) {
    EXPECT_TRUE(sphere_direction(Vec3::Zero(), Vec3(1, 2, 3), 3.0).isApprox(Vec3(1, 2, 3).normalized()));
    EXPECT_TRUE(sphere_direction(Vec3(0.1, 0.2, 0), Vec3(1, 2, 3), 0.0).isApprox(Vec3(1, 2, 3).normalized()));
    const Vec3 o(0.05, -0.02, 0.08), ray = Vec3(0.3, -1, 0.2).normalized();
    const Vec3 d = sphere_direction(o, ray, 2.5);
    const Vec3 X = 2.5 * d;
    EXPECT_NEAR((X - o).normalized().dot(ray), 1.0, 1e-12);  // on the ray
}

TEST(PanoramaGeometry, CameraPixelRoundTripWithParallax) {
    const CameraModel cam = camera(true);
    for (const YprDeg head : {YprDeg{0, 0, 0}, YprDeg{40, -25, 10}, YprDeg{-170, 60, -20}}) {
        const PlacedCamera pc = place_camera(cam, head);
        for (double y = 0; y < 480; y += 59)
            for (double x = 0; x < 640; x += 71) {
                const Vec3 d = direction_for_camera_pixel(pc, {x, y}, 3.0);
                const auto back = camera_pixel_for_direction(pc, d, 3.0);
                ASSERT_TRUE(back);
                EXPECT_NEAR(back->x(), x, 1e-6);
                EXPECT_NEAR(back->y(), y, 1e-6);
            }
    }
}

TEST(PanoramaGeometry, CameraPixelStopsAtTheCalibratedField) {
    // The shaders' camera_pixel refuses normalised image points beyond the calibrated
    // radius (the distortion polynomial folds back out there); the CPU function does too
    // when given the limit, and not otherwise.
    const CameraModel cam = camera(true);
    const PlacedCamera pc = place_camera(cam, {0, 0, 0});
    const Vec3 centre = direction_for_camera_pixel(pc, {cam.intrinsics.cx, cam.intrinsics.cy}, 0.0);
    const Vec3 corner = direction_for_camera_pixel(pc, {0, 0}, 0.0);
    const Vec3 beyond = (centre + 3.0 * (corner - centre)).normalized();  // well outside the image
    const Vec3 p = pc.R_world_cam.transpose() * beyond;
    const double r2 = (p.x() * p.x() + p.y() * p.y()) / (p.z() * p.z());
    EXPECT_TRUE(camera_pixel_for_direction(pc, beyond, 0.0));
    EXPECT_TRUE(camera_pixel_for_direction(pc, beyond, 0.0, r2 * 1.01));
    EXPECT_FALSE(camera_pixel_for_direction(pc, beyond, 0.0, r2 * 0.99));
    EXPECT_TRUE(camera_pixel_for_direction(pc, corner, 0.0, r2 * 0.99));  // inside the limit
}

TEST(PanoramaGeometry, HeadOrientationTurnsTheCamera) {
    // Camera at yaw +30: its principal point sees longitude +30 (radius infinite).
    const CameraModel cam = camera(false);
    const PlacedCamera pc = place_camera(cam, {30, 10, 0});
    const Vec3 d = direction_for_camera_pixel(pc, {cam.intrinsics.cx, cam.intrinsics.cy}, 0.0);
    const Vec2 ll = lon_lat_from_direction(d);
    EXPECT_NEAR(rad_to_deg(ll.x()), 30, 1e-9);
    EXPECT_NEAR(rad_to_deg(ll.y()), 10, 1e-9);
    // Image right is world right at zero roll.
    const Vec3 r = direction_for_camera_pixel(pc, {600, cam.intrinsics.cy}, 0.0);
    EXPECT_LT(rad_to_deg(lon_lat_from_direction(r).x()), 30);
}

// Footprints must contain every texel the camera sees (else content is lost), across the
// seam and over the poles, and stay tight (else compute is wasted).
TEST(PanoramaGeometry, FootprintCoversEveryTexelTheCameraSees) {
    const AtlasSize a{720, 360};
    const CameraModel cam = camera(true);
    const std::vector<YprDeg> poses{{0, 0, 0},    {45, -30, 20},  {180, 0, 0},  {-178, 10, -15},
                                    {170, -20, 5}, {0, 85, 0},     {90, -88, 30}, {-45, 22, -20},
                                    {179.9, 60, 45}};
    for (const YprDeg& head : poses) {
        const PlacedCamera pc = place_camera(cam, head);
        const auto rects = atlas_footprint(a, pc, 3.0, 1);
        ASSERT_FALSE(rects.empty());
        long long seen = 0, footprint = 0;
        for (const auto& r : rects) {
            EXPECT_GE(r.x0, 0);
            EXPECT_LE(r.x0 + r.w, a.width);
            EXPECT_GE(r.y0, 0);
            EXPECT_LE(r.y0 + r.h, a.height);
            footprint += r.area();
        }
        int xmin = a.width, xmax = -1, ymin = a.height, ymax = -1;
        for (int y = 0; y < a.height; ++y)
            for (int x = 0; x < a.width; ++x) {
                const Vec3 d = atlas_direction_from_pixel(a, {x + 0.5, y + 0.5});
                const auto px = camera_pixel_for_direction(pc, d, 3.0);
                if (!px || px->x() < -0.5 || px->y() < -0.5 || px->x() > 639.5 || px->y() > 479.5) continue;
                ++seen;
                xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymin = std::min(ymin, y), ymax = std::max(ymax, y);
                EXPECT_TRUE(in_rects(rects, x, y)) << "pose " << head.yaw << "," << head.pitch << "," << head.roll
                                                   << " misses texel " << x << "," << y;
            }
        ASSERT_GT(seen, 0);
        // Tight: a lat/lon box around an inclined 60x45 deg view near a pole wastes up to
        // about 3x; much more means the footprint is wrong.
        EXPECT_LT(footprint, 4 * seen) << "pose " << head.yaw << "," << head.pitch;
    }
}

TEST(PanoramaGeometry, FootprintSplitsAtTheSeam) {
    const AtlasSize a{4096, 2048};
    const CameraModel cam = camera(false);
    const PlacedCamera pc = place_camera(cam, {180, 0, 0});
    const auto rects = atlas_footprint(a, pc, 0.0);
    ASSERT_EQ(rects.size(), 2u);
    EXPECT_EQ(rects[0].x0 + rects[0].w, a.width);
    EXPECT_EQ(rects[1].x0, 0);
    // A forward-looking frame needs one rectangle a little wider than its 60 deg HFOV
    // (the corners and the barrel distortion reach further in longitude).
    const auto fwd = atlas_footprint(a, place_camera(cam, {0, 0, 0}), 0.0);
    ASSERT_EQ(fwd.size(), 1u);
    EXPECT_GT(fwd[0].w, a.width * 60.0 / 360.0);
    EXPECT_LT(fwd[0].w, a.width * 72.0 / 360.0);
}

TEST(PanoramaGeometry, FootprintOverAPoleSpansAllLongitudes) {
    const AtlasSize a{4096, 2048};
    const CameraModel cam = camera(false);
    const auto rects = atlas_footprint(a, place_camera(cam, {10, 80, 0}), 0.0);
    ASSERT_EQ(rects.size(), 1u);
    EXPECT_EQ(rects[0].w, a.width);
    EXPECT_EQ(rects[0].y0, 0);
}

TEST(PanoramaGeometry, BoundingRectHoldsEveryRectangle) {
    EXPECT_EQ(bounding_rect({}).area(), 0);
    const TexelRect b = bounding_rect({{10, 20, 5, 5}, {100, 2, 10, 4}, {40, 60, 1, 1}});
    EXPECT_EQ(b.x0, 10);
    EXPECT_EQ(b.y0, 2);
    EXPECT_EQ(b.x0 + b.w, 110);
    EXPECT_EQ(b.y0 + b.h, 61);
}
