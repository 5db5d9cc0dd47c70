#include <gtest/gtest.h>

#include <algorithm>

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
