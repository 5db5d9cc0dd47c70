// Recordings (docs/recording.md): what the writer puts down the reader gives back, the
// JPEG bytes untouched; damage is reported by file and line and the good part loads;
// yarpdatadumper dumps read leniently; the export's stereo layout and XMP metadata.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/io/panorama_export.hpp"
#include "panoview/io/recording.hpp"
#include "panoview/io/yarp_dump.hpp"
#include "test_frames.hpp"
#include "expect_error.hpp"

using namespace panoview;
namespace fs = std::filesystem;

namespace {

std::vector<std::uint8_t> file_bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool has(const std::vector<std::string>& v, const std::string& needle) {
    for (const auto& s : v)
        if (s.find(needle) != std::string::npos) return true;
    return false;
}

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += x + "\n";
    return s;
}

// A tiny valid JPEG: encoded once by OpenCV through the io layer, read back as bytes.
std::vector<std::uint8_t> tiny_jpeg(const fs::path& dir) {
    io::write_image(dir / "tiny.jpg", test::smooth_texture(16, 8, 2));
    return file_bytes(dir / "tiny.jpg");
}

io::Recording write_sample(const fs::path& dir) {
    fs::remove_all(dir);
    io::RecordingWriter::Options o;
    o.dir = dir;
    o.cameras = {test::icub_camera(0, true), test::icub_camera(1, true)};
    o.meta_json = R"({"robot": {"name": "test"}})";
    {
        io::RecordingWriter w(o);
        const auto jpeg = tiny_jpeg(test::test_output_dir("io"));
        for (int i = 0; i < 4; ++i) {
            StampedFrame f;
            f.stamp = {Eye(i % 2), std::uint64_t(i), 1000 + i * 10, {1.25 * i, -0.5, 1e-7 * i}};
            f.times = {1001 + i * 10, 1005 + i * 10, 1006 + i * 10};
            auto enc = std::make_shared<EncodedImage>();
            enc->bytes = jpeg;
            f.encoded = enc;
            f.image = std::make_shared<Image>(16, 8, PixelFormat::Bgr8);
            w.frame(f, i < 3 ? i : -1);
        }
        StampedFrame raw;  // a raw frame (no wire bytes): written losslessly
        raw.stamp = {Eye::Left, 9, 2000, {0, 0, 0}};
        raw.image = std::make_shared<Image>(test::smooth_texture(16, 8, 7));
        w.frame(raw, 3);
        w.head_state(900, {1, 2, 3});
        w.head_state(990, {1.5, 2, 3});
        w.hmd_pose(0, 1010, {0.1, 0.2, 0.3}, false);
        w.hmd_pose(1, 1020, {0.123456789012345, 0, 0}, true);
        w.command(1015, {5, 6, 0});
        w.clock(1000, -3, 120, true);
        w.flush();
        EXPECT_EQ(w.frames_written(), 5u);
        EXPECT_TRUE(w.error().empty());
    }
    return io::Recording::load(dir);
}

}  // namespace

