// The offline dump: a source's frames written as a frame directory that reads back as
// the same frames.
#include <gtest/gtest.h>

#include <filesystem>

#include "image_compare.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/frame_index.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/robot/frame_dump.hpp"
#include "panoview/robot/replay_source.hpp"
#include "test_frames.hpp"

using namespace panoview;
namespace fs = std::filesystem;

TEST(FrameDump, WritesADirectoryThatReadsBackAsTheSameFrames) {
    // A replayed directory is a source with known frames: dump it, read the dump.
    const fs::path src_dir = test::test_output_dir("robot") / "dump_src";
    fs::remove_all(src_dir);
    fs::create_directories(src_dir / "frames");
    std::vector<io::FrameRecord> recs;
    for (int k = 0; k < 2; ++k)
        for (int e = 0; e < 2; ++e) {
            io::FrameRecord r;
            r.stamp = {Eye(e), std::uint64_t(k), TimeNs(k) * 50'000'000, YprDeg{3.0 * k, 1, 0}};
            r.image = src_dir / "frames" / (std::to_string(e) + "_" + std::to_string(k) + ".png");
            io::write_image(r.image, test::smooth_texture(640, 480, unsigned(k + 2 * e)));
            recs.push_back(r);
        }
    io::write_frame_index(src_dir / "index.csv", recs);
    io::save_camera_yaml(src_dir / "left.yaml", test::icub_camera(0, false));
    io::save_camera_yaml(src_dir / "right.yaml", test::icub_camera(1, false));
    robot::ReplaySource src(src_dir, 20, 100, 0);

    const fs::path out = test::test_output_dir("robot") / "dump_out";
    fs::remove_all(out);
    const auto res = robot::dump_frames(src, std::nullopt, 95'000'000, out);
    EXPECT_EQ(res.warm_up_coverage, -1);
    // Ticks at 0 and 50 ms (the run stops before 95): two frames of each eye.
    EXPECT_EQ(res.frames, 4u);
    const auto back = io::read_frame_index(out / "index.csv");
    ASSERT_EQ(back.size(), 4u);
    for (const auto& r : back) {
        EXPECT_TRUE(fs::exists(r.image)) << r.image;
        EXPECT_NEAR(r.stamp.head.yaw, 3.0 * double(r.stamp.sequence), 1e-9);
    }
    EXPECT_TRUE(fs::exists(out / "left.yaml"));
    EXPECT_TRUE(fs::exists(out / "right.yaml"));
}
