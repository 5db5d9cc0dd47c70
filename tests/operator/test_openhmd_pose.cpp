// OpenHMD: its frame convention, its null device, and the profile a headset reports.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "expect_error.hpp"
#include "panoview/core/error.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "panoview/operator/openhmd_pose.hpp"

using namespace panoview;

// OpenHMD's frame (x right, y up, z back) turned into panoview's (x forward, y left, z up).
namespace {
// What OpenHMD's Rift driver reports for a DK2: its display-info values, and per eye the
// OpenGL frustum from the lens axis to the panel's edges at the eye-to-screen distance.
op::OpenHmdDisplay openhmd_dk2() {
    op::OpenHmdDisplay d;
    d.vendor = "Oculus VR, Inc.";
    d.product = "Rift (DK2)";
    d.path = "/dev/hidraw7";
    d.screen_width_px = 1920;
    d.screen_height_px = 1080;
    d.screen_width_m = 0.12576f;
    d.screen_height_m = 0.07074f;
    d.lens_separation_m = 0.0635f;
    d.lens_vertical_position_m = 0.03537f;
    const double ets = 0.041, hs = 0.12576, vs = 0.07074, sep = 0.0635, vc = 0.03537;
    for (int e = 0; e < 2; ++e) {
        const double l = e == 0 ? -(hs / 2 - sep / 2) : -sep / 2, r = e == 0 ? sep / 2 : hs / 2 - sep / 2;
        const double b = -vc, t = vs - vc, n = ets, f = n * 10e6;
        auto& m = d.projection[e];
        m.fill(0);
        m[0] = float(2 * n / (r - l));
        m[5] = float(2 * n / (t - b));
        m[8] = float((r + l) / (r - l));
        m[9] = float((t + b) / (t - b));
        m[10] = float(-(f + n) / (f - n));
        m[11] = -1;
        m[14] = float(-2 * f * n / (f - n));
    }
    d.distortion_k = {0.247f, -0.145f, 0.103f, 0.795f};
    d.aberration = {0.985f, 1.000f, 1.015f};
    return d;
}
}  // namespace

TEST(OpenHmd, QuaternionsBecomeYawPitchRollInPanoviewsConvention) {
    auto q_axis = [](double ax, double ay, double az, double deg) {
        const double h = deg_to_rad(deg) / 2;
        return std::array<float, 4>{float(ax * std::sin(h)), float(ay * std::sin(h)), float(az * std::sin(h)), float(std::cos(h))};
    };
    const auto id = q_axis(0, 1, 0, 0);
    const YprDeg z = op::ypr_from_openhmd_quat(id.data());
    EXPECT_NEAR(z.yaw, 0, 1e-5);
    // Turning left is a positive rotation about OpenHMD's +y (up).
    const auto left = q_axis(0, 1, 0, 30);
    EXPECT_NEAR(op::ypr_from_openhmd_quat(left.data()).yaw, 30, 1e-4);
    // Looking up is a positive rotation about OpenHMD's +x (right).
    const auto up = q_axis(1, 0, 0, 20);
    EXPECT_NEAR(op::ypr_from_openhmd_quat(up.data()).pitch, 20, 1e-4);
    // Rolling (left ear up) is a positive rotation about OpenHMD's -z (forward)...
    const auto roll = q_axis(0, 0, -1, 10);
    EXPECT_NEAR(op::ypr_from_openhmd_quat(roll.data()).roll, 10, 1e-4);
}

TEST(OpenHmd, TheNullDeviceOpensWithoutHardware) {
    const auto devices = op::OpenHmdPose::list();
    ASSERT_FALSE(devices.empty());
    op::OpenHmdPose hmd;  // the HMD null device here (not a controller)
    EXPECT_NE(hmd.name().find("HMD"), std::string::npos) << hmd.name();
    const YprDeg p = hmd.sample(0);
    EXPECT_TRUE(p.is_finite());
    EXPECT_NEAR(p.yaw, 0, 1e-3);
    // OpenHMD is updated on the device's own thread, whether or not anyone samples it.
    const auto t0 = std::chrono::steady_clock::now();
    while (hmd.updates() < 5 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10))
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_GE(hmd.updates(), 5u);
    EXPECT_THROW(op::OpenHmdPose(99), std::exception);
}