TEST(Recording, WhatIsWrittenReadsBackExactly) {
    const fs::path dir = test::test_output_dir("io") / "rec_roundtrip";
    const io::Recording r = write_sample(dir);
    EXPECT_TRUE(r.problems.empty()) << joined(r.problems);
    ASSERT_EQ(r.frames.size(), 5u);
    EXPECT_EQ(r.frames[2].stamp.sequence, 2u);
    EXPECT_EQ(r.frames[2].stamp.capture_time_ns, 1020);
    EXPECT_DOUBLE_EQ(r.frames[2].stamp.head.yaw, 2.5);
    EXPECT_DOUBLE_EQ(r.frames[1].stamp.head.roll, 1e-7);  // full precision: replays must match
    EXPECT_EQ(r.frames[2].times.receive_ns, 1025);
    EXPECT_EQ(r.frames[2].display_index, 2);
    EXPECT_EQ(r.frames[3].display_index, -1);
    // The JPEG bytes exactly as received; the raw frame as a lossless PNG.
    EXPECT_EQ(file_bytes(r.frames[0].image), tiny_jpeg(test::test_output_dir("io")));
    EXPECT_EQ(r.frames[4].image.extension(), ".png");
    EXPECT_EQ(io::read_image(r.frames[4].image).pixels, test::smooth_texture(16, 8, 7).pixels);
    ASSERT_EQ(r.head_states.size(), 2u);
    EXPECT_DOUBLE_EQ(r.head_states[1].ypr.yaw, 1.5);
    ASSERT_EQ(r.hmd_poses.size(), 2u);
    EXPECT_DOUBLE_EQ(r.hmd_poses[1].ypr.yaw, 0.123456789012345);
    EXPECT_TRUE(r.hmd_poses[1].direct);
    ASSERT_EQ(r.commands.size(), 1u);
    EXPECT_NE(r.meta_json.find("test"), std::string::npos);
    EXPECT_DOUBLE_EQ(r.cameras[1].intrinsics.k1, test::icub_camera(1, true).intrinsics.k1);
    // It is still a frame directory: the plain reader takes its index.
    EXPECT_EQ(io::read_frame_index(dir / "index.csv").size(), 5u);
}

// A truncated index, a missing image, a corrupt line, a bad pose line: each named by
// file and line; everything else loads.
TEST(Recording, DamageIsReportedByFileAndLineAndTheGoodPartLoads) {
    const fs::path dir = test::test_output_dir("io") / "rec_damaged";
    write_sample(dir);
    {
        std::ofstream idx(dir / "index.csv", std::ios::app);
        idx << "left,3000,0,0,0,frames/left_00000077.jpg,77,-1,-1,-1,-1\n";  // image never written
        idx << "right,oops,0,0,0,frames/x.jpg,1,-1,-1,-1,-1\n";              // corrupt
        idx << "left,4000,0,0";                                              // truncated mid-line
        std::ofstream hmd(dir / "hmd_poses.csv", std::ios::app);
        hmd << "2,1030,nan,0,0,panoramic\n";
    }
    fs::remove(dir / "frames/right_00000001.jpg");
    const io::Recording r = io::Recording::load(dir);
    const std::string idx = (dir / "index.csv").string();
    EXPECT_TRUE(has(r.problems, idx + ":3: image")) << joined(r.problems);          // right_00000001 gone
    EXPECT_TRUE(has(r.problems, idx + ":7: image")) << joined(r.problems);
    EXPECT_TRUE(has(r.problems, idx + ":8: capture_time_ns 'oops'")) << joined(r.problems);
    EXPECT_TRUE(has(r.problems, idx + ":9: has 4 columns")) << joined(r.problems);
    EXPECT_TRUE(has(r.problems, (dir / "hmd_poses.csv").string() + ":4:")) << joined(r.problems);
    EXPECT_EQ(r.frames.size(), 4u);
    EXPECT_EQ(r.hmd_poses.size(), 2u);

    EXPECT_THROW(io::Recording::load(dir / "nonexistent"), Error);
    fs::remove(dir / "left.yaml");
    EXPECT_TRUE(test::fails_with([&] { io::Recording::load(dir); }, "left.yaml"));
}

// The disk going away mid-run: one clear error naming the file, the caller untouched.
TEST(Recording, AWriteFailureStopsTheRecordingNotTheRun) {
    const fs::path dir = test::test_output_dir("io") / "rec_fail";
    fs::remove_all(dir);
    io::RecordingWriter::Options o;
    o.dir = dir;
    o.cameras = {test::icub_camera(0, false), test::icub_camera(1, false)};
    io::RecordingWriter w(o);
    fs::remove_all(dir / "frames");
    std::ofstream(dir / "frames") << "a file where the frames directory was";
    StampedFrame f;
    f.image = std::make_shared<Image>(8, 8, PixelFormat::Bgr8);
    auto enc = std::make_shared<EncodedImage>();
    enc->bytes = {0xFF, 0xD8, 0xFF, 0xD9};
    f.encoded = enc;
    w.frame(f, 0);
    w.flush();
    EXPECT_NE(w.error().find("frames/left_00000000.jpg"), std::string::npos) << w.error();
    w.frame(f, 1);  // ignored from now on, no throw
    w.head_state(1, {});
    w.flush();
    EXPECT_EQ(w.frames_written(), 0u);
    io::RecordingWriter::Options bad = o;
    bad.dir = "/proc/panoview-cannot-create";
    EXPECT_THROW(io::RecordingWriter{bad}, Error);
}

