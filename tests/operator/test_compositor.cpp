// The display loop core, end to end in one process over real loopback sockets: a
// replayed robot streams frames, the compositor splices and renders at its refresh,
// and streams guarded head commands back.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "gl_fixture.hpp"
#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/operator/compositor.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "panoview/io/recording.hpp"
#include "panoview/operator/openhmd_pose.hpp"
#include "panoview/operator/replay.hpp"
#include "panoview/operator/view_recorder.hpp"
#include "panoview/robot/replay_source.hpp"
#include "expect_error.hpp"

using namespace panoview;
using test::GlTest;

namespace {
constexpr TimeNs kMs = 1'000'000;
}

class Compositor : public GlTest {};

TEST_F(Compositor, FramesFlowCommandsStayInsideTheLimitsAndModesSwitch) {
    robot::ReplaySource src(std::string(PANOVIEW_TEST_ASSET_DIR) + "/demo", 30, 100, monotonic_now_ns());
    net::RobotEndpoint::Config rc;
    rc.host = "127.0.0.1";
    rc.port = 0;
    rc.description.limits = HeadLimits::icub();
    rc.description.cameras = src.cameras();
    net::RobotEndpoint robot(rc);
    std::mutex mu;
    std::vector<YprDeg> commands;
    robot.on_head_command([&](const net::HeadCommand& c) {
        std::lock_guard<std::mutex> lk(mu);
        commands.push_back(c.target);
    });
    net::OperatorEndpoint::Config oc;
    oc.host = "127.0.0.1";
    oc.port = robot.port();
    net::OperatorEndpoint link(oc);
    ASSERT_TRUE(link.wait_connected(5'000'000'000));
    const auto desc = link.description();
    ASSERT_TRUE(desc);

    // A reduced panel (the display loop's rate on llvmpipe is not what this checks).
    const auto& K = desc->cameras[0].intrinsics;
    renderer::PanoramaRenderer r(config(2048, 1024), desc->cameras, HmdProfile::pinhole(320, 240, K.fx * 0.5, 159.5, 119.5));
    // 80 deg of yaw amplitude: far beyond the iCub's 45.
    op::ScriptedMotion motion(op::ScriptedMotion::Kind::Freeform, 80, 1.0, monotonic_now_ns());
    op::CompositorConfig cfg;
    cfg.sample_pose_late = false;  // the pose at exactly the given time, for the recentring check
    op::Compositor comp(r, &link, motion, cfg);

    int spliced = 0, frames = 0;
    // 2.5 s, or longer until enough has flowed: a slow machine (a sanitized build beside
    // other tests drew 2 frames in 2.5 s) is not what this checks, a stalled one is.
    const TimeNs t0 = monotonic_now_ns(), end = t0 + 2500 * kMs, deadline = t0 + 60'000 * kMs;
    auto enough = [&] { return frames > 20 && spliced > 10 && comp.commands_sent() > 10u; };
    while (monotonic_now_ns() < end || (!enough() && monotonic_now_ns() < deadline)) {
        const TimeNs now = monotonic_now_ns();
        std::vector<StampedFrame> out;
        std::vector<robot::EncoderSample> states;
        src.advance_to(now, out, states);
        for (const auto& f : out) robot.send_frame(f);
        const op::DisplayFrame d = comp.frame(now);
        spliced += d.spliced;
        ++frames;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_GT(frames, 20);
    EXPECT_GT(spliced, 10);  // frames flowed through the network into the atlases
    EXPECT_GT(comp.commands_sent(), 10u);
    {
        std::lock_guard<std::mutex> lk(mu);
        ASSERT_GT(commands.size(), 5u);
        const HeadLimits L = HeadLimits::icub();
        double max_yaw = 0;
        for (const YprDeg& c : commands) {
            EXPECT_TRUE(L.contains(c)) << c.yaw << "," << c.pitch;
            max_yaw = std::max(max_yaw, std::abs(c.yaw));
        }
        EXPECT_GT(max_yaw, 40);  // the sweep did reach the (clamped) edge
    }
    // Mode switching changes what is shown; recentring moves the view.
    const TimeNs now = monotonic_now_ns();
    comp.set_mode(renderer::ViewMode::Panoramic);
    comp.frame(now);
    const Image pano = r.read_output();
    comp.set_mode(renderer::ViewMode::Direct);
    comp.frame(now);
    const Image direct = r.read_output();
    EXPECT_GT(test::compare_rgb(pano, direct).mean, 5.0);
    comp.set_mode(renderer::ViewMode::Panoramic);
    const op::DisplayFrame before = comp.frame(now);
    comp.recentre();
    const op::DisplayFrame after = comp.frame(now);
    EXPECT_NEAR(after.hmd.yaw, 0.0, 1e-9);
    EXPECT_NEAR(before.hmd.pitch, after.hmd.pitch, 1e-9);
    EXPECT_EQ(comp.rejected_frames(), 0u);
}

// Latency at every stage over real sockets with emulated delays each way: every eye
// frame's stage times are in pipeline order on the operator's clock, Δt2 includes the
// robot->operator delay, Δt1 the operator->robot delay plus the robot's reach time (here
// an echo 30 ms after arrival), and direct mode's perceived latency adds Δt1 to the
// content's age while panoramic mode's is the render's own.
TEST_F(Compositor, LatencyIsMeasuredAtEveryStage) {
    robot::ReplaySource src(std::string(PANOVIEW_TEST_ASSET_DIR) + "/demo", 30, 100, monotonic_now_ns());
    net::RobotEndpoint::Config rc;
    rc.host = "127.0.0.1";
    rc.port = 0;
    rc.description.limits = HeadLimits::icub();
    rc.description.cameras = src.cameras();
    rc.link.delay_ms = 35;  // symmetric: a clock sync cannot see an asymmetric path
    net::RobotEndpoint robot(rc);
    robot.on_head_command([&](const net::HeadCommand& c) {
        const TimeNs now = monotonic_now_ns();
        robot.send_command_echo({c.operator_time_ns, now, now + 30 * kMs});
    });
    net::OperatorEndpoint::Config oc;
    oc.host = "127.0.0.1";
    oc.port = robot.port();
    oc.link.delay_ms = 35;
    net::OperatorEndpoint link(oc);
    ASSERT_TRUE(link.wait_connected(5'000'000'000));
    const auto cams = src.cameras();  // by value: a reference into the temporary would dangle
    const auto& K = cams[0].intrinsics;
    renderer::PanoramaRenderer r(config(1024, 512), cams, HmdProfile::pinhole(160, 120, K.fx * 0.25, 79.5, 59.5));
    op::ScriptedMotion motion(op::ScriptedMotion::Kind::Horizontal, 20, 2.0, monotonic_now_ns());
    std::ostringstream eye_csv, display_csv;
    op::Compositor comp(r, &link, motion, {}, &eye_csv, &display_csv);
    const TimeNs start = monotonic_now_ns();
    while (monotonic_now_ns() - start < 3000 * kMs) {
        const TimeNs now = monotonic_now_ns();
        comp.set_mode(now - start < 1500 * kMs ? renderer::ViewMode::Panoramic : renderer::ViewMode::Direct);
        std::vector<StampedFrame> out;
        std::vector<robot::EncoderSample> states;
        src.advance_to(now, out, states);
        for (const auto& f : out) robot.send_frame(f);
        comp.frame(now);
        comp.presented();
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    comp.finish();
    const auto& S = comp.latency().series();
    for (const char* k : {"dt1", "dt2", "dt3", "motion-to-photon", "perceived panoramic", "perceived direct",
                          "content age left", "capture->displayed"})
        ASSERT_TRUE(S.count(k) && S.at(k).summary().count > 3) << k;
    const double dt1 = S.at("dt1").summary().p50, dt2 = S.at("dt2").summary().p50;
    EXPECT_GE(dt1, 35 + 30 - 3);
    EXPECT_LT(dt1, 35 + 30 + 300);
    EXPECT_GE(S.at("dt1 applied").summary().p50, 35 - 3);
    EXPECT_GE(dt2, 35 - 3);
    EXPECT_LT(dt2, 35 + 300);
    EXPECT_GE(S.at("dt3").summary().p50, 0);
    EXPECT_GE(S.at("perceived direct").summary().p50, dt1 + dt2 - 5);
    EXPECT_LT(S.at("perceived panoramic").summary().p50, S.at("perceived direct").summary().p50);
    RecordProperty("dt1_p50_ms", std::to_string(dt1));
    RecordProperty("dt2_p50_ms", std::to_string(dt2));
    RecordProperty("dt3_p50_ms", std::to_string(S.at("dt3").summary().p50));

    // The per-frame CSV: stage times in pipeline order (1 ms slack for the GPU clock's
    // calibration).
    std::istringstream in(eye_csv.str());
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line.rfind("eye,sequence,capture_ns,send_ns,receive_ns,decoded_ns,uploaded_ns,spliced_ns,displayed_ns", 0), 0u);
    int rows = 0;
    while (std::getline(in, line)) {
        std::vector<long long> v;
        std::istringstream f(line.substr(line.find(',') + 1));
        for (std::string x; std::getline(f, x, ',');) v.push_back(std::atoll(x.c_str()));
        ASSERT_GE(v.size(), 8u) << line;
        for (int i = 1; i < 7; ++i) EXPECT_LE(v[i], v[i + 1] + 1'000'000) << "stage " << i << " in " << line;
        ++rows;
    }
    EXPECT_EQ(rows, int(S.at("capture->displayed").summary().count));
    const std::string shown = display_csv.str();
    EXPECT_GT(std::count(shown.begin(), shown.end(), '\n'), 20);
}

// The splice time box: the newest frame first, at least one per refresh however small
// the box; the oldest dropped when too many wait or when they waited too long.
TEST_F(Compositor, SplicesNewestFirstWithinTheTimeBox) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(config(512, 256), cams, HmdProfile::pinhole(64, 48, cams[0].intrinsics.fx / 10, 31.5, 23.5));
    op::ScriptedMotion still(op::ScriptedMotion::Kind::Still, 0, 1, 0);
    op::CompositorConfig cfg;
    cfg.splice_budget_ms = 1e-6;
    cfg.max_pending = 8;
    op::Compositor comp(r, nullptr, still, cfg);
    const TimeNs now = monotonic_now_ns();
    const auto img = std::make_shared<Image>(test::smooth_texture(640, 480, 1));
    for (int i = 0; i < 12; ++i) comp.push(frame(Eye::Left, now - (12 - i) * 10 * kMs, {0, 0, 0}, *img, i));
    EXPECT_EQ(comp.dropped_frames(), 4u);  // 8 may wait
    op::DisplayFrame d = comp.frame(now);
    EXPECT_EQ(d.spliced, 1);
    EXPECT_EQ(d.waiting, 7u);
    EXPECT_EQ(r.newest(Eye::Left)->sequence, 11u);
    EXPECT_EQ(comp.frame(now).spliced, 1);
    EXPECT_EQ(r.stats().frames_spliced, 2u);
    // Too old to be worth it: dropped before splicing.
    comp.push(frame(Eye::Right, now - 5000 * kMs, {0, 0, 0}, *img, 99));
    d = comp.frame(now + 100 * kMs);
    EXPECT_EQ(comp.dropped_frames(), 5u);
    EXPECT_FALSE(r.newest(Eye::Right));

    op::CompositorConfig wide;
    wide.splice_budget_ms = 1000;
    op::Compositor all(r, nullptr, still, wide);
    for (int i = 0; i < 6; ++i) all.push(frame(Eye(i % 2), now + i * kMs, {0, 0, 0}, *img, 100 + i));
    EXPECT_EQ(all.frame(now).spliced, 6);
    EXPECT_TRUE(r.newest(Eye::Right));
    op::CompositorConfig bad;
    bad.splice_budget_ms = std::nan("");
    EXPECT_THROW(op::Compositor(r, nullptr, still, bad), Error);
}

// Prediction (docs/latency.md): the view is rendered for the pose the head will have
// `predict_ms` after its sample, the robot commanded with the pose as sampled; a pose
// source that breaks never reaches the renderer, predicted or not.
TEST_F(Compositor, RendersTheViewPredictedForItsPhotonTime) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(config(512, 256), cams, HmdProfile::pinhole(64, 48, cams[0].intrinsics.fx / 10, 31.5, 23.5));
    // A steady 90 deg/s turn (a quarter turn per second: yaw only, so constant velocity).
    struct Turn : op::PoseSource {
        std::string name() const override { return "turn"; }
        YprDeg sample(TimeNs t) override { return {std::remainder(90.0 * double(t) * 1e-9, 360.0), 10, 0}; }
    } turn;
    for (const double ahead : {0.0, 25.0}) {
        op::CompositorConfig cfg;
        cfg.sample_pose_late = false;
        cfg.predict_ms = ahead;
        op::Compositor comp(r, nullptr, turn, cfg);
        op::DisplayFrame d;
        const TimeNs t0 = 3'900'000'000;  // the turn passes yaw 180 (the seam) during these frames
        for (int i = 0; i < 8; ++i) d = comp.frame(t0 + i * 13'333'333);
        const YprDeg sampled = turn.sample(d.display_ns);
        EXPECT_NEAR(rotation_angle_deg(d.sampled, sampled), 0, 1e-9);
        EXPECT_NEAR(rotation_angle_deg(d.hmd, turn.sample(d.display_ns + ms_to_ns(ahead))), 0, 1e-6) << ahead;
        EXPECT_NEAR(rotation_angle_deg(d.hmd, sampled), 90.0 * ahead * 1e-3, 1e-6);
        EXPECT_DOUBLE_EQ(d.predicted_ms, ahead);
    }
    // Auto: ahead by the measured sample-to-present time (one refresh before any
    // measurement) plus the panel's scan-out.
    for (const double scanout : {0.0, 6.5}) {
        op::CompositorConfig cfg;
        cfg.sample_pose_late = false;
        cfg.predict_ms = -1;
        cfg.scanout_ms = scanout;
        op::Compositor comp(r, nullptr, turn, cfg);
        const op::DisplayFrame d = comp.frame(1'000'000'000);
        EXPECT_NEAR(d.predicted_ms, 1000.0 / cfg.refresh_hz + scanout, 1e-9);
    }
    // Broken samples: held, then predicted again from fresh ones; always finite.
    struct Flaky : op::PoseSource {
        int n = 0;
        std::string name() const override { return "flaky"; }
        YprDeg sample(TimeNs t) override {
            if (++n % 3 == 0) return {std::nan(""), 0, 0};
            return {60.0 * double(t) * 1e-9, 0, 0};
        }
    } flaky;
    op::CompositorConfig cfg;
    cfg.sample_pose_late = false;
    cfg.predict_ms = 30;
    op::Compositor comp(r, nullptr, flaky, cfg);
    for (int i = 0; i < 12; ++i) {
        const TimeNs now = 1'000'000'000 + i * 13'333'333;
        const op::DisplayFrame d = comp.frame(now);
        EXPECT_TRUE(d.hmd.is_finite()) << i;
        // A held sample is a frame behind (0.8 deg here): the prediction stays within
        // about that of where the head will be, never swinging off.
        if (i > 2) {
            EXPECT_LT(rotation_angle_deg(d.hmd, {60.0 * double(now + 30 * kMs) * 1e-9, 0, 0}), 1.2) << i;
        }
    }
    // Mouse and keyboard jump: never extrapolated (a 5 deg key step would overshoot by 11).
    {
        op::DeskPose desk;
        op::CompositorConfig dc;
        dc.sample_pose_late = false;
        dc.predict_ms = 30;
        op::Compositor dcomp(r, nullptr, desk, dc);
        for (int i = 0; i < 4; ++i) {
            if (i == 2) desk.key(263);  // left arrow: 5 deg at once
            const op::DisplayFrame d = dcomp.frame(1'000'000'000 + i * 13'333'333);
            EXPECT_NEAR(rotation_angle_deg(d.hmd, d.sampled), 0, 1e-12) << i;
            EXPECT_EQ(d.predicted_ms, 0.0);
        }
    }
    op::CompositorConfig bad;
    bad.predict_ms = std::nan("");
    EXPECT_THROW(op::Compositor(r, nullptr, turn, bad), Error);
    op::CompositorConfig bad_scanout;
    bad_scanout.scanout_ms = -1;
    EXPECT_THROW(op::Compositor(r, nullptr, turn, bad_scanout), Error);
}

// Where the pose source knows the truth at any time (a scripted motion), the latency log
// says how far the rendered view was from the head when the picture went out; on a
// turning head prediction makes that far smaller than the pose as sampled does.
TEST_F(Compositor, TheViewErrorAtPhotonShowsWhatPredictionLeft) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(config(512, 256), cams, HmdProfile::pinhole(64, 48, cams[0].intrinsics.fx / 10, 31.5, 23.5));
    auto run = [&](double predict_ms) {
        // The horizontal sweep at 120 deg/s through the middle; the loop paced at 75 Hz.
        op::ScriptedMotion sweep(op::ScriptedMotion::Kind::Horizontal, 60, 60.0 * 2 * kPi / 120, monotonic_now_ns());
        op::CompositorConfig cfg;
        cfg.predict_ms = predict_ms;
        std::ostringstream csv;
        op::Compositor comp(r, nullptr, sweep, cfg, nullptr, &csv);
        for (int i = 0; i < 30; ++i) {
            comp.frame(monotonic_now_ns());
            comp.presented();
            std::this_thread::sleep_for(std::chrono::milliseconds(13));
        }
        comp.finish();
        EXPECT_NE(csv.str().find("predicted_ms,photon_error_deg"), std::string::npos);
        const auto& a = comp.latency().angles();
        EXPECT_EQ(a.count("view error at photon"), 1u);
        return a.count("view error at photon") ? a.at("view error at photon").summary() : Series::Summary{};
    };
    const Series::Summary sampled = run(0), predicted = run(-1);
    EXPECT_GE(sampled.count, 20u);
    EXPECT_GE(predicted.count, 20u);
    EXPECT_GT(sampled.mean, 0.0);
    EXPECT_LT(predicted.mean, 0.5 * sampled.mean) << "sampled " << sampled.mean << " deg, predicted " << predicted.mean;
}


// The warm-up hand-over: head commands pause while the robot sweeps and resume when it
// reports the end.
TEST_F(Compositor, WarmUpHandsControlOverWhenTheRobotReportsTheEnd) {
    net::RobotEndpoint::Config rc;
    rc.host = "127.0.0.1";
    rc.port = 0;
    rc.description.limits = HeadLimits::icub();
    for (int e = 0; e < 2; ++e) rc.description.cameras[e] = test::icub_camera(e, false);
    net::RobotEndpoint robot(rc);
    std::atomic<int> warm_ups{0};
    std::atomic<int> commands{0};
    robot.on_control([&](net::ControlCommand c) { warm_ups += c == net::ControlCommand::WarmUp; });
    robot.on_head_command([&](const net::HeadCommand&) { ++commands; });
    net::OperatorEndpoint::Config oc;
    oc.host = "127.0.0.1";
    oc.port = robot.port();
    net::OperatorEndpoint link(oc);
    ASSERT_TRUE(link.wait_connected(5'000'000'000));
    for (int i = 0; i < 100 && !robot.operator_connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const auto& K = rc.description.cameras[0].intrinsics;
    renderer::PanoramaRenderer r(config(512, 256), rc.description.cameras, HmdProfile::pinhole(64, 48, K.fx / 10, 31.5, 23.5));
    op::ScriptedMotion still(op::ScriptedMotion::Kind::Still, 0, 1, 0);
    op::Compositor comp(r, &link, still, {});
    comp.request_warm_up();
    for (int i = 0; i < 20; ++i) {
        comp.frame(monotonic_now_ns());
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_TRUE(comp.in_warm_up());
    EXPECT_EQ(comp.commands_sent(), 0u);  // the robot sweeps; the operator waits
    EXPECT_EQ(warm_ups.load(), 1);
    robot.send_control(net::ControlCommand::WarmUpDone);
    for (int i = 0; i < 100 && comp.in_warm_up(); ++i) {
        comp.frame(monotonic_now_ns());
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_FALSE(comp.in_warm_up());
    for (int i = 0; i < 10; ++i) {
        comp.frame(monotonic_now_ns());
        std::this_thread::sleep_for(std::chrono::milliseconds(40));
    }
    EXPECT_GT(comp.commands_sent(), 0u);
    for (int i = 0; i < 50 && commands.load() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    EXPECT_GT(commands.load(), 0);
}


// The time box follows the refresh a pacer reports (an OpenXR runtime's period) when none
// was configured; an absurd rate is ignored.
TEST_F(Compositor, TheTimeBoxFollowsTheRefreshThePacerReports) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(config(512, 256), cams, HmdProfile::pinhole(64, 48, cams[0].intrinsics.fx / 10, 31.5, 23.5));
    op::ScriptedMotion still(op::ScriptedMotion::Kind::Still, 0, 1, 0);
    op::CompositorConfig cfg;
    cfg.refresh_hz = 1000;  // a third of a millisecond: one splice per frame
    cfg.max_pending = 8;
    op::Compositor comp(r, nullptr, still, cfg);
    const TimeNs now = monotonic_now_ns();
    const auto img = std::make_shared<Image>(test::smooth_texture(640, 480, 1));
    for (int i = 0; i < 8; ++i) comp.push(frame(Eye::Left, now - (8 - i) * kMs, {0, 0, 0}, *img, i));
    EXPECT_EQ(comp.frame(now).spliced, 1);
    comp.set_refresh_hz(NAN);
    comp.set_refresh_hz(5000);
    EXPECT_EQ(comp.refresh_hz(), 1000);
    comp.set_refresh_hz(0.5);  // two seconds a frame: room for every waiting frame
    EXPECT_EQ(comp.refresh_hz(), 0.5);
    EXPECT_EQ(comp.frame(now).spliced, 7);
}
