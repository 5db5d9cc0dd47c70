// The evaluation's measures on synthetic tracks and pictures with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "panoview/core/panorama_geometry.hpp"
#include "panoview/eval/measures.hpp"
#include "expect_error.hpp"
#include "test_frames.hpp"

using namespace panoview;
using namespace panoview::eval;

namespace {

// A yaw sweep at `speed` deg/s from t = 0 to t = seconds, sampled every ms.
Track yaw_ramp(double speed, double seconds) {
    Track t;
    for (TimeNs ns = 0; ns <= TimeNs(seconds * 1e9); ns += 1'000'000) t.push_back({ns, YprDeg{speed * double(ns) * 1e-9, 0, 0}});
    return t;
}

Signature flat(float grey) {
    Signature s;
    s.fill(grey);
    return s;
}

}  // namespace

TEST(BetaOff, ZeroForAnExactStampAndSignedOtherwise) {
    // A frame spliced exactly where the head was at capture: no error at all.
    const Track truth = yaw_ramp(47, 2);
    const TimeNs capture = 1'234'000'000;
    const YprDeg stamped = sample_at(truth, capture);
    const BetaOff exact = beta_off(stamped, sample_at(truth, capture));
    EXPECT_NEAR(exact.angle, 0, 1e-9);
    EXPECT_NEAR(exact.yaw, 0, 1e-9);
    // Stamped 21 ms late at 47 deg/s: about 1 deg, positive (shown ahead of the truth).
    const BetaOff late = beta_off(sample_at(truth, capture + 21'000'000), sample_at(truth, capture));
    EXPECT_NEAR(late.yaw, 47 * 0.021, 1e-6);
    EXPECT_NEAR(late.angle, 47 * 0.021, 1e-6);
    // Yaw wraps: 179 shown, -179 true is 2 deg off the other way, not 358.
    EXPECT_NEAR(beta_off(YprDeg{179, 0, 0}, YprDeg{-179, 0, 0}).yaw, -2, 1e-9);
    EXPECT_NEAR(beta_off(YprDeg{0, 3, 0}, YprDeg{0, -1, 0}).pitch, 4, 1e-9);
}

TEST(BetaOff, ParallaxVanishesWhereTheEyeSitsOnTheRotationCentre) {
    CameraModel cam = test::icub_camera(0, false);
    cam.extrinsics.t_head_eye_m = Vec3::Zero();
    const YprDeg truth{10, 5, 0}, hmd{25, -3, 0};
    for (double depth : {0.3, 0.5, 3.0, 0.0}) {
        EXPECT_NEAR(beta_with_parallax(cam, truth, truth, hmd, false, 3.0, depth), 0, 1e-6) << depth;
        // Shown 2 deg off in yaw (level): the error is those 2 deg, at any distance.
        EXPECT_NEAR(beta_with_parallax(cam, YprDeg{10, 0, 0}, YprDeg{12, 0, 0}, hmd, false, 3.0, depth), 2, 1e-6) << depth;
    }
}

TEST(BetaOff, ParallaxIsExactOnTheSphereAndGrowsNearer) {
    const CameraModel cam = test::icub_camera(0, false);  // off the neck's centre
    const YprDeg truth{0, 0, 0}, hmd{20, 0, 0};
    // Each eye's sphere is centred where that eye sits with the head at rest: a point on
    // it (3 m along the axis of an eye at rest) is drawn where it is from anywhere.
    EXPECT_NEAR(beta_with_parallax(cam, truth, truth, hmd, false, 3.0, 3.0), 0, 1e-6);
    // Nearer objects land wrongly once the head has turned (the eyes moved).
    const double half_m = beta_with_parallax(cam, truth, truth, hmd, false, 3.0, 0.5);
    const double third_m = beta_with_parallax(cam, truth, truth, hmd, false, 3.0, 0.3);
    EXPECT_GT(half_m, 0.3);
    EXPECT_GT(third_m, half_m);
    // Unturned, nothing moved: exact at every depth.
    EXPECT_NEAR(beta_with_parallax(cam, truth, truth, truth, false, 3.0, 0.3), 0, 1e-6);
    // Direct mode draws along the eye's axis at the HMD pose: 20 deg off for far points.
    EXPECT_NEAR(beta_with_parallax(cam, truth, truth, hmd, true, 3.0, 0.0), 20, 1e-6);
}

