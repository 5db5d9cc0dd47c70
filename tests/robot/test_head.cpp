#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "panoview/robot/command_tracker.hpp"
#include "panoview/robot/head.hpp"
#include "panoview/robot/source.hpp"
#include "test_frames.hpp"

using namespace panoview;
using namespace panoview::robot;

namespace {

constexpr TimeNs kMs = 1'000'000;

bool inside(const HeadLimits& l, const YprDeg& o) { return l.contains(o); }

}  // namespace

// Whatever it is sent, the head never leaves its limits, and the guarded setpoint obeys
// the velocity and acceleration limits.
TEST(SafetyGuard, LimitsHoldForRandomAndAdversarialCommands) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> any(-400, 400), unit(0, 1);
    for (const char* preset : {"stock", "direct"}) {
        GuardConfig g;
        SimulatedHead head(g, MechanicsConfig::preset(preset), EncoderConfig{}, 0);
        const HeadLimits L = g.limits, S = head.guard().safe_limits();
        YprDeg prev = head.guard().setpoint(), prev_v{0, 0, 0};
        int edge_stops = 0;
        for (int k = 0; k < 20000; ++k) {
            const TimeNs t = k * kMs;
            if (k % 3 == 0) {
                YprDeg c;
                const double u = unit(rng);
                if (u < 0.1) c = {std::nan(""), 0, 0};
                else if (u < 0.2) c = {INFINITY, -INFINITY, 0};
                else if (u < 0.4) c = {(k / 30) % 2 ? 1e6 : -1e6, (k / 7) % 2 ? 90.0 : -90.0, 180};  // bang-bang at the stops
                else c = {any(rng), any(rng) / 4, any(rng)};
                head.command(c, t);
            }
            head.advance_to(t);
            const YprDeg s = head.guard().setpoint();
            ASSERT_TRUE(inside(S, s)) << "setpoint left the safe range at " << k;
            ASSERT_TRUE(inside(L, head.actual())) << "joints left the limits at " << k;
            if (k > 0) {
                const double vy = (s.yaw - prev.yaw) / 1e-3, vp = (s.pitch - prev.pitch) / 1e-3;
                EXPECT_LE(std::abs(vy), g.max_velocity_deg_s.yaw + 1e-6);
                EXPECT_LE(std::abs(vp), g.max_velocity_deg_s.pitch + 1e-6);
                // Only a stop at the safe range's edge may brake harder (the limit wins).
                auto edge = [&](double y) { return std::abs(y - S.yaw_min) < 1e-9 || std::abs(y - S.yaw_max) < 1e-9; };
                const bool at_edge = edge(s.yaw) || edge(prev.yaw);
                if (!at_edge) EXPECT_LE(std::abs(vy - prev_v.yaw) / 1e-3, g.max_accel_deg_s2.yaw * 1.01 + 1e-3);
                else ++edge_stops;
                prev_v = {vy, vp, 0};
            }
            prev = s;
        }
        EXPECT_GT(head.guard().rejections().at("non-finite"), 0u);
        EXPECT_GT(head.guard().clamped(), 0u);
        RecordProperty(std::string("edge_stops_") + preset, std::to_string(edge_stops));
    }
}

TEST(SafetyGuard, RejectsMalformedAndOldCommandsWithAReason) {
    SafetyGuard g{GuardConfig{}};
    EXPECT_FALSE(g.command({std::nan(""), 0, 0}, 10));
    EXPECT_FALSE(g.command({0, 91, 0}, 10));
    EXPECT_TRUE(g.command({10, 0, 0}, 20));
    EXPECT_FALSE(g.command({11, 0, 0}, 15));  // older than the last
    EXPECT_EQ(g.rejections().at("non-finite"), 1u);
    EXPECT_EQ(g.rejections().at("outside the angle ranges"), 1u);
    EXPECT_EQ(g.rejections().at("older than the last command"), 1u);
    EXPECT_TRUE(g.command({100, 0, 0}, 30));  // clamped, not refused
    EXPECT_DOUBLE_EQ(g.target().yaw, 44);     // 45 minus the 1 degree margin
}

