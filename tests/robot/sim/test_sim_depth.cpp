// Depth on the robot side: the simulator's true range against geometry, and the stereo
// matcher (OpenCV's semi-global matching on the rectified pair) against that truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "expect_error.hpp"
#include "gl_fixture.hpp"
#include "panoview/core/panorama_geometry.hpp"
#include "panoview/robot/stereo_depth.hpp"
#include "panoview/sim/scene_renderer.hpp"

using namespace panoview;
using test::GlTest;

namespace {

std::array<CameraModel, 2> cams() { return {test::icub_camera(0, true), test::icub_camera(1, true)}; }

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(p * double(v.size())))];
}

}  // namespace

class SimDepth : public GlTest {};

// The true range of the 0.33 m box's front face, where the camera model puts it.
TEST_F(SimDepth, TrueRangeIsTheGeometricDistance) {
    const auto c = cams();
    sim::SceneRenderer r(robot::builtin_room(robot::default_photo_dir()), c, PANOVIEW_TEST_SHADER_DIR, true, 2, true);
    for (const YprDeg head : {YprDeg{0, -15, 0}, YprDeg{-12, -18, 3}}) {
        for (int e = 0; e < 2; ++e) {
            DepthImage d;
            r.render(e, head, &d);
            ASSERT_EQ(d.width, 320);
            ASSERT_EQ(d.height, 240);
            const PlacedCamera pc = place_camera(c[e], head);
            const Vec3 centre = rotation_from_ypr(head) * c[e].extrinsics.t_head_eye_m;  // world (neck at origin)
            // Points on the box's front face (x = 0.30, |y + 0.07|, |z + 0.03| < 0.03).
            int checked = 0;
            for (double y = -0.09; y <= -0.05; y += 0.01)
                for (double z = -0.05; z <= -0.01; z += 0.01) {
                    const Vec3 P(0.30, y, z);
                    const auto px = project_point(c[e].intrinsics, pc.R_world_cam.transpose() * (P - centre));
                    if (!px || px->x() < 1 || px->y() < 1 || px->x() > 638 || px->y() > 478) continue;
                    const std::uint16_t mm = d.at(int(px->x() / 2), int(px->y() / 2));
                    EXPECT_NEAR(mm * 1e-3, (P - centre).norm(), 0.004) << "eye " << e << " at " << P.transpose();
                    ++checked;
                }
            EXPECT_GE(checked, 9);
        }
    }
    // Nothing behind the room's walls: everything is known.
    DepthImage d;
    r.render(0, {}, &d);
    EXPECT_EQ(d.known(), d.range_mm.size());
    sim::SceneRenderer plain(robot::builtin_room(robot::default_photo_dir()), c, PANOVIEW_TEST_SHADER_DIR, true);
    EXPECT_TRUE(test::fails_with([&] { plain.render(0, {}, &d); }, "without range"));
}

// A stereo pair of the simulator's room gives depth within a stated error of the truth
// (docs/depth.md): of the pixels whose truth is known, at least a quarter matched (the
// room's plain walls and ceiling have no texture to match: measured 32-52 %), and of those
// the range within 3 % (median) and 15 % (90th percentile) of the truth at every distance.
TEST_F(SimDepth, StereoPairGivesRangeNearTheTruth) {
    const auto c = cams();
    sim::SceneRenderer r(robot::builtin_room(robot::default_photo_dir()), c, PANOVIEW_TEST_SHADER_DIR, true, 2, true);
    robot::StereoDepth stereo(c);
    EXPECT_NEAR(stereo.baseline_m(), 0.068, 1e-3);
    struct Band {
        double lo, hi;
        std::vector<double> rel;
        std::size_t truth = 0;
    };
    std::vector<Band> bands{{0.25, 0.6, {}}, {0.6, 1.5, {}}, {1.5, 5.0, {}}};
    for (const YprDeg head : {YprDeg{0, 0, 0}, YprDeg{10, -20, 0}, YprDeg{-15, -25, 2}, YprDeg{25, 5, 0}}) {
        std::array<DepthImage, 2> truth;
        const Image left = r.render(0, head, &truth[0]);
        const Image right = r.render(1, head, &truth[1]);
        const auto est = stereo.compute(left, right);
        for (int e = 0; e < 2; ++e)
            for (std::size_t i = 0; i < truth[e].range_mm.size(); ++i) {
                const double t = truth[e].range_mm[i] * 1e-3;
                for (Band& b : bands)
                    if (t >= b.lo && t < b.hi) {
                        ++b.truth;
                        if (est[e].range_mm[i] != 0) b.rel.push_back(std::abs(est[e].range_mm[i] * 1e-3 - t) / t);
                    }
            }
    }
    for (const Band& b : bands) {
        const double matched = double(b.rel.size()) / double(std::max<std::size_t>(1, b.truth));
        const double med = percentile(b.rel, 0.5), p90 = percentile(b.rel, 0.9);
        std::printf("%.2f-%.2f m: %zu true pixels, %.0f %% matched, relative error median %.2f %%, p90 %.2f %%\n", b.lo,
                    b.hi, b.truth, 100 * matched, 100 * med, 100 * p90);
        EXPECT_GT(b.truth, 500u);
        EXPECT_GT(matched, 0.25) << b.lo;
        EXPECT_LT(med, 0.03) << b.lo;
        EXPECT_LT(p90, 0.15) << b.lo;
    }
}

// The robot side's pairing: only a pair that agrees in exposure and head gets depth.
TEST_F(SimDepth, OnlyAgreeingPairsGetDepth) {
    const auto c = cams();
    sim::SceneRenderer r(robot::builtin_room(robot::default_photo_dir()), c, PANOVIEW_TEST_SHADER_DIR, true);
    auto frame = [&](int e, TimeNs t, YprDeg head) {
        StampedFrame f;
        f.stamp = {Eye(e), 0, t, head};
        f.image = std::make_shared<Image>(r.render(e, head));
        return f;
    };
    robot::StereoDepth stereo(c);
    std::vector<StampedFrame> frames{frame(0, 1000, {}), frame(1, 1000, {})};
    EXPECT_EQ(stereo.attach(frames), 1);
    EXPECT_TRUE(frames[0].depth && frames[1].depth);
    std::vector<StampedFrame> skewed{frame(0, 0, {}), frame(1, 20'000'000, {})};
    EXPECT_EQ(stereo.attach(skewed), 0);
    std::vector<StampedFrame> turned{frame(0, 0, {}), frame(1, 0, {2, 0, 0})};
    EXPECT_EQ(stereo.attach(turned), 0);
    std::vector<StampedFrame> one{frame(0, 0, {})};
    EXPECT_EQ(stereo.attach(one), 0);
    EXPECT_FALSE(turned[0].depth);
    // Images that do not fit, and cameras that are no pair, are named.
    Image small(64, 48, PixelFormat::Bgr8);
    EXPECT_TRUE(test::fails_with([&] { stereo.compute(small, small); }, "does not fit"));
    std::array<CameraModel, 2> same = c;
    same[1].extrinsics = same[0].extrinsics;
    EXPECT_TRUE(test::fails_with([&] { robot::StereoDepth x(same); }, "baseline"));
}
