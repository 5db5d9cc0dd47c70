// Importing what robots already record: yarpdatadumper dumps of the cameras and the head
// state become a recording whose frames carry the interpolated orientation of their eye.
#include <gtest/gtest.h>

#include <fstream>

#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/io/recording.hpp"
#include "panoview/robot/icub_kinematics.hpp"
#include "panoview/robot/import.hpp"
#include "test_frames.hpp"

using namespace panoview;
namespace fs = std::filesystem;

namespace {

void write_cam_dump(const fs::path& dir, const std::vector<std::pair<int, double>>& seq_times) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "info.log") << "Type: Image;\nStamp: rx;\n[100.0] /icub/cam/left [connected]\n";
    std::ofstream log(dir / "data.log");
    int i = 0;
    for (const auto& [seq, t] : seq_times) {
        char name[32];
        std::snprintf(name, sizeof name, "%08d.ppm", i++);
        io::write_image(dir / name, test::smooth_texture(64, 48, unsigned(seq)));
        log << seq << ' ' << std::fixed << t << ' ' << name << " [rgb]\n";
    }
}

}  // namespace

// The published head kinematics (iKin's iCubEye chain): at zero every camera looks
// straight ahead, the eyes sit 34 mm either side; neck pitch and the eyes' tilt raise the
// view, neck yaw turns it left, version turns both eyes right, vergence turns them in.
TEST(IcubKinematics, PublishedChainGivesTheExpectedEyeOrientations) {
    using robot::icub_eye_ypr;
    for (Eye e : {Eye::Left, Eye::Right}) {
        const YprDeg z = icub_eye_ypr({0, 0, 0, 0, 0, 0}, e);
        EXPECT_NEAR(z.yaw, 0, 1e-9);
        EXPECT_NEAR(z.pitch, 0, 1e-9);
        EXPECT_NEAR(z.roll, 0, 1e-9);
        const auto p = robot::icub_eye_pose({0, 0, 0, 0, 0, 0}, e);
        EXPECT_NEAR(p.t_root_eye_m.y(), e == Eye::Left ? -0.034 : 0.034, 1e-9);  // root y points right
        EXPECT_NEAR(icub_eye_ypr({10, 0, 0, 0, 0, 0}, e).pitch, 10, 1e-9);
        EXPECT_NEAR(icub_eye_ypr({0, 0, 0, 10, 0, 0}, e).pitch, 10, 1e-9);
        EXPECT_NEAR(icub_eye_ypr({0, 0, 10, 0, 0, 0}, e).yaw, 10, 1e-9);
        EXPECT_NEAR(icub_eye_ypr({0, 10, 0, 0, 0, 0}, e).roll, 10, 1e-9);
        EXPECT_NEAR(icub_eye_ypr({0, 0, 0, 0, 10, 0}, e).yaw, -10, 1e-9);
    }
    EXPECT_NEAR(icub_eye_ypr({0, 0, 0, 0, 0, 10}, Eye::Left).yaw, -5, 1e-9);  // inwards
    EXPECT_NEAR(icub_eye_ypr({0, 0, 0, 0, 0, 10}, Eye::Right).yaw, 5, 1e-9);
    // The neck alone (eyes at zero): the closed form agrees with the chain, and its
    // inverse gives the joints back, for poses all over the iCub's range.
    for (double p : {-30.0, -10.0, 0.0, 15.0, 22.0})
        for (double r : {-20.0, 0.0, 12.0})
            for (double y : {-45.0, -5.0, 30.0, 45.0}) {
                const YprDeg chain = icub_eye_ypr({p, r, y, 0, 0, 0}, Eye::Left), closed = robot::icub_neck_ypr_from_joints(p, r, y);
                EXPECT_NEAR(chain.yaw, closed.yaw, 1e-9);
                EXPECT_NEAR(chain.pitch, closed.pitch, 1e-9);
                EXPECT_NEAR(chain.roll, closed.roll, 1e-9);
                const auto j = robot::icub_neck_joints_from_ypr(closed);
                EXPECT_NEAR(j[0], p, 1e-9);
                EXPECT_NEAR(j[1], r, 1e-9);
                EXPECT_NEAR(j[2], y, 1e-9);
            }
    // The state-vector helpers use the same model; a short vector is a clear error.
    const std::vector<double> state{10, 0, 20, 5, 8, 6};
    const YprDeg l = robot::icub_eye_orientation(state, Eye::Left);
    const YprDeg expect = icub_eye_ypr({10, 0, 20, 5, 8, 6}, Eye::Left);
    EXPECT_NEAR(l.yaw, expect.yaw, 1e-12);
    EXPECT_THROW(robot::icub_eye_orientation({1, 2, 3}, Eye::Left), Error);
}

