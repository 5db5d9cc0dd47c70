// A recording replayed through the compositor's own splicing: the live run's pictures.
#include <gtest/gtest.h>

#include <filesystem>

#include "gl_fixture.hpp"
#include "image_compare.hpp"
#include "panoview/io/recording.hpp"
#include "panoview/operator/compositor.hpp"
#include "panoview/operator/replay.hpp"

using namespace panoview;
using test::GlTest;

namespace {
constexpr TimeNs kMs = 1'000'000;
}

class Replay : public GlTest {};

// Late frames that reach the compositor together are spliced newest first, an older one
// only where the newer did not write. A replay must splice them in that order too: in
// the newer frame's feathered edge the atlas composites "over", so the order shows.
TEST_F(Replay, ReplaySplicesTogetherArrivingFramesInTheLiveOrder) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    const HmdProfile hmd = HmdProfile::pinhole(320, 240, cams[0].intrinsics.fx / 2, 159.5, 119.5);
    const auto dir = test::test_output_dir("operator") / "replay_order";
    std::filesystem::remove_all(dir);
    renderer::PanoramaRenderer live_r(config(1024, 512), cams, hmd);
    op::ScriptedMotion still(op::ScriptedMotion::Kind::Still, 0, 1, 0);
    op::CompositorConfig wide;
    wide.splice_budget_ms = 1000;
    Image live_view;
    {
        io::RecordingWriter::Options o;
        o.dir = dir;
        o.cameras = cams;
        io::RecordingWriter w(o);
        op::Compositor live(live_r, nullptr, still, wide);
        live.set_recorder(&w);
        const TimeNs now = monotonic_now_ns();
        // Overlapping views, the older pushed first (it arrived first), both eyes.
        for (int e = 0; e < 2; ++e) {
            live.push(frame(Eye(e), now - 40 * kMs, {0, 0, 0}, test::smooth_texture(640, 480, 1), 1));
            live.push(frame(Eye(e), now - 20 * kMs, {6, 3, 0}, test::smooth_texture(640, 480, 2), 2));
        }
        EXPECT_EQ(live.frame(now).spliced, 4);
        live_view = live_r.read_output();
        w.flush();
    }
    const io::Recording rec = io::Recording::load(dir);
    ASSERT_EQ(rec.frames.size(), 4u);
    renderer::PanoramaRenderer replay_r(config(1024, 512), cams, hmd);
    op::ReplayOptions ro;
    ro.realtime = false;
    ro.overlays = wide.overlays;
    const op::ReplayResult res = op::replay(rec, replay_r, ro);
    EXPECT_EQ(res.frames_spliced, 4u);
    const test::ImageDiff d = test::compare_rgb(replay_r.read_output(), live_view);
    EXPECT_EQ(d.max_abs, 0) << d.mean;
}