// A headset describes itself: the DK2's own report gives the profile shipped in dk2.json.
TEST(OpenHmd, ADk2sReportIsTheShippedDk2Profile) {
    std::vector<std::string> doubts;
    const HmdDescription d = op::hmd_description_from_openhmd(openhmd_dk2(), 75, &doubts);
    EXPECT_TRUE(doubts.empty()) << doubts.front();
    EXPECT_EQ(d.name, "Oculus VR, Inc. Rift (DK2)");
    EXPECT_NE(d.source.find("/dev/hidraw7"), std::string::npos);
    EXPECT_EQ(d.lens_separation_m, 0.0635);  // the maker's decimal, not the float's expansion
    const HmdProfile got = make_hmd_profile(d, "t");
    const HmdProfile want = io::load_hmd_profile(std::string(PANOVIEW_TEST_ASSET_DIR) + "/hmd/dk2.json");
    EXPECT_EQ(got.eye_width_px, want.eye_width_px);
    EXPECT_EQ(got.eye_height_px, want.eye_height_px);
    EXPECT_EQ(got.refresh_hz, want.refresh_hz);
    EXPECT_NEAR(got.eye_to_screen_m, want.eye_to_screen_m, 1e-8);  // a float's focal length
    EXPECT_EQ(got.distortion_k, want.distortion_k);
    EXPECT_EQ(got.aberration, want.aberration);
    // The same rays through every part of both panels.
    for (Eye e : {Eye::Left, Eye::Right})
        for (double x : {0.5, 300.5, 959.5})
            for (double y : {0.5, 540.5, 1079.5})
                for (int c = 0; c < 3; ++c)
                    EXPECT_LT((lens_tangent(got, e, {x, y}, c) - lens_tangent(want, e, {x, y}, c)).norm(), 1e-6)
                        << eye_name(e) << " " << x << "," << y << " channel " << c;
}

TEST(OpenHmd, ReportsTheLensModelCannotUseAreClearErrors) {
    auto error_of = [](auto edit) {
        op::OpenHmdDisplay d = openhmd_dk2();
        edit(d);
        return test::error_message([&] { op::hmd_description_from_openhmd(d, 75); });
    };
    using D = op::OpenHmdDisplay;
    EXPECT_EQ(error_of([](D&) {}), "");
    EXPECT_EQ(error_of([](D& d) { d.screen_width_m = NAN; }), "openhmd Rift (DK2): the device does not report its screen width");
    EXPECT_NE(error_of([](D& d) { d.lens_separation_m = -1; }).find("lens separation -1 is not a positive length"), std::string::npos);
    EXPECT_NE(error_of([](D& d) { d.screen_width_px = 1919; }).find("1919x1080 is not a panel of two eyes"), std::string::npos);
    EXPECT_NE(error_of([](D& d) { d.distortion_k[2] = INFINITY; }).find("universal distortion"), std::string::npos);
    EXPECT_NE(error_of([](D& d) { d.aberration[0] = 0; }).find("aberration"), std::string::npos);
    EXPECT_NE(error_of([](D& d) { d.projection[1][5] = NAN; }).find("no usable projection for the right eye"), std::string::npos);
    EXPECT_NE(error_of([](D& d) { d.projection[0][0] = 0; }).find("left eye's projection has no positive focal length"),
              std::string::npos);
    EXPECT_NE(error_of([](D& d) { d.lens_separation_m = 0.2f; }).find("openhmd Rift (DK2): lens separation"), std::string::npos);
    EXPECT_NE(error_of([](D& d) { d.distortion_k = {0, 0, 0, 0}; }).find("must not be zero"), std::string::npos);
    // Usable but doubtful: said, and the profile still made.
    std::vector<std::string> doubts;
    op::OpenHmdDisplay d = openhmd_dk2();
    d.projection[1][0] *= 1.03f;  // non-square pixels, or a driver's slip
    d.projection[0][8] += 0.05f;  // a view centred off the lens axis
    op::hmd_description_from_openhmd(d, 75, &doubts);
    ASSERT_EQ(doubts.size(), 2u);
    EXPECT_NE(doubts[0].find("focal lengths disagree"), std::string::npos) << doubts[0];
    EXPECT_NE(doubts[1].find("left eye's projection is centred 0.05"), std::string::npos) << doubts[1];
}

// OpenHMD's null device (no hardware) reports a display too: 1280x800, no distortion.
TEST(OpenHmd, TheNullDeviceDescribesItsDisplay) {
    op::OpenHmdPose hmd;
    std::vector<std::string> doubts;
    const HmdDescription d = op::hmd_description_from_openhmd(hmd.display(), 60, &doubts);
    EXPECT_TRUE(doubts.empty());
    EXPECT_EQ(d.eye_width_px, 640);
    EXPECT_EQ(d.eye_height_px, 800);
    EXPECT_EQ(d.screen_height_m, 0.0936);
    // OpenHMD builds its projection from a 125.5144 degree field of view.
    EXPECT_NEAR(d.eye_to_screen_m, 0.0936 / 2 / std::tan(deg_to_rad(125.5144) / 2), 1e-7);
    EXPECT_FALSE(make_hmd_profile(d, "t").has_distortion());
}