// yarpdatadumper's own output (shared/yarp-captures/datadumper), and one written here
// with a gap, a duplicated stamp, a malformed line and a missing image.
TEST(YarpDump, ReadsRealDumpsAndReportsDamage) {
    const fs::path real = fs::path(PANOVIEW_TEST_SHARED_DIR) / "yarp-captures/datadumper";
    if (fs::exists(real)) {
        const auto cam = io::read_yarp_dump(real / "cam_left");
        EXPECT_TRUE(cam.images);
        ASSERT_EQ(cam.entries.size(), 3u) << joined(cam.problems);
        EXPECT_EQ(cam.entries[0].seq, 6u);
        EXPECT_DOUBLE_EQ(cam.entries[1].time_s, 1797050120.842420);
        EXPECT_EQ(cam.entries[1].time_ns, 1797050120842420000);
        EXPECT_EQ(cam.entries[2].image.filename(), "00000002.ppm");
        EXPECT_EQ(cam.entries[2].pixel_code, "rgb");
        const auto head = io::read_yarp_dump(real / "head_state");
        EXPECT_FALSE(head.images);
        ASSERT_EQ(head.entries.size(), 5u);
        EXPECT_EQ(head.entries[4].values, (std::vector<double>{10.0, 20.5, 30.25, 40.125, 50.0625, 60.03125}));
        EXPECT_TRUE(head.problems.empty()) << joined(head.problems);
    }

    const fs::path dir = test::test_output_dir("io") / "dump_head";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "info.log") << "Type: Bottle;\nStamp: rx;\n";
    std::ofstream(dir / "data.log") << "1 100.000000 1 2 3 4 5 6\n"
                                       "2 100.010000 1 2 3 4 5 6\n"
                                       "2 100.010000 1 2 3 4 5 6\n"      // duplicated stamp
                                       "6 100.050000 1 2 3 4 5 6\n"      // a gap of 3
                                       "7 100.06 1 two 3\n"              // malformed bottle
                                       "garbage\n"                       // malformed line
                                       "8 100.070000 7 8 9 10 11 12\n";
    const auto d = io::read_yarp_dump(dir);
    EXPECT_EQ(d.entries.size(), 4u) << joined(d.problems);
    EXPECT_EQ(d.duplicates, 1u);
    EXPECT_EQ(d.gaps, 2u);  // 3 missing before seq 6, and seq 7 (malformed) before 8
    EXPECT_EQ(d.malformed, 2u);
    const std::string log = (dir / "data.log").string();
    EXPECT_TRUE(has(d.problems, log + ":3: duplicated stamp")) << joined(d.problems);
    EXPECT_TRUE(has(d.problems, log + ":4: gap: 3 messages missing")) << joined(d.problems);
    EXPECT_TRUE(has(d.problems, log + ":6: malformed")) << joined(d.problems);

    const fs::path cams = test::test_output_dir("io") / "dump_cam";
    fs::remove_all(cams);
    fs::create_directories(cams);
    std::ofstream(cams / "info.log") << "Type: Image;\nStamp: rx;\n";
    io::write_image(cams / "00000000.ppm", Image(4, 2, PixelFormat::Bgr8));
    std::ofstream(cams / "data.log") << "1 100.0 00000000.ppm [rgb]\n2 100.1 00000001.ppm [rgb]\n";
    const auto c = io::read_yarp_dump(cams);
    EXPECT_EQ(c.entries.size(), 1u);
    EXPECT_EQ(c.missing, 1u);
    EXPECT_TRUE(has(c.problems, "00000001.ppm is missing")) << joined(c.problems);
    EXPECT_THROW(io::read_yarp_dump(cams / "nowhere"), Error);
}