// The depth-aware panorama: with the true range, exact from any eye position, the head
// turned and stepped; with a range 2 % off, a small error; unknown, the sphere's.
TEST(BetaWithDepth, TrueRangeIsExactFromAnywhere) {
    CameraModel cam;
    cam.intrinsics = CameraIntrinsics::ideal(640, 480, 60);
    cam.extrinsics.t_head_eye_m = Vec3(0.054, 0.034, 0.082);
    const YprDeg truth{5, -3, 0}, hmd{25, 5, 0};
    const Vec3 step(0.02, 0.1, -0.01);
    for (double depth : {0.3, 0.5, 1.0, 3.0}) {
        EXPECT_NEAR(beta_with_depth(cam, truth, truth, hmd, 3.0, depth, depth, step), 0, 1e-6) << depth;
        EXPECT_GT(beta_with_parallax(cam, truth, truth, hmd, false, 3.0, depth, step), depth < 1 ? 1.0 : 0.0) << depth;
        EXPECT_DOUBLE_EQ(beta_with_depth(cam, truth, truth, hmd, 3.0, depth, 0.0, step),
                         beta_with_parallax(cam, truth, truth, hmd, false, 3.0, depth, step));
    }
    const double off = beta_with_depth(cam, truth, truth, hmd, 3.0, 0.5, 0.51, step);
    EXPECT_GT(off, 0.01);
    EXPECT_LT(off, 0.5);
    // The stamp's own error is not depth's to fix: 2 deg off stays about 2 deg off.
    EXPECT_NEAR(beta_with_depth(cam, YprDeg{10, 0, 0}, YprDeg{12, 0, 0}, YprDeg{10, 0, 0}, 3.0, 3.0, 3.0), 2, 0.1);
    // The sway stays within +-10 cm sideways.
    for (double t = 0; t < 30; t += 0.37) EXPECT_LE(std::abs(head_sway_m(t).y()), 0.1 + 1e-12);
}

TEST(LookBack, FindsWhenTheOperatorLookedThere) {
    const Track hmd = yaw_ramp(30, 3);  // 30 deg/s
    // At t = 2 s the image shows where the head was 300 ms earlier.
    const TimeNs t = 2'000'000'000;
    const YprDeg looks = sample_at(hmd, t - 300'000'000);
    const TimeNs back = look_back_ns(hmd, t, looks);
    // The search stops at the first pose within 0.5 deg (1/60 s at 30 deg/s): 284-300 ms.
    EXPECT_LE(back, 300'000'000);
    EXPECT_GE(back, 300'000'000 - 18'000'000);
    // Exactly where the head is now: no latency.
    EXPECT_EQ(look_back_ns(hmd, t, sample_at(hmd, t)), 0);
    // Somewhere it never looked: the closest within the horizon (the track's start).
    EXPECT_EQ(look_back_ns(hmd, t, YprDeg{-40, 0, 0}), t);
    EXPECT_TRUE(test::fails_with([&] { look_back_ns({}, t, looks); }, "empty track"));
}

TEST(Film, CountsFilmFramesFromOnsetToChange) {
    // The head rests for a second, then turns at 60 deg/s; the picture changes 100 ms
    // (6 film frames) after the head left 0.5 deg from rest.
    const TimeNs t0 = 0;
    std::vector<YprDeg> hmd_at;
    std::size_t onset = 0;
    for (std::size_t k = 0; k < 180; ++k) {
        const double t = double(k) / 60.0;
        const double yaw = t < 1.0 ? 0.0 : 60.0 * (t - 1.0);
        if (!onset && yaw >= 0.5) onset = k;
        hmd_at.push_back(YprDeg{yaw, 0, 0});
    }
    ASSERT_GT(onset, 0u);
    std::vector<View> views;
    for (std::size_t k = 0; k < 180; ++k) {
        const bool changed = k >= onset + 6;
        // Displayed a little before each film frame, so the film sees it there.
        views.push_back({TimeNs(k) * kFilmFrameNs - 1'000'000, flat(changed ? 120.f : 100.f)});
    }
    views.front().t = 0;
    const FilmResult r = film(views, hmd_at, t0);
    ASSERT_EQ(r.latency_ms.size(), 1u);
    EXPECT_NEAR(r.latency_ms[0], 100.0, 1e-9);
    EXPECT_EQ(r.discarded, 0u);
}

