#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "panoview/core/safety_guard.hpp"

using namespace panoview;

// Whatever it is sent, the setpoint stays inside the limits less the margin, and moves at
// most at the velocity limit (the simulated head's tests drive it through the mechanics).
TEST(SafetyGuard, SetpointStaysInsideTheSafeLimitsAndUnderTheVelocity) {
    GuardConfig g;
    SafetyGuard guard(g);
    const HeadLimits s = guard.safe_limits();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> any(-400, 400);
    YprDeg prev = guard.setpoint();
    for (int k = 1; k <= 2000; ++k) {
        const TimeNs t = TimeNs(k) * 10'000'000;
        guard.command({any(rng), any(rng), any(rng)}, t);
        guard.step(t, 0.01);
        const YprDeg p = guard.setpoint();
        ASSERT_TRUE(s.contains(p)) << k;
        for (int i = 0; i < 3; ++i) ASSERT_LE(std::abs(p.axis(i) - prev.axis(i)), g.max_velocity_deg_s.axis(i) * 0.01 + 1e-9) << k;
        prev = p;
    }
    EXPECT_GT(guard.clamped(), 0u);
    EXPECT_EQ(guard.rejections().count("outside the angle ranges"), 1u);
}

// Nothing streams to the head (before first contact, after the watchdog): the setpoint is
// where the head stands, at rest, so the next command starts there; a measured pose outside
// the safe range is clamped into it; a non-finite reading changes nothing.
TEST(SafetyGuard, HoldAtTheMeasuredPoseStartsTheNextCommandThere) {
    GuardConfig g;
    SafetyGuard guard(g);
    guard.hold_at({25, 8, 0});
    EXPECT_DOUBLE_EQ(guard.setpoint().yaw, 25);
    EXPECT_DOUBLE_EQ(guard.setpoint().pitch, 8);
    EXPECT_DOUBLE_EQ(guard.target().yaw, 25);  // no command yet: nowhere else to go
    ASSERT_TRUE(guard.command({0, 0, 0}, 0));
    guard.step(10'000'000, 0.01);
    // One 10 ms step from rest: at most the acceleration limit's worth, not a jump to 0.
    EXPECT_GT(guard.setpoint().yaw, 25 - 600 * 0.01 * 0.01 - 1e-9);
    EXPECT_LT(guard.setpoint().yaw, 25);
    guard.hold_at({1000, 0, 0});
    EXPECT_DOUBLE_EQ(guard.setpoint().yaw, guard.safe_limits().yaw_max);
    guard.hold_at({std::nan(""), 0, 0});
    EXPECT_DOUBLE_EQ(guard.setpoint().yaw, guard.safe_limits().yaw_max);
}
