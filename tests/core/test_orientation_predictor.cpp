#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "panoview/core/orientation_predictor.hpp"

using namespace panoview;

namespace {
constexpr TimeNs kFrameNs = 13'333'333;  // 75 Hz

// A head turning at a constant world-frame angular velocity from R0: exactly what the
// predictor models, so its prediction must be exact.
YprDeg turning(const Vec3& omega_deg_s, const YprDeg& start, double t_s) {
    const Vec3 phi = deg_to_rad(1.0) * omega_deg_s * t_s;
    const double a = phi.norm();
    const Mat3 step = a == 0 ? Mat3::Identity() : Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
    return ypr_from_rotation(step * rotation_from_ypr(start));
}
}  // namespace

TEST(Orientation, RotationAngleBetweenOrientations) {
    EXPECT_NEAR(rotation_angle_deg({0, 0, 0}, {10, 0, 0}), 10, 1e-9);
    EXPECT_NEAR(rotation_angle_deg({170, 0, 0}, {-170, 0, 0}), 20, 1e-9);  // across the seam
    EXPECT_NEAR(rotation_angle_deg({30, 10, 5}, {30, 10, 5}), 0, 1e-12);
    // Small angles stay accurate (an arccosine of the trace would not resolve 1e-6 deg).
    EXPECT_NEAR(rotation_angle_deg({0, 20, 0}, {0, 20 + 1e-6, 0}), 1e-6, 1e-9);
}

TEST(OrientationPredictor, ConstantAngularVelocityIsPredictedExactly) {
    // A yaw turn, then an oblique one (about an axis in no plane of the angles).
    for (const Vec3& omega : {Vec3(0, 0, 100), Vec3(40, -70, 90)}) {
        OrientationPredictor p;
        const YprDeg start{20, -10, 5};
        for (int i = 0; i < 6; ++i) p.observe(i * kFrameNs, turning(omega, start, i * kFrameNs * 1e-9));
        const TimeNs now = 5 * kFrameNs, ahead = 20'000'000;
        const YprDeg truth = turning(omega, start, double(now + ahead) * 1e-9);
        EXPECT_LT(rotation_angle_deg(p.predict(now + ahead), truth), 1e-6) << omega.transpose();
        EXPECT_LT((p.angular_velocity_deg_s() - omega).norm(), 1e-6) << p.angular_velocity_deg_s().transpose();
        // Without prediction the view would be 20 ms behind: 2 deg or more here.
        EXPECT_GT(rotation_angle_deg(p.predict(now), truth), 1.9);
    }
}

TEST(OrientationPredictor, AStillHeadStaysWhereItIs) {
    OrientationPredictor p;
    EXPECT_NEAR(rotation_angle_deg(p.predict(0), {0, 0, 0}), 0, 1e-12);  // nothing seen yet
    const YprDeg still{-35, 12, -4};
    p.observe(0, still);
    EXPECT_NEAR(rotation_angle_deg(p.predict(50'000'000), still), 0, 1e-9);  // one sample: no velocity
    for (int i = 1; i < 5; ++i) p.observe(i * kFrameNs, still);
    EXPECT_LT(p.angular_velocity_deg_s().norm(), 1e-9);
    EXPECT_NEAR(rotation_angle_deg(p.predict(4 * kFrameNs + 30'000'000), still), 0, 1e-9);
}