TEST(Film, DiscardsAnOnsetWhosePictureWasStillChanging) {
    std::vector<YprDeg> hmd_at;
    std::vector<View> views;
    for (std::size_t k = 0; k < 120; ++k) {
        const double t = double(k) / 60.0;
        hmd_at.push_back(YprDeg{t < 1.0 ? 0.0 : 60.0 * (t - 1.0), 0, 0});
        // The robot still settling: the picture jumps by 10 grey levels every film frame.
        views.push_back({TimeNs(k) * kFilmFrameNs, flat(k % 2 ? 110.f : 100.f)});
    }
    const FilmResult r = film(views, hmd_at, 0);
    EXPECT_TRUE(r.latency_ms.empty());
    EXPECT_EQ(r.discarded, 1u);
}

TEST(Film, NeedsHalfASecondAtRestBeforeAnOnset) {
    std::vector<YprDeg> hmd_at;
    std::vector<View> views;
    for (std::size_t k = 0; k < 120; ++k) {
        const double t = double(k) / 60.0;
        hmd_at.push_back(YprDeg{t < 0.3 ? 0.0 : 60.0 * (t - 0.3), 0, 0});  // rested 0.3 s only
        views.push_back({TimeNs(k) * kFilmFrameNs, flat(k > 40 ? 150.f : 100.f)});
    }
    const FilmResult r = film(views, hmd_at, 0);
    EXPECT_TRUE(r.latency_ms.empty());
    EXPECT_EQ(r.discarded, 0u);
}

TEST(Signature, MeanGreyOfTheLeftEyesCentre) {
    Image img(64, 64, PixelFormat::Rgba8);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            std::uint8_t* p = img.pixels.data() + (std::size_t(y) * 64 + x) * 4;
            const std::uint8_t v = x < 32 ? 200 : 0;  // the right eye's half does not count
            p[0] = p[1] = p[2] = v;
            p[3] = 255;
        }
    const Signature s = signature(img);
    for (float v : s) EXPECT_NEAR(v, 200.f, 0.01f);
    EXPECT_NEAR(signature_diff(s, flat(190.f)), 10.0, 1e-4);
    EXPECT_TRUE(test::fails_with([&] { signature(Image(64, 64, PixelFormat::Bgr8)); }, "RGBA"));
}

TEST(FillEpisodes, EachUnseenStretchEndedByACoveringFrame) {
    const std::vector<std::pair<TimeNs, bool>> covered{
        {0, true}, {10'000'000, false}, {20'000'000, false}, {45'000'000, true},  // 35 ms
        {50'000'000, false}, {60'000'000, true},                                  // 10 ms
        {70'000'000, false}, {80'000'000, false}};                                // open: left out
    const auto e = fill_episodes_ms(covered);
    ASSERT_EQ(e.size(), 2u);
    EXPECT_NEAR(e[0], 35, 1e-9);
    EXPECT_NEAR(e[1], 10, 1e-9);
    EXPECT_TRUE(fill_episodes_ms({}).empty());
}

TEST(SignedRange, TheCentralNinetyFivePercentAndTheExtremes) {
    std::vector<double> v;
    for (int i = 0; i <= 400; ++i) v.push_back(-10.0 + 0.05 * i);  // -10 .. +10 evenly
    v.push_back(40);                                                 // one outlier
    const SignedRange r = signed_range(v);
    EXPECT_EQ(r.n, 402u);
    EXPECT_NEAR(r.p2_5, -9.5, 0.06);
    EXPECT_NEAR(r.p97_5, 9.55, 0.06);  // the outlier moves the extremes, barely the percentile
    EXPECT_EQ(r.min, -10);
    EXPECT_EQ(r.max, 40);
    EXPECT_DOUBLE_EQ(quantile({1, 2, 3, 4}, 0.5), 2.5);
    EXPECT_DOUBLE_EQ(quantile({7}, 0.975), 7);
    EXPECT_EQ(signed_range({}).n, 0u);
    EXPECT_TRUE(test::fails_with([] { quantile({}, 0.5); }, "no values"));
    EXPECT_TRUE(test::fails_with([] { quantile({1}, 1.5); }, "[0, 1]"));
}

TEST(Stat, PopulationFigures) {
    const Stat s = stat({1, -1, 3, -3});
    EXPECT_EQ(s.n, 4u);
    EXPECT_NEAR(s.mean, 0, 1e-12);
    EXPECT_NEAR(s.rms, std::sqrt(5.0), 1e-12);
    EXPECT_NEAR(s.sd, std::sqrt(5.0), 1e-12);
    EXPECT_EQ(s.min, -3);
    EXPECT_EQ(s.max, 3);
    EXPECT_EQ(stat({}).n, 0u);
}
