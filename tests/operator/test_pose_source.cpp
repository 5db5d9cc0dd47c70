// Where the operator's head pose comes from: scripted motions, tracks, mouse and keys.
#include <gtest/gtest.h>

#include <fstream>

#include "image_compare.hpp"
#include "panoview/operator/pose_source.hpp"

using namespace panoview;

TEST(PoseSource, ScriptedMotionsAndTracks) {
    op::ScriptedMotion h(op::ScriptedMotion::Kind::Horizontal, 30, 4.0, 0);
    EXPECT_NEAR(h.sample(1'000'000'000).yaw, 30, 1e-9);  // a quarter period
    EXPECT_DOUBLE_EQ(h.sample(1'000'000'000).pitch, 0);
    op::ScriptedMotion v(op::ScriptedMotion::Kind::Vertical, 30, 4.0, 0);
    EXPECT_NEAR(v.sample(1'000'000'000).pitch, 18, 1e-9);
    EXPECT_THROW(op::ScriptedMotion::parse_kind("sideways"), std::exception);
    // Step turns: still, a 0.2 s turn at T/2, still, back at T.
    op::ScriptedMotion st(op::ScriptedMotion::parse_kind("step"), 40, 4.0, 0);
    EXPECT_EQ(st.sample(1'999'000'000).yaw, 0);
    EXPECT_NEAR(st.sample(2'100'000'000).yaw, 20, 1e-9);  // half way through the turn
    EXPECT_EQ(st.sample(2'200'000'000).yaw, 40);
    EXPECT_EQ(st.sample(3'999'000'000).yaw, 40);
    EXPECT_NEAR(st.sample(4'100'000'000).yaw, 20, 1e-9);
    EXPECT_EQ(st.sample(4'300'000'000).yaw, 0);
    EXPECT_EQ(st.sample(6'300'000'000).yaw, 40);
    const auto p = test::test_output_dir("operator") / "track.csv";
    std::ofstream(p) << "time_ms,yaw_deg,pitch_deg,roll_deg\n0,0,0,0\n1000,10,-4,0\n";
    op::TrackPose t(p, 5'000'000'000);
    EXPECT_NEAR(t.sample(5'500'000'000).yaw, 5, 1e-9);
    EXPECT_NEAR(t.sample(9'000'000'000).pitch, -4, 1e-9);
}

TEST(DeskPose, DragAndArrowsTurnTheView) {
    op::DeskPose d;
    d.drag(100, 0);  // drag right: look right (negative yaw)
    EXPECT_NEAR(d.sample(0).yaw, -15, 1e-9);
    d.key(265);  // up arrow
    EXPECT_NEAR(d.sample(0).pitch, 5, 1e-9);
    d.drag(0, 1e6);
    EXPECT_DOUBLE_EQ(d.sample(0).pitch, -89);  // never past straight down
    d.drag(std::nan(""), 1);
    EXPECT_TRUE(d.sample(0).is_finite());
}
