#include <gtest/gtest.h>

#include <fstream>

#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "expect_error.hpp"

using namespace panoview;
namespace fs = std::filesystem;

namespace {
std::string error_of(const std::string& json) {
    const fs::path p = test::test_output_dir("io/hmd") / "p.json";
    std::ofstream(p) << json;
    return test::error_message([&] { io::load_hmd_profile(p); });
}
}  // namespace

TEST(HmdProfileJson, ShippedProfilesLoad) {
    for (const char* n : {"dk2", "undistorted"}) {
        const HmdProfile h = io::load_hmd_profile(fs::path(PANOVIEW_TEST_ASSET_DIR) / "hmd" / (std::string(n) + ".json"));
        EXPECT_EQ(h.panel_width_px(), 1920);
        EXPECT_EQ(h.panel_height_px(), 1080);
        EXPECT_FALSE(h.source.empty());
    }
}

TEST(HmdProfileJson, BadProfilesAreClearErrors) {
    EXPECT_NE(error_of("{ not json").find("not valid JSON"), std::string::npos);
    EXPECT_NE(error_of(R"({"name": "x"})").find("missing or malformed key"), std::string::npos);
    const std::string base = R"({"name":"x","eye_resolution":[960,1080],"refresh_hz":75,"screen_size_m":[0.12576,0.07074],
      "lens_separation_m":0.0635,"eye_to_screen_m":0.041,"distortion_k":)";
    EXPECT_NE(error_of(base + "[1,2,3]}").find("distortion_k needs 4 values"), std::string::npos);
    EXPECT_NE(error_of(base + "[0,0,0,0]}").find("must not be zero"), std::string::npos);
    EXPECT_EQ(error_of(base + "[0,0,0,1]}"), "");
    EXPECT_NE(error_of("{}").find(".json"), std::string::npos);  // names the file
}

// A profile written out (what a recording keeps, what `info --openhmd --save-hmd` writes)
// reads back as the same profile to the bit.
TEST(HmdProfileJson, SavedDescriptionsLoadAsTheSameProfile) {
    for (const char* n : {"dk2", "dk2-quarter", "undistorted"}) {
        const fs::path src = fs::path(PANOVIEW_TEST_ASSET_DIR) / "hmd" / (std::string(n) + ".json");
        HmdDescription d = io::load_hmd_description(src);
        d.eye_calibration[1] = {0.25, -0.5, 0.125};  // the optional key too
        d.warp_scale_m = 0.04;
        const fs::path p = test::test_output_dir("io/hmd") / (std::string(n) + "_saved.json");
        io::save_hmd_description(p, d);
        const HmdProfile a = make_hmd_profile(d, "a"), b = io::load_hmd_profile(p);
        EXPECT_EQ(a.name, b.name);
        EXPECT_EQ(a.source, b.source);
        EXPECT_EQ(a.eye_width_px, b.eye_width_px);
        EXPECT_EQ(a.eye_height_px, b.eye_height_px);
        EXPECT_EQ(a.refresh_hz, b.refresh_hz);
        EXPECT_EQ(a.viewport_width_m, b.viewport_width_m);
        EXPECT_EQ(a.viewport_height_m, b.viewport_height_m);
        EXPECT_EQ(a.eye_to_screen_m, b.eye_to_screen_m);
        EXPECT_EQ(a.warp_scale_m, b.warp_scale_m);
        EXPECT_EQ(a.distortion_k, b.distortion_k);
        EXPECT_EQ(a.aberration, b.aberration);
        for (int e = 0; e < 2; ++e) {
            EXPECT_EQ(a.lens[e].centre_m, b.lens[e].centre_m);
            EXPECT_EQ(a.eye_calibration[e].yaw, b.eye_calibration[e].yaw);
            EXPECT_EQ(a.eye_calibration[e].pitch, b.eye_calibration[e].pitch);
            EXPECT_EQ(a.eye_calibration[e].roll, b.eye_calibration[e].roll);
        }
    }
    EXPECT_TRUE(test::fails_with([] { io::save_hmd_description("/nonexistent/dir/h.json", HmdDescription{}); },
                                 "/nonexistent/dir/h.json: cannot write"));
}