TEST(SafetyGuard, WatchdogHoldsOrReturnsToCentre) {
    for (auto mode : {GuardConfig::Watchdog::Hold, GuardConfig::Watchdog::ReturnToCentre}) {
        GuardConfig g;
        g.watchdog = mode;
        g.watchdog_ns = 300 * kMs;
        SimulatedHead head(g, MechanicsConfig::direct(), EncoderConfig{}, 0);
        head.command({40, 15, 0}, 0);
        head.advance_to(200 * kMs);  // moving when commands stop
        const double moving_at = head.guard().setpoint().yaw;
        EXPECT_GT(moving_at, 5);
        EXPECT_LT(moving_at, 39);
        head.advance_to(450 * kMs);
        EXPECT_TRUE(head.guard().watchdog_engaged());
        head.advance_to(3000 * kMs);
        if (mode == GuardConfig::Watchdog::Hold) {
            const double held = head.guard().setpoint().yaw;
            EXPECT_LT(held, 39.0);  // it did not carry on to the stale target
            head.advance_to(4000 * kMs);
            EXPECT_NEAR(head.guard().setpoint().yaw, held, 1e-6);
        } else {
            head.advance_to(10000 * kMs);
            EXPECT_NEAR(head.guard().setpoint().yaw, 0, 1e-6);
            EXPECT_NEAR(head.guard().setpoint().pitch, 0, 1e-6);
        }
        head.command({-10, 0, 0}, 10001 * kMs);  // a new command re-arms it
        EXPECT_FALSE(head.guard().watchdog_engaged());
    }
}

// The presets produce the configured response: the stock controller's vertical slew
// makes a 12 degree nod take about half a second; the direct controller does not.
TEST(Mechanics, PresetsGiveTheConfiguredResponse) {
    auto time_to_reach = [](const MechanicsConfig& m, YprDeg step, int axis_i) {
        GuardConfig g;
        g.watchdog_ns = 100'000 * kMs;
        SimulatedHead head(g, m, EncoderConfig{}, 0);
        head.command(step, 0);
        const double goal = axis_i == 0 ? step.yaw : step.pitch;
        for (TimeNs t = 0; t < 5000 * kMs; t += kMs) {
            head.advance_to(t);
            const double v = axis_i == 0 ? head.actual().yaw : head.actual().pitch;
            if (std::abs(v - goal) < 0.1 * std::abs(goal)) return ns_to_ms(t);
        }
        return 1e9;
    };
    const double stock_pitch = time_to_reach(MechanicsConfig::stock(), {0, 12, 0}, 1);
    const double direct_pitch = time_to_reach(MechanicsConfig::direct(), {0, 12, 0}, 1);
    const double stock_yaw = time_to_reach(MechanicsConfig::stock(), {12, 0, 0}, 0);
    EXPECT_NEAR(stock_pitch, 40 + 0.9 * 12 / 25.0 * 1000 + 50, 80);  // delay + slew + lag
    EXPECT_LT(direct_pitch, 350);  // bound by the guard's 120 deg/s, 600 deg/s^2 and the 20 ms delay
    EXPECT_LT(direct_pitch, 0.7 * stock_pitch);
    EXPECT_LT(stock_yaw, stock_pitch);
    RecordProperty("stock_pitch_ms", std::to_string(stock_pitch));
    RecordProperty("direct_pitch_ms", std::to_string(direct_pitch));

    // A pure delay: nothing moves before it has passed.
    MechanicsConfig d;
    d.delay_ns = 200 * kMs;
    GuardConfig g;
    SimulatedHead head(g, d, EncoderConfig{}, 0);
    head.command({10, 0, 0}, 0);
    head.advance_to(199 * kMs);
    EXPECT_DOUBLE_EQ(head.actual().yaw, 0);
    head.advance_to(260 * kMs);
    EXPECT_GT(head.actual().yaw, 0);
}

TEST(Encoders, RateNoiseQuantisationAndOffset) {
    EncoderConfig e;
    e.rate_hz = 100;
    e.quantum_deg = 0.25;
    e.stamp_offset_ns = 3 * kMs;
    SimulatedHead head(GuardConfig{}, MechanicsConfig::direct(), e, 0);
    head.command({20, 0, 0}, 0);
    head.advance_to(1000 * kMs);
    const auto s = head.take_encoder_samples();
    ASSERT_GE(s.size(), 100u);
    for (std::size_t i = 1; i < s.size(); ++i) EXPECT_EQ(s[i].time_ns - s[i - 1].time_ns, 10 * kMs);
    EXPECT_EQ(s[0].time_ns, 3 * kMs);
    for (const auto& x : s) EXPECT_DOUBLE_EQ(std::fmod(x.ypr.yaw, 0.25), 0.0);
    EXPECT_TRUE(head.take_encoder_samples().empty());

    EncoderConfig n;
    n.noise_deg = 0.5;
    SimulatedHead h2(GuardConfig{}, MechanicsConfig::direct(), n, 0);
    h2.advance_to(5000 * kMs);
    double sq = 0;
    const auto s2 = h2.take_encoder_samples();
    for (const auto& x : s2) sq += x.ypr.pitch * x.ypr.pitch;
    EXPECT_NEAR(std::sqrt(sq / s2.size()), 0.5, 0.06);
}