// The torso part reports yaw, roll, pitch; the chain's first links run pitch, roll, yaw.
// Each torso joint turns the whole head about its own axis: bending forward (pitch) lowers
// the view, torso yaw turns it (the chain's sense: opposite to the neck's yaw), roll rolls
// it; and it composes with the neck's and eyes' joints.
TEST(IcubKinematics, TheTorsoMovesTheWholeHead) {
    using robot::icub_eye_ypr;
    const auto v2 = robot::IcubHeadVersion::V2;
    for (Eye e : {Eye::Left, Eye::Right}) {
        const YprDeg y = icub_eye_ypr({0, 0, 0, 0, 0, 0}, e, v2, {10, 0, 0});
        EXPECT_NEAR(y.yaw, -10, 1e-9);
        EXPECT_NEAR(y.pitch, 0, 1e-9);
        const YprDeg p = icub_eye_ypr({0, 0, 0, 0, 0, 0}, e, v2, {0, 0, 10});
        EXPECT_NEAR(p.pitch, -10, 1e-9);
        EXPECT_NEAR(p.yaw, 0, 1e-9);
        EXPECT_NEAR(icub_eye_ypr({0, 0, 0, 0, 0, 0}, e, v2, {0, 10, 0}).roll, -10, 1e-9);
        // Torso yaw against the neck's: turning the torso right and the neck left by as
        // much looks straight ahead again.
        EXPECT_NEAR(icub_eye_ypr({0, 0, 15, 0, 0, 0}, e, v2, {15, 0, 0}).yaw, 0, 1e-9);
        // Bending forward 20 deg, the neck pitched up 20: level again.
        EXPECT_NEAR(icub_eye_ypr({20, 0, 0, 0, 0, 0}, e, v2, {0, 0, 20}).pitch, 0, 1e-9);
    }
    // Through the state-vector helper, which the YARP robot stamps with.
    const YprDeg t = robot::icub_eye_orientation({0, 0, 0, 0, 0, 0}, Eye::Left, {}, {0, 0, 12});
    EXPECT_NEAR(t.pitch, -12, 1e-9);
}

TEST(Import, YarpDumpsBecomeARecordingWithInterpolatedOrientations) {
    const fs::path root = test::test_output_dir("robot") / "import";
    fs::remove_all(root);
    // Head states at 100.00, 100.10, 100.20 s (yaw 0, 10, 20), one malformed line, one
    // with too few joints; images at 100.05 (halfway), 100.15, a duplicate, 101.0 (far).
    fs::create_directories(root / "head");
    std::ofstream(root / "head/info.log") << "Type: Bottle;\nStamp: rx;\n";
    std::ofstream(root / "head/data.log") << "1 100.000000 0 0 0 0 0 0\n"
                                             "2 100.100000 0 0 10 0 0 0\n"
                                             "3 100.150000 1 2\n"
                                             "4 100.200000 0 0 20 0 0 0\n"
                                             "oops\n";
    write_cam_dump(root / "left", {{1, 100.05}, {2, 100.15}, {3, 101.0}});
    write_cam_dump(root / "right", {{1, 100.05}, {1, 100.05}, {2, 100.15}});
    robot::YarpImportOptions o;
    o.left = root / "left";
    o.right = root / "right";
    o.head = root / "head";
    o.out = root / "rec";
    o.cameras = {test::icub_camera(0, false), test::icub_camera(1, false)};
    const auto rep = robot::import_yarp_dump(o);
    EXPECT_EQ(rep.images[0], 3u);
    EXPECT_EQ(rep.matched[0], 2u);  // the one at 101.0 s is 800 ms from any head state
    EXPECT_EQ(rep.images[1], 2u);   // the duplicate was dropped while reading
    EXPECT_EQ(rep.matched[1], 2u);
    EXPECT_EQ(rep.head_samples, 3u);
    EXPECT_NEAR(rep.max_gap_ms, 50, 1e-3);
    std::string all;
    for (const auto& p : rep.problems) all += p + "\n";
    EXPECT_NE(all.find("head/data.log:3: head state has 2 joints"), std::string::npos) << all;
    EXPECT_NE(all.find("head/data.log:5: malformed"), std::string::npos) << all;
    EXPECT_NE(all.find("right/data.log:2: duplicated stamp"), std::string::npos) << all;
    EXPECT_NE(all.find("left/data.log:3: no head state within"), std::string::npos) << all;
    EXPECT_NE(all.find("intrinsics scaled"), std::string::npos) << all;  // 640x480 calibration, 64x48 images

    const io::Recording r = io::Recording::load(o.out);
    EXPECT_TRUE(r.problems.empty());
    ASSERT_EQ(r.frames.size(), 4u);
    EXPECT_EQ(r.cameras[0].intrinsics.width, 64);
    EXPECT_NEAR(r.cameras[0].intrinsics.fx, test::icub_camera(0, false).intrinsics.fx / 10, 1e-9);
    for (const auto& f : r.frames) {
        const double t = double(f.stamp.capture_time_ns) * 1e-9;
        EXPECT_NEAR(f.stamp.head.yaw, (t - 100.0) * 100.0, 1e-6) << t;  // interpolated: 5 at 100.05, 15 at 100.15 (neck yaw only)
    }
    EXPECT_EQ(io::read_image(r.frames[0].image).pixels, test::smooth_texture(64, 48, 1).pixels);  // lossless
    EXPECT_EQ(r.head_states.size(), 3u);
}

