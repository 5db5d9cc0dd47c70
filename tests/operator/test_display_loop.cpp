// The display loop headless: it runs the compositor once per refresh, hands every Nth
// picture to an in-process viewer (copied back without waits, the last ones at the end),
// stops on request, and its summary counts what it did.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "gl_fixture.hpp"
#include "panoview/operator/display_loop.hpp"

using namespace panoview;
using test::GlTest;

class DisplayLoop : public GlTest {};

TEST_F(DisplayLoop, RunsOneCompositorFramePerRefreshUntilStopped) {
    const CameraModel cam = test::icub_camera(0, false);
    const auto& K = cam.intrinsics;
    renderer::PanoramaRenderer r(config(1024, 512), {cam, test::icub_camera(1, false)},
                                 HmdProfile::pinhole(160, 120, K.fx * 0.25, 79.5, 59.5));
    op::ScriptedMotion still(op::ScriptedMotion::Kind::Still, 0, 1, 0);
    op::CompositorConfig ccfg;
    ccfg.refresh_hz = 200;
    op::Compositor comp(r, nullptr, still, ccfg);
    comp.push(frame(Eye::Left, monotonic_now_ns(), {}, test::smooth_texture(K.width, K.height, 3)));

    std::stop_source stop;
    std::vector<std::uint64_t> frames, views;
    op::DisplayLoopConfig cfg;
    cfg.refresh_hz = 200;
    cfg.status = true;
    cfg.view_every = 3;
    cfg.on_frame = [&](const op::DisplayFrame& d) {
        frames.push_back(d.index);
        if (frames.size() == 12) stop.request_stop();
    };
    cfg.on_view = [&](std::uint64_t n, const Image& img) {
        EXPECT_EQ(img.width, 320);
        EXPECT_EQ(img.height, 120);
        views.push_back(n);
    };
    op::DisplayLoop loop(r, comp, nullptr, nullptr, nullptr, cfg);
    const op::DisplaySummary s = loop.run(stop.get_token());
    EXPECT_EQ(s.frames, 12u);
    ASSERT_EQ(frames.size(), 12u);
    for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_EQ(frames[i], frames[i - 1] + 1);
    // Refreshes 0, 3, 6 and 9, every one of them (the busy slots would be counted).
    EXPECT_EQ(views.size() + s.recording_skipped, 4u);
    for (auto n : views) EXPECT_EQ(n % 3, 0u);
    EXPECT_EQ(r.stats().frames_spliced, 1u);

    const auto j = nlohmann::json::parse(loop.summary_json(s, "pinhole", "panoramic"));
    EXPECT_EQ(j["display"]["frames"].get<std::uint64_t>(), 12u);
    EXPECT_EQ(j["display"]["frames_spliced"].get<std::uint64_t>(), 1u);
    EXPECT_EQ(j["display"]["mode"], "panoramic");
}

TEST_F(DisplayLoop, EndsAfterItsDuration) {
    const CameraModel cam = test::icub_camera(0, false);
    renderer::PanoramaRenderer r(config(512, 256), {cam, test::icub_camera(1, false)}, HmdProfile::pinhole(64, 48, 50, 31.5, 23.5));
    op::ScriptedMotion still(op::ScriptedMotion::Kind::Still, 0, 1, 0);
    op::Compositor comp(r, nullptr, still, {});
    op::DisplayLoopConfig cfg;
    cfg.refresh_hz = 100;
    cfg.duration_ns = 100'000'000;
    op::DisplayLoop loop(r, comp, nullptr, nullptr, nullptr, cfg);
    const auto s = loop.run({});
    EXPECT_GE(s.frames, 1u);
    EXPECT_GE(s.seconds, 0.1);
}

TEST_F(DisplayLoop, EndsOnceTheAskedFramesWereSpliced) {
    const CameraModel cam = test::icub_camera(0, false);
    const auto& K = cam.intrinsics;
    renderer::PanoramaRenderer r(config(512, 256), {cam, test::icub_camera(1, false)}, HmdProfile::pinhole(64, 48, 50, 31.5, 23.5));
    op::ScriptedMotion still(op::ScriptedMotion::Kind::Still, 0, 1, 0);
    op::CompositorConfig ccfg;
    ccfg.splice_budget_ms = 1000;
    op::Compositor comp(r, nullptr, still, ccfg);
    const TimeNs now = monotonic_now_ns();
    for (int i = 0; i < 3; ++i)
        comp.push(frame(Eye(i % 2), now + i, {double(5 * i), 0, 0}, test::smooth_texture(K.width, K.height, unsigned(i)), std::uint64_t(i)));
    op::DisplayLoopConfig cfg;
    cfg.refresh_hz = 100;
    cfg.duration_ns = 600'000'000'000;  // a deadline far away: the count ends it
    cfg.until_spliced = 3;
    op::DisplayLoop loop(r, comp, nullptr, nullptr, nullptr, cfg);
    const auto s = loop.run({});
    EXPECT_GE(r.stats().frames_spliced, 3u);
    EXPECT_LT(s.seconds, 300.0);
}