// Δt1 on the robot: a step is reached when the head gets within the tolerance of it (later
// with the stock controller than the direct one); a target outside the limits counts as
// reached at the limit; a continuous sweep is tracked with a steady lag; commands the
// head went past are superseded, not echoed late.
TEST(CommandTracker, EchoesWhenTheHeadReachesEachCommand) {
    auto reach_ms = [](const MechanicsConfig& m, YprDeg step) {
        GuardConfig g;
        g.watchdog_ns = 100'000 * kMs;
        SimulatedHead head(g, m, EncoderConfig{}, 0);
        CommandTracker tracker(head.guard().safe_limits());
        EXPECT_TRUE(head.command(step, 0));
        tracker.applied(-5 * kMs, step, 0);  // sampled 5 ms before (operator clock)
        for (TimeNs t = 0; t < 5000 * kMs; t += 10 * kMs) {
            head.advance_to(t);
            for (const auto& s : head.take_encoder_samples())
                for (const auto& r : tracker.sample(s.time_ns, s.ypr)) {
                    EXPECT_EQ(r.operator_time_ns, -5 * kMs);
                    EXPECT_EQ(r.applied_ns, 0);
                    return ns_to_ms(r.reached_ns);
                }
        }
        return 1e9;
    };
    const double stock = reach_ms(MechanicsConfig::stock(), {0, 12, 0});
    const double direct = reach_ms(MechanicsConfig::direct(), {0, 12, 0});
    EXPECT_GT(stock, 400);
    EXPECT_LT(stock, 900);
    EXPECT_LT(direct, 0.7 * stock);
    EXPECT_LT(reach_ms(MechanicsConfig::direct(), {90, 0, 0}), 1500);  // clamped: reached at the limit
    RecordProperty("stock_nod_reached_ms", std::to_string(stock));
    RecordProperty("direct_nod_reached_ms", std::to_string(direct));

    // A yaw sine commanded at 30 Hz: each echo's lag stays near the mechanics' lag.
    GuardConfig g;
    SimulatedHead head(g, MechanicsConfig::direct(), EncoderConfig{}, 0);
    CommandTracker tracker(head.guard().safe_limits());
    std::vector<double> lags;
    for (TimeNs t = 0; t < 6000 * kMs; t += 33 * kMs) {
        const YprDeg target{20 * std::sin(2 * M_PI * ns_to_ms(t) / 4000.0), 0, 0};
        head.command(target, t);
        tracker.applied(t, target, t);
        head.advance_to(t + 33 * kMs);
        for (const auto& s : head.take_encoder_samples())
            for (const auto& r : tracker.sample(s.time_ns, s.ypr))
                if (t > 1000 * kMs) lags.push_back(ns_to_ms(r.reached_ns - r.operator_time_ns));
    }
    ASSERT_GT(lags.size(), 50u);
    std::sort(lags.begin(), lags.end());
    EXPECT_GT(lags[lags.size() / 2], 10);
    EXPECT_LT(lags[lags.size() / 2], 300);
    EXPECT_LT(tracker.outstanding(), 20u);

    CommandTracker t2(HeadLimits::icub());
    t2.applied(0, {10, 0, 0}, 0);
    EXPECT_TRUE(t2.sample(10 * kMs, {0, 0, 0}).empty());
    EXPECT_TRUE(t2.sample(20 * kMs, {std::nan(""), 0, 0}).empty());  // a broken sample completes nothing
    EXPECT_TRUE(t2.sample(6000 * kMs, {10, 0, 0}).empty());          // expired meanwhile
    EXPECT_EQ(t2.expired(), 1u);
}

// Coverage over time: grows with new head poses, never with repeated ones, and ends where
// the batch computation does.
TEST(Coverage, GrowsWithNewPosesAndMatchesTheBatchFigure) {
    const CameraModel cam = test::icub_camera(0, true);
    const HeadLimits L = HeadLimits::icub();
    CoverageTracker t(cam, L, 1.0);
    EXPECT_EQ(t.fraction(), 0.0);
    t.add({0, 0, 0});
    const double one = t.fraction();
    EXPECT_GT(one, 0.1);
    EXPECT_LT(one, 0.5);
    t.add({0, 0, 0});
    EXPECT_EQ(t.fraction(), one);
    std::vector<StampedFrame> frames;
    CoverageTracker all(cam, L, 0.5);
    for (const YprDeg h : {YprDeg{0, 0, 0}, YprDeg{L.yaw_max, L.pitch_max, 0}, YprDeg{L.yaw_min, L.pitch_min, 0},
                           YprDeg{L.yaw_min, L.pitch_max, 0}, YprDeg{L.yaw_max, L.pitch_min, 0}}) {
        const double before = all.fraction();
        all.add(h);
        EXPECT_GT(all.fraction(), before);
        StampedFrame f;
        f.stamp.eye = Eye::Left;
        f.stamp.head = h;
        frames.push_back(f);
        f.stamp.eye = Eye::Right;  // the right eye's frames do not count
        f.stamp.head = {0, 0, 0};
        frames.push_back(f);
    }
    EXPECT_DOUBLE_EQ(reachable_coverage(frames, cam, L), all.fraction());
    EXPECT_GT(all.fraction(), 0.8);
}