TEST(OrientationPredictor, TheHorizonIsBounded) {
    PredictorConfig c;
    c.max_horizon_ns = 30'000'000;
    OrientationPredictor p(c);
    const Vec3 omega(0, 0, 100);
    for (int i = 0; i < 4; ++i) p.observe(i * kFrameNs, turning(omega, {}, i * kFrameNs * 1e-9));
    const TimeNs newest = 3 * kFrameNs;
    const YprDeg at_bound = p.predict(newest + c.max_horizon_ns);
    EXPECT_NEAR(rotation_angle_deg(p.predict(newest + 1'000'000'000), at_bound), 0, 1e-9);  // 1 s ahead: the bound
    // Asked for a time before the newest sample: the newest sample, not extrapolated back.
    EXPECT_NEAR(rotation_angle_deg(p.predict(newest - 5'000'000), turning(omega, {}, newest * 1e-9)), 0, 1e-9);
}

TEST(OrientationPredictor, BrokenSamplesRestartTheFit) {
    const Vec3 omega(0, 0, 90);
    auto fill = [&](OrientationPredictor& p, TimeNs t0) {
        for (int i = 0; i < 4; ++i) p.observe(t0 + i * kFrameNs, turning(omega, {}, (t0 + i * kFrameNs) * 1e-9));
    };
    const YprDeg bad{std::nan(""), 0, 0};
    const YprDeg inf{0, INFINITY, 0};
    for (const YprDeg& b : {bad, inf}) {
        OrientationPredictor p;
        fill(p, 0);
        p.observe(4 * kFrameNs, b);
        EXPECT_EQ(p.samples(), 0u);
        EXPECT_TRUE(p.predict(5 * kFrameNs).is_finite());
        const YprDeg next{10, 0, 0};
        p.observe(5 * kFrameNs, next);  // one good sample: held, no velocity from before the break
        EXPECT_NEAR(rotation_angle_deg(p.predict(6 * kFrameNs), next), 0, 1e-9);
    }
    {  // time going backwards (a source restarted): the new sample starts over
        OrientationPredictor p;
        fill(p, 1'000'000'000);
        p.observe(0, {5, 0, 0});
        EXPECT_EQ(p.samples(), 1u);
        EXPECT_LT(p.angular_velocity_deg_s().norm(), 1e-12);
    }
    {  // a long gap (the source stalled): the velocity from before it is not used
        OrientationPredictor p;
        fill(p, 0);
        p.observe(3 * kFrameNs + 500'000'000, {0, 0, 0});
        EXPECT_EQ(p.samples(), 1u);
    }
}

TEST(OrientationPredictor, AGlitchIsNotAHeadTurn) {
    // A sample 150 deg off for one frame (a tracker's reset) would fit thousands of deg/s;
    // the speed is clamped, so the view never swings further than max_rate times the horizon.
    PredictorConfig c;
    OrientationPredictor p(c);
    for (int i = 0; i < 3; ++i) p.observe(i * kFrameNs, {0, 0, 0});
    p.observe(3 * kFrameNs, {150, 0, 0});
    EXPECT_NEAR(p.angular_velocity_deg_s().norm(), c.max_rate_deg_s, 1e-6);
    const double swing = rotation_angle_deg(p.predict(3 * kFrameNs + 20'000'000), {150, 0, 0});
    EXPECT_LE(swing, c.max_rate_deg_s * 0.020 + 1e-6);
}

TEST(OrientationPredictor, NoisySamplesStillPredictFarBetterThanNone) {
    // A 100 deg/s turn read with 0.05 deg of noise per axis (an IMU fusion's jitter): the
    // fit over the window keeps the prediction within a fraction of the 2 deg lag.
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 0.05);
    const Vec3 omega(0, 0, 100);
    OrientationPredictor p;
    double worst = 0, worst_without = 1e9;
    for (int i = 0; i < 200; ++i) {
        const double t = i * kFrameNs * 1e-9;
        YprDeg s = turning(omega, {0, 5, 0}, t);
        s.yaw += noise(rng);
        s.pitch += noise(rng);
        s.roll += noise(rng);
        p.observe(i * kFrameNs, s);
        if (i < 5) continue;
        const YprDeg truth = turning(omega, {0, 5, 0}, t + 0.020);
        worst = std::max(worst, rotation_angle_deg(p.predict(i * kFrameNs + 20'000'000), truth));
        worst_without = std::min(worst_without, rotation_angle_deg(s, truth));
    }
    EXPECT_LT(worst, 0.6) << worst << " " << worst_without;
    EXPECT_GT(worst_without, 1.7);
}

TEST(OrientationPredictor, TurnsAcrossTheSeamAndOverThePole) {
    // Yaw passing +-180 and pitch near 90: rotations, not angles, are extrapolated.
    for (const YprDeg& start : {YprDeg{175, 0, 0}, YprDeg{0, 85, 0}}) {
        const Vec3 omega = start.pitch > 80 ? Vec3(0, -100, 0) : Vec3(0, 0, 100);
        OrientationPredictor p;
        for (int i = 0; i < 5; ++i) p.observe(i * kFrameNs, turning(omega, start, i * kFrameNs * 1e-9));
        const double t = 4 * kFrameNs * 1e-9 + 0.030;
        EXPECT_LT(rotation_angle_deg(p.predict(4 * kFrameNs + 30'000'000), turning(omega, start, t)), 1e-5);
    }
}
