// The panorama export: atlases, ages and their projection as files, and the top-bottom
// stereo JPEG that 360 players read.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "expect_error.hpp"
#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/io/json_file.hpp"
#include "panoview/io/panorama_export.hpp"

using namespace panoview;
namespace fs = std::filesystem;

// The top-bottom stereo layout 360 players read: W x 2H, left eye on top; the JPEG
// carries Google's GPano equirectangular description in an APP1 XMP segment.
TEST(PanoramaExport, TopBottomLayoutAndGpanoMetadata) {
    Image l(8, 4, PixelFormat::Rgba8), r(8, 4, PixelFormat::Rgba8);
    for (std::size_t i = 0; i < l.pixels.size(); i += 4) {
        l.pixels[i] = 200;     // left: red
        r.pixels[i + 2] = 150;  // right: blue
    }
    const Image tb = io::top_bottom_stereo(l, r);
    EXPECT_EQ(tb.width, 8);
    EXPECT_EQ(tb.height, 8);
    EXPECT_EQ(tb.row(0)[2], 200);  // BGR: red in the top half
    EXPECT_EQ(tb.row(0)[0], 0);
    EXPECT_EQ(tb.row(7)[0], 150);  // blue in the bottom half
    EXPECT_EQ(tb.row(7)[2], 0);
    EXPECT_THROW(io::top_bottom_stereo(l, Image(4, 4, PixelFormat::Rgba8)), Error);

    const std::vector<std::uint8_t> jpeg{0xFF, 0xD8, 0xFF, 0xDB, 0x00, 0x02, 0xFF, 0xD9};
    const auto x = io::jpeg_with_gpano_xmp(jpeg, 4096, 4096, true);
    ASSERT_GT(x.size(), jpeg.size() + 30);
    EXPECT_EQ(x[2], 0xFF);
    EXPECT_EQ(x[3], 0xE1);  // APP1 right after SOI
    const std::size_t len = (std::size_t(x[4]) << 8) | x[5];
    EXPECT_EQ(len + 4 + jpeg.size() - 2, x.size());
    const std::string s(x.begin(), x.end());
    EXPECT_NE(s.find("http://ns.adobe.com/xap/1.0/"), std::string::npos);
    EXPECT_NE(s.find("GPano:ProjectionType=\"equirectangular\""), std::string::npos);
    EXPECT_NE(s.find("GPano:FullPanoWidthPixels=\"4096\" GPano:FullPanoHeightPixels=\"2048\""), std::string::npos);
    EXPECT_THROW(io::jpeg_with_gpano_xmp({1, 2, 3, 4}, 2, 1, false), Error);
}

// Synthetic atlases (no renderer): the left eye saw the upper half 250 ms before the
// reference time, the right eye everything. The files say so, texel for texel.
TEST(PanoramaExport, FilesHoldTheAtlasItsAgesAndItsProjection) {
    const int W = 64, H = 32;
    io::AtlasExport left{Image(W, H, PixelFormat::Rgba8), std::vector<std::uint32_t>(std::size_t(W) * H * 2, 0)};
    io::AtlasExport right{Image(W, H, PixelFormat::Rgba8), std::vector<std::uint32_t>(std::size_t(W) * H * 2, 0)};
    const std::uint64_t seen = 5'000'000'000;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const std::size_t i = std::size_t(y) * W + x;
            if (y < H / 2) {
                left.rgba.pixels[4 * i] = 220;  // red, seen
                left.rgba.pixels[4 * i + 3] = 255;
                left.stamps[2 * i] = std::uint32_t(seen & 0xffffffffu);
                left.stamps[2 * i + 1] = std::uint32_t(seen >> 32);
            }
            right.rgba.pixels[4 * i + 1] = 200;  // green, everywhere
            right.rgba.pixels[4 * i + 3] = 255;
            right.stamps[2 * i] = std::uint32_t(seen & 0xffffffffu);
            right.stamps[2 * i + 1] = std::uint32_t(seen >> 32);
        }
    const fs::path dir = test::test_output_dir("io") / "export";
    fs::remove_all(dir);
    const auto res = io::export_panorama(dir, {left, right}, 5'250'000'000, 0.0);
    EXPECT_NEAR(res.coverage[0], 0.5, 1e-9);
    EXPECT_NEAR(res.coverage[1], 1.0, 1e-9);
    const auto j = io::read_json(dir / "atlas_left.json", "export side file");
    EXPECT_EQ(j["projection"]["type"], "equirectangular");
    EXPECT_EQ(j["projection"]["width_px"].get<int>(), W);
    EXPECT_EQ(j["projection"]["height_px"].get<int>(), H);
    const Image png = io::read_image(dir / "atlas_left.png");  // BGR
    EXPECT_EQ(png.row(3)[3 * 10 + 2], 220);
    EXPECT_EQ(png.row(H - 3)[3 * 10 + 2], 0);
    const cv::Mat age = cv::imread((dir / "atlas_left_age.png").string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(age.type(), CV_16UC1);
    EXPECT_EQ(age.at<std::uint16_t>(3, 10), 250);
    EXPECT_EQ(age.at<std::uint16_t>(H - 3, 10), j["age"]["never_seen"].get<int>());
    const Image tb = io::read_image(dir / "panorama_360_TB.jpg");
    EXPECT_EQ(tb.width, W);
    EXPECT_EQ(tb.height, 2 * H);
    EXPECT_NEAR(tb.row(3)[3 * 10 + 2], 220, 12);      // left on top
    EXPECT_NEAR(tb.row(H + 3)[3 * 10 + 1], 200, 12);  // right below
    // Atlases that disagree are refused, naming why.
    io::AtlasExport small{Image(W / 2, H, PixelFormat::Rgba8), {}};
    EXPECT_TRUE(test::fails_with([&] { io::export_panorama(dir, {left, small}, 0, 0.0); }, "one size"));
    io::AtlasExport no_stamps{Image(W, H, PixelFormat::Rgba8), {}};
    EXPECT_TRUE(test::fails_with([&] { io::export_panorama(dir, {left, no_stamps}, 0, 0.0); }, "disagree in size"));
}
