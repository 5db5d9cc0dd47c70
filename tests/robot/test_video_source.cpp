// The camera-rig source: image files or devices through OpenCV's VideoCapture, stamped
// from an orientation track or a live stream of orientations.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/robot/video_source.hpp"
#include "test_frames.hpp"

using namespace panoview;

TEST(VideoSource, StampsFramesWithTheOrientationTrack) {
    namespace fs = std::filesystem;
    const fs::path dir = test::test_output_dir("robot/video");
    for (int i = 0; i < 5; ++i) {
        io::write_image(dir / ("l_" + std::to_string(i) + ".png"), test::smooth_texture(640, 480, 30 + i));
        io::write_image(dir / ("r_" + std::to_string(i) + ".png"), test::smooth_texture(640, 480, 40 + i));
    }
    std::ofstream(dir / "track.csv") << "time_ms,yaw_deg,pitch_deg,roll_deg\n0,0,0,0\n1000,30,-6,3\n";
    robot::VideoSourceConfig v;
    v.left = (dir / "l_%d.png").string();
    v.right = (dir / "r_%d.png").string();
    v.orientation_csv = dir / "track.csv";
    v.cameras = {test::icub_camera(0, false), test::icub_camera(1, false)};
    v.fps = 10;
    robot::VideoSource src(v, 0);
    std::vector<StampedFrame> eye_frames;
    std::vector<robot::EncoderSample> states;
    src.advance_to(2'000'000'000, eye_frames, states);
    const auto frames = test::pairs_by_sequence(eye_frames);
    ASSERT_EQ(frames.size(), 5u);
    EXPECT_TRUE(src.finished());
    for (size_t i = 0; i < frames.size(); ++i) {
        EXPECT_EQ(frames[i].eyes[0].stamp.capture_time_ns, TimeNs(i) * 100'000'000);
        EXPECT_EQ(frames[i].eyes[1].stamp.capture_time_ns, frames[i].eyes[0].stamp.capture_time_ns);
        EXPECT_NEAR(frames[i].eyes[0].stamp.head.yaw, 3.0 * i, 1e-9);  // 30 deg/s over 100 ms steps
        EXPECT_NEAR(frames[i].eyes[1].stamp.head.pitch, -0.6 * i, 1e-9);
    }
    EXPECT_GT(test::psnr_db(*frames[2].eyes[1].image, test::smooth_texture(640, 480, 42)), 45.0);
    robot::VideoSourceConfig bad = v;
    bad.left = (dir / "nothing_%d.png").string();
    EXPECT_THROW(robot::VideoSource(bad, 0), Error);
}

TEST(VideoSource, TakesALiveOrientationStream) {
    namespace fs = std::filesystem;
    const fs::path dir = test::test_output_dir("robot/video_live");
    for (int i = 0; i < 3; ++i) {
        io::write_image(dir / ("l_" + std::to_string(i) + ".png"), test::smooth_texture(640, 480, i));
        io::write_image(dir / ("r_" + std::to_string(i) + ".png"), test::smooth_texture(640, 480, 9 + i));
    }
    // A regular file stands in for the FIFO: its lines arrive at once, the last valid wins.
    std::ofstream(dir / "live.txt") << "5,1,0\nnot,a,line\nnan,0,0\n12.5,-3,2\n";
    robot::VideoSourceConfig v;
    v.left = (dir / "l_%d.png").string();
    v.right = (dir / "r_%d.png").string();
    v.orientation_stream = (dir / "live.txt").string();
    v.cameras = {test::icub_camera(0, false), test::icub_camera(1, false)};
    robot::VideoSource src(v, 0);
    for (int i = 0; i < 100 && src.rejected_orientation_lines() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::vector<StampedFrame> eye_frames;
    std::vector<robot::EncoderSample> states;
    src.advance_to(1'000'000'000, eye_frames, states);
    const auto frames = test::pairs_by_sequence(eye_frames);
    ASSERT_EQ(frames.size(), 3u);
    EXPECT_DOUBLE_EQ(frames[2].eyes[0].stamp.head.yaw, 12.5);
    EXPECT_EQ(src.rejected_orientation_lines(), 2u);
}
