// A frame directory played back as a robot: each eye's frames at the frame rate, each
// eye keeping its own offset from the other, restamped as captured now.
#include <gtest/gtest.h>

#include <filesystem>

#include "image_compare.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/frame_index.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/robot/replay_source.hpp"
#include "test_frames.hpp"

using namespace panoview;
namespace fs = std::filesystem;

namespace {

// Left frames at 0, 100, 200 ms; right frames 15 ms after each (unsynchronised cameras);
// `right` false: a one-eyed directory.
fs::path make_dir(const std::string& name, bool right) {
    const fs::path dir = test::test_output_dir("robot") / name;
    fs::remove_all(dir);
    fs::create_directories(dir / "frames");
    std::vector<io::FrameRecord> recs;
    for (int k = 0; k < 3; ++k)
        for (int e = 0; e < (right ? 2 : 1); ++e) {
            io::FrameRecord r;
            r.stamp = {Eye(e), std::uint64_t(k), TimeNs(k) * 100'000'000 + (e ? 15'000'000 : 0), YprDeg{10.0 * k, -2.0 * k, 0}};
            r.image = dir / "frames" / (std::string(e ? "r" : "l") + std::to_string(k) + ".png");
            io::write_image(r.image, test::smooth_texture(640, 480, unsigned(10 * e + k)));
            recs.push_back(r);
        }
    io::write_frame_index(dir / "index.csv", recs);
    io::save_camera_yaml(dir / "left.yaml", test::icub_camera(0, false));
    io::save_camera_yaml(dir / "right.yaml", test::icub_camera(1, false));
    return dir;
}

}  // namespace

TEST(ReplaySource, PlaysEachEyeAtTheFrameRateWithItsOwnOffset) {
    const TimeNs start = 1'000'000'000;
    robot::ReplaySource src(make_dir("replay_two", true), 10, 100, start);
    EXPECT_FALSE(src.has_head());
    EXPECT_EQ(src.cameras()[1].extrinsics.t_head_eye_m, test::icub_camera(1, false).extrinsics.t_head_eye_m);
    std::vector<StampedFrame> frames;
    std::vector<robot::EncoderSample> states;
    src.advance_to(start + 250'000'000, frames, states);
    // Ticks at 0, 100 and 200 ms: three of each eye, the right 15 ms after the left.
    std::vector<TimeNs> left, right;
    for (const auto& f : frames) (f.stamp.eye == Eye::Left ? left : right).push_back(f.stamp.capture_time_ns);
    ASSERT_EQ(left.size(), 3u);
    ASSERT_EQ(right.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_EQ(left[k], start + TimeNs(k) * 100'000'000);
        EXPECT_EQ(right[k] - left[k], 15'000'000);
    }
    // Each frame keeps its recorded orientation; the head state follows it.
    for (const auto& f : frames) EXPECT_NEAR(f.stamp.head.yaw, 10.0 * double(f.stamp.sequence % 3), 1e-9);
    EXPECT_FALSE(states.empty());
    // Commands are accepted and ignored: there is no head.
    EXPECT_TRUE(src.command(YprDeg{5, 0, 0}, start));
    EXPECT_EQ(src.ignored_commands(), 1u);
    // It cycles: later ticks replay the directory again.
    src.advance_to(start + 650'000'000, frames, states);
    EXPECT_GE(frames.size(), 12u);
}

TEST(ReplaySource, AOneEyedDirectorySendsOneEye) {
    robot::ReplaySource src(make_dir("replay_one", false), 10, 100, 0);
    std::vector<StampedFrame> frames;
    std::vector<robot::EncoderSample> states;
    src.advance_to(450'000'000, frames, states);
    ASSERT_FALSE(frames.empty());
    for (const auto& f : frames) EXPECT_EQ(f.stamp.eye, Eye::Left);
}
