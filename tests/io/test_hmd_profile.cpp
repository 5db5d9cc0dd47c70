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
