#include <gtest/gtest.h>

#include "panoview/core/hmd_profile.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "expect_error.hpp"

using namespace panoview;

namespace {
HmdProfile dk2() { return io::load_hmd_profile(std::string(PANOVIEW_TEST_ASSET_DIR) + "/hmd/dk2.json"); }
}  // namespace

TEST(HmdLens, Dk2ProfileIsOpenHmdsDk2) {
    const HmdProfile h = dk2();
    EXPECT_EQ(h.eye_width_px, 960);
    EXPECT_EQ(h.eye_height_px, 1080);
    EXPECT_EQ(h.refresh_hz, 75);
    EXPECT_EQ(h.distortion_k[0], 0.247);
    EXPECT_EQ(h.distortion_k[3], 0.795);
    EXPECT_TRUE(h.has_distortion());
    EXPECT_TRUE(h.has_aberration());
}

TEST(HmdLens, LensCentreLooksStraightAhead) {
    const HmdProfile h = dk2();
    for (Eye e : {Eye::Left, Eye::Right}) {
        const Vec2 c = h.lens[int(e)].centre_m;
        const Vec2 px{c.x() / h.viewport_width_m * h.eye_width_px, c.y() / h.viewport_height_m * h.eye_height_px};
        for (int ch = 0; ch < 3; ++ch) EXPECT_LT(lens_tangent(h, e, px, ch).norm(), 1e-12);
    }
    // The lens axes are lens_separation apart across the panel's middle (the DK2's
    // 63.5 mm is a little wider than half its 125.76 mm panel).
    EXPECT_NEAR(h.viewport_width_m - h.lens[0].centre_m.x() + h.lens[1].centre_m.x(), 0.0635, 1e-12);
    EXPECT_NEAR(h.lens[0].centre_m.y(), h.viewport_height_m / 2, 1e-4);
}

TEST(HmdLens, TangentDirectionsFollowThePanel) {
    const HmdProfile h = dk2();
    const Vec2 right = lens_tangent(h, Eye::Left, {950, 540}, 1);
    const Vec2 top = lens_tangent(h, Eye::Left, {480, 5}, 1);
    EXPECT_GT(right.x(), 0.5);
    EXPECT_GT(top.y(), 0.5);
    EXPECT_GT(eye_ray_from_tangent(right).dot(-Vec3::UnitY()), 0.0);  // right of the panel looks right
    EXPECT_GT(eye_ray_from_tangent(top).z(), 0.0);                    // top looks up
}

// The distortion model round-trips within 0.01 px, for every colour channel.
TEST(HmdLens, DistortionRoundTripWithinHundredthOfAPixel) {
    const HmdProfile h = dk2();
    double worst = 0;
    for (Eye e : {Eye::Left, Eye::Right})
        for (int ch = 0; ch < 3; ++ch)
            for (int y = 0; y <= h.eye_height_px; y += 20)
                for (int x = 0; x <= h.eye_width_px; x += 20) {
                    const Vec2 px(x, y);
                    const auto back = lens_panel_from_tangent(h, e, lens_tangent(h, e, px, ch), ch);
                    ASSERT_TRUE(back) << x << "," << y;
                    worst = std::max(worst, (*back - px).norm());
                }
    EXPECT_LT(worst, 0.01);
}

TEST(HmdLens, ChromaticAberrationSpreadsChannelsRadially) {
    const HmdProfile h = dk2();
    const Vec2 px{50, 100};
    const double r = lens_tangent(h, Eye::Left, px, 0).norm();
    const double g = lens_tangent(h, Eye::Left, px, 1).norm();
    const double b = lens_tangent(h, Eye::Left, px, 2).norm();
    EXPECT_NEAR(r / g, 0.985, 1e-12);
    EXPECT_NEAR(b / g, 1.015, 1e-12);
}

TEST(HmdLens, PinholeProfileIsTheCamera) {
    const double f = 554.256, cx = 319.5, cy = 239.5;
    const HmdProfile h = HmdProfile::pinhole(640, 480, f, cx, cy);
    EXPECT_FALSE(h.has_distortion());
    for (int y = 0; y < 480; y += 53)
        for (int x = 0; x < 640; x += 61) {
            // Panel pixel (x, y)'s centre is at x + 0.5 in panel coordinates.
            const Vec2 t = lens_tangent(h, Eye::Right, {x + 0.5, y + 0.5}, 1);
            EXPECT_NEAR(t.x(), (x - cx) / f, 1e-9);
            EXPECT_NEAR(t.y(), -(y - cy) / f, 1e-9);
        }
}

TEST(HmdLens, InvalidProfilesAreRejected) {
    HmdProfile h = dk2();
    h.distortion_k[3] = 0;
    EXPECT_THROW(h.validate("p"), std::exception);
    h = dk2();
    h.eye_width_px = 0;
    EXPECT_THROW(h.validate("p"), std::exception);
    h = dk2();
    h.aberration[1] = std::nan("");
    EXPECT_THROW(h.validate("p"), std::exception);
}

// One description -> profile function for files and devices alike: lens axes from the
// separation and the height above the panel's bottom edge.
TEST(HmdLens, DescriptionsPlaceTheLensAxes) {
    HmdDescription d;
    d.name = "t";
    d.eye_width_px = 960;
    d.eye_height_px = 1080;
    d.screen_width_m = 0.12;
    d.screen_height_m = 0.07;
    d.lens_separation_m = 0.064;
    d.eye_to_screen_m = 0.04;
    HmdProfile h = make_hmd_profile(d, "t");
    EXPECT_DOUBLE_EQ(h.viewport_width_m, 0.06);
    EXPECT_DOUBLE_EQ(h.lens[0].centre_m.x(), 0.06 - 0.032);  // nasal side of the left eye's viewport
    EXPECT_DOUBLE_EQ(h.lens[1].centre_m.x(), 0.032);
    EXPECT_DOUBLE_EQ(h.lens[0].centre_m.y(), 0.035);          // centred when not given
    EXPECT_DOUBLE_EQ(h.warp_scale_m, 0.032);                  // the larger x offset
    d.lens_vertical_position_m = 0.03;                        // 3 cm above the bottom edge
    h = make_hmd_profile(d, "t");
    EXPECT_DOUBLE_EQ(h.lens[1].centre_m.y(), 0.04);
    // The lens centre looks straight ahead in both eyes.
    for (Eye e : {Eye::Left, Eye::Right}) {
        const Vec2 c = h.lens[int(e)].centre_m;
        const Vec2 px{c.x() / h.viewport_width_m * 960, c.y() / h.viewport_height_m * 1080};
        EXPECT_LT(lens_tangent(h, e, px, 1).norm(), 1e-12);
    }
    auto fails = [&](auto edit, const std::string& part) {
        HmdDescription b = d;
        edit(b);
        return test::fails_with([&] { make_hmd_profile(b, "where"); }, part);
    };
    EXPECT_TRUE(fails([](HmdDescription& b) { b.lens_separation_m = 0.2; }, "where: lens separation"));
    EXPECT_TRUE(fails([](HmdDescription& b) { b.lens_separation_m = std::nan(""); }, "lens separation"));
    EXPECT_TRUE(fails([](HmdDescription& b) { b.lens_vertical_position_m = -0.01; }, "lens vertical position"));
    EXPECT_TRUE(fails([](HmdDescription& b) { b.screen_height_m = 0; }, "screen size"));
    EXPECT_TRUE(fails([](HmdDescription& b) { b.eye_to_screen_m = std::nan(""); }, "eye_to_screen_m"));
}