// The real dumps (tests/data/yarp-captures/yarp4/datadumper): the camera and the head were
// dumped ten seconds apart there, so the import needs a wide enough match window to pair them.
TEST(Import, TheRealYarpdatadumperSample) {
    const fs::path real = fs::path(PANOVIEW_TEST_DATA_DIR) / "yarp-captures/yarp4/datadumper";
    ASSERT_TRUE(fs::exists(real)) << real << " is part of the repository";
    robot::YarpImportOptions o;
    o.left = real / "cam_left";
    o.head = real / "head_state";
    o.out = test::test_output_dir("robot") / "import_real";
    fs::remove_all(o.out);
    o.cameras = {test::icub_camera(0, false), test::icub_camera(1, false)};
    EXPECT_EQ(robot::import_yarp_dump(o).matched[0], 0u);  // 8 to 10 s apart: nothing within 200 ms
    fs::remove_all(o.out);
    o.max_gap_ns = 15'000'000'000;
    const auto rep = robot::import_yarp_dump(o);
    EXPECT_EQ(rep.matched[0], 3u);
    const io::Recording r = io::Recording::load(o.out);
    ASSERT_EQ(r.frames.size(), 3u);
    // Joints 10 20.5 30.25 40.125 50.0625 60.03125: neck pitch 10, roll 20.5, yaw 30.25,
    // then the eyes' tilt, version and vergence.
    EXPECT_EQ(r.frames[0].stamp.capture_time_ns, 1797050119842420000);
    const YprDeg expect = robot::icub_eye_orientation({10, 20.5, 30.25, 40.125, 50.0625, 60.03125}, Eye::Left);
    EXPECT_NEAR(r.frames[0].stamp.head.yaw, expect.yaw, 1e-9);
    EXPECT_NEAR(r.frames[0].stamp.head.pitch, expect.pitch, 1e-9);
    // The red line of the fake frame grabber, row 11 in the first image.
    const Image img = io::read_image(r.frames[0].image);
    EXPECT_EQ(img.width, 32);
    EXPECT_EQ(img.row(11)[2], 255);
    EXPECT_EQ(img.row(10)[2], 0);
}

// A plain video (here an image sequence through VideoCapture) with a CSV of timed
// orientations: every frame lands in the recording with its interpolated orientation,
// losslessly.
TEST(Import, VideoWithAnOrientationTrack) {
    const fs::path dir = test::test_output_dir("robot") / "import_video";
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (int i = 0; i < 4; ++i) io::write_image(dir / ("v_" + std::to_string(i) + ".png"), test::smooth_texture(64, 48, 50 + i));
    std::ofstream(dir / "track.csv") << "time_ms,yaw_deg,pitch_deg,roll_deg\n0,0,0,0\n1000,40,8,0\n";
    robot::VideoImportOptions o;
    o.video.left = (dir / "v_%d.png").string();
    o.video.right = (dir / "v_%d.png").string();
    o.video.orientation_csv = dir / "track.csv";
    CameraModel cam;
    cam.intrinsics = CameraIntrinsics::ideal(64, 48, 60);
    o.video.cameras = {cam, cam};
    o.video.fps = 10;
    o.out = dir / "rec";
    const auto rep = robot::import_video(o);
    EXPECT_EQ(rep.matched[0], 4u);
    EXPECT_EQ(rep.matched[1], 4u);
    const io::Recording r = io::Recording::load(o.out);
    ASSERT_EQ(r.frames.size(), 8u);
    for (const auto& f : r.frames) EXPECT_NEAR(f.stamp.head.yaw, 40.0 * ns_to_ms(f.stamp.capture_time_ns) / 1000.0, 1e-9);
    EXPECT_EQ(io::read_image(r.frames[4].image).pixels, test::smooth_texture(64, 48, 52).pixels);
}
