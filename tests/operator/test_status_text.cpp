#include <gtest/gtest.h>

#include <algorithm>

#include "panoview/operator/latency.hpp"
#include "panoview/operator/status_text.hpp"

using namespace panoview;

namespace {
bool has_line(const std::vector<std::string>& lines, const std::string& text) {
    return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(text) != std::string::npos; });
}
}  // namespace

// One camera silent: the status says which eye is missing (the other eye is still shown);
// both fresh: no such line. Problems are the red "!" lines.
TEST(StatusText, NamesTheEyeWhoseFramesStopped) {
    op::StatusInputs in;
    in.mode = "panoramic";
    in.eye_age_ms[0] = 40;
    in.eye_age_ms[1] = 40;
    EXPECT_FALSE(has_line(op::status_lines(in), "eye:"));
    in.eye_age_ms[1] = 3200;
    auto lines = op::status_lines(in);
    EXPECT_TRUE(has_line(lines, "! right eye: no frame for 3.2 s"));
    EXPECT_FALSE(has_line(lines, "left eye"));
    in.eye_age_ms[0] = -1;  // none yet
    lines = op::status_lines(in);
    EXPECT_TRUE(has_line(lines, "! left eye: no frame yet"));
    const Image panel = op::render_status_panel(lines);
    EXPECT_GT(panel.height, 22 * int(lines.size()));
}

// The panel's lines carry the latency log's recent figures, the link's state and the
// shader error, each where the operator looks for it.
TEST(StatusText, LinesCarryTheRecentFigures) {
    op::LatencyLog log;
    log.command(0, 20'000'000, 240'000'000);  // dt1 240 ms
    op::DisplayLatency d;
    d.pose_ns = 0;
    d.rendered_ns = 4'000'000;
    d.presented_ns = 9'000'000;
    d.predicted_ms = 12;
    log.display(d);
    op::StatusInputs in;
    in.mode = "panoramic";
    in.warm_up = true;
    in.rate_hz = 74.6;
    in.refresh_hz = 75;
    in.clock_offset_ms = -3.31;
    in.dropped_link = 4;
    in.dropped_waiting = 2;
    in.latency = &log;
    in.eye_age_ms[0] = in.eye_age_ms[1] = 30;
    in.shader_error = "stereo.frag.glsl:12: syntax error";
    const auto lines = op::status_lines(in);
    EXPECT_TRUE(has_line(lines, "panoramic | warm-up | 74.6 Hz of 75 | ahead 12 ms"));
    EXPECT_TRUE(has_line(lines, "dt1 240 dt2 - dt3 - ms | perceived 9 ms"));
    EXPECT_TRUE(has_line(lines, "clock -3.3 ms"));
    EXPECT_TRUE(has_line(lines, "dropped: 4 on the link, 2 waiting"));
    EXPECT_TRUE(has_line(lines, "! stereo.frag.glsl:12: syntax error"));
    // Without a latency log every figure is a dash, not a made-up zero.
    in.latency = nullptr;
    in.shader_error.clear();
    EXPECT_TRUE(has_line(op::status_lines(in), "dt1 - dt2 - dt3 - ms | perceived - ms"));
}
