// Analytic splice tests: geometry proven against core's pure functions, no goldens.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "gl_fixture.hpp"
#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/io/json_file.hpp"
#include "panoview/io/panorama_export.hpp"
#include "expect_error.hpp"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

using namespace panoview;
using test::GlTest;
namespace fs = std::filesystem;

namespace {

Image solid(int w, int h, std::uint8_t b, std::uint8_t g, std::uint8_t r) {
    Image img(w, h, PixelFormat::Bgr8);
    for (size_t i = 0; i < img.pixels.size(); i += 3) {
        img.pixels[i] = b;
        img.pixels[i + 1] = g;
        img.pixels[i + 2] = r;
    }
    return img;
}

const std::uint8_t* texel(const Image& atlas, int x, int y) { return atlas.row(y) + 4 * x; }

std::uint64_t stamp_at(const std::vector<std::uint32_t>& s, const AtlasSize& a, int x, int y) {
    const size_t i = 2 * (size_t(y) * a.width + x);
    return std::uint64_t(s[i]) | (std::uint64_t(s[i + 1]) << 32);
}

}  // namespace

class Splice : public GlTest {};

// Splice at P, view undistorted at P with the camera's intrinsics: the input
// frame comes back (PSNR over the interior, away from the feathered edge).
TEST_F(Splice, RoundTripReproducesTheFrame) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    const auto& K = cams[0].intrinsics;
    for (const YprDeg P : {YprDeg{0, 0, 0}, YprDeg{35, -20, 10}, YprDeg{-40, 18, -15}}) {
        renderer::PanoramaRenderer r(config(), cams, pinhole_of(K));
        const Image in_l = test::smooth_texture(K.width, K.height, 11);
        const Image in_r = test::smooth_texture(K.width, K.height, 12);
        r.splice(frame(Eye::Left, 1000, P, in_l));
        r.splice(frame(Eye::Right, 1000, P, in_r));
        r.render({P});
        const Image out = r.read_output();
        const Image mask = interior_mask(K.width, K.height, 16);
        const double psnr_l = test::psnr_db(eye_half(out, Eye::Left), in_l, &mask);
        const double psnr_r = test::psnr_db(eye_half(out, Eye::Right), in_r, &mask);
        EXPECT_GT(psnr_l, 35.0) << "pose " << P.yaw << "," << P.pitch << "," << P.roll;
        EXPECT_GT(psnr_r, 35.0);
        RecordProperty("psnr_db_" + std::to_string(int(P.yaw)), std::to_string(psnr_l));
    }
}

// A distorted camera: the undistorted view must match OpenCV's own undistortion.
TEST_F(Splice, UndistortionMatchesOpenCv) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, true), test::icub_camera(1, true)};
    const auto& K = cams[0].intrinsics;
    renderer::PanoramaRenderer r(config(), cams, pinhole_of(K));
    const YprDeg P{15, 5, 0};
    const Image in = test::smooth_texture(K.width, K.height, 5);
    r.splice(frame(Eye::Left, 1, P, in));
    r.render({P});
    const Image view = eye_half(r.read_output(), Eye::Left);

    const cv::Mat src(K.height, K.width, CV_8UC3, const_cast<std::uint8_t*>(in.pixels.data()));
    const cv::Mat Km = (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
    const cv::Mat D = (cv::Mat_<double>(1, 5) << K.k1, K.k2, K.p1, K.p2, K.k3);
    cv::Mat und;
    cv::undistort(src, und, Km, D);
    Image ref(K.width, K.height, PixelFormat::Bgr8);
    std::memcpy(ref.pixels.data(), und.data, ref.pixels.size());
    // Barrel distortion pulls the corners in: undistorted corners lie outside the frame.
    const Image mask = interior_mask(K.width, K.height, 40);
    EXPECT_GT(test::psnr_db(view, ref, &mask), 35.0);
}

// A marker at a known direction lands on its predicted atlas texel within half a pixel,
// with parallax from the eye offset, at several head poses.
TEST_F(Splice, MarkerLandsOnItsPredictedAtlasPixel) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, true), test::icub_camera(1, true)};
    const AtlasSize a{4096, 2048};
    double worst = 0;
    for (const YprDeg P : {YprDeg{0, 0, 0}, YprDeg{40, -25, 12}, YprDeg{-30, 20, -8}}) {
        renderer::PanoramaRenderer r(config(a.width, a.height), cams, pinhole_of(cams[0].intrinsics));
        const PlacedCamera pc = place_camera(cams[0], P);
        for (const Vec2& marker_px : {Vec2(320, 240), Vec2(150.3, 120.7), Vec2(500.6, 380.2)}) {
            r.clear();
            const Vec3 dir = direction_for_camera_pixel(pc, marker_px, 3.0);
            r.splice(frame(Eye::Left, 1, P, test::marker_frame(640, 480, marker_px, 2.0)));
            const Image atlas = r.read_atlas(Eye::Left);
            const Vec2 expect = atlas_pixel_from_direction(a, dir) - Vec2(0.5, 0.5);  // texel-centre coords
            const auto got = test::centroid(atlas, 1, 8, int(expect.x()) - 20, int(expect.y()) - 20,
                                            int(expect.x()) + 21, int(expect.y()) + 21);
            ASSERT_TRUE(got) << "no marker near " << expect.transpose();
            EXPECT_LT((*got - expect).norm(), 0.5) << "pose " << P.yaw << "," << P.pitch << " got "
                                                   << got->transpose() << " expected " << expect.transpose();
            worst = std::max(worst, (*got - expect).norm());
        }
    }
    RecordProperty("worst_px", std::to_string(worst));
}

// The +-180 degree seam and the poles: content arrives intact on both sides.
TEST_F(Splice, SeamAndPoles) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    const auto& K = cams[0].intrinsics;
    for (const YprDeg P : {YprDeg{180, 0, 0}, YprDeg{-175, 10, 5}, YprDeg{0, 85, 0}, YprDeg{120, -88, 0}}) {
        renderer::PanoramaRenderer r(config(), cams, pinhole_of(K));
        const Image in = test::smooth_texture(K.width, K.height, 21);
        r.splice(frame(Eye::Left, 1, P, in));
        r.render({P});
        const Image mask = interior_mask(K.width, K.height, 16);
        EXPECT_GT(test::psnr_db(eye_half(r.read_output(), Eye::Left), in, &mask), 35.0)
            << "pose " << P.yaw << "," << P.pitch;
        if (P.yaw == 180) {
            // Both edges of the atlas hold content.
            const Image atlas = r.read_atlas(Eye::Left);
            EXPECT_GT(texel(atlas, 0, 1024)[3], 0);
            EXPECT_GT(texel(atlas, 4095, 1024)[3], 0);
        }
        if (P.pitch == 85) {
            const Image atlas = r.read_atlas(Eye::Left);
            for (int x = 0; x < 4096; x += 512) EXPECT_EQ(texel(atlas, x, 0)[3], 255) << x;  // top row, all lons
        }
    }
}

// Newest on top by capture time: a late frame never covers newer content.
TEST_F(Splice, LateFrameDoesNotOverwriteNewerContent) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    const AtlasSize a{1024, 512};
    const YprDeg P{10, 0, 0};
    const Vec2 centre = atlas_pixel_from_direction(a, direction_for_camera_pixel(place_camera(cams[0], P), {320, 240}, 3.0));
    const int cx = int(centre.x()), cy = int(centre.y());
    for (bool late_second : {true, false}) {
        renderer::PanoramaRenderer r(config(a.width, a.height), cams, pinhole_of(cams[0].intrinsics));
        const auto red = frame(Eye::Left, 2'000'000'000, P, solid(640, 480, 0, 0, 255), 1);
        const auto blue = frame(Eye::Left, 1'000'000'000, P, solid(640, 480, 255, 0, 0), 0);
        if (late_second) {
            r.splice(red);
            r.splice(blue);  // arrives late: older
        } else {
            r.splice(blue);
            r.splice(red);
        }
        const Image atlas = r.read_atlas(Eye::Left);
        const std::uint8_t* t = texel(atlas, cx, cy);
        EXPECT_EQ(t[0], 255);  // red (RGBA)
        EXPECT_EQ(t[2], 0);
        EXPECT_EQ(stamp_at(r.read_atlas_stamps(Eye::Left), a, cx, cy), 2'000'000'000u);
        ASSERT_TRUE(r.newest(Eye::Left));
        EXPECT_EQ(r.newest(Eye::Left)->capture_time_ns, 2'000'000'000);
    }
}

TEST_F(Splice, FeatheredEdgeBlendsIntoOlderContent) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    const AtlasSize a{4096, 2048};
    renderer::PanoramaRenderer r(config(a.width, a.height), cams, pinhole_of(cams[0].intrinsics));
    r.splice(frame(Eye::Left, 1, {0, 0, 0}, solid(640, 480, 0, 0, 200)));
    r.splice(frame(Eye::Left, 2, {20, 0, 0}, solid(640, 480, 200, 0, 0)));
    const Image atlas = r.read_atlas(Eye::Left);
    // Walk along the equator from the second frame's centre (lon 20) towards the first's:
    // red rises smoothly (no hard seam) and every step is small.
    const Vec2 p20 = atlas_pixel_from_direction(a, direction_from_lon_lat(deg_to_rad(20), 0));
    const Vec2 pm10 = atlas_pixel_from_direction(a, direction_from_lon_lat(deg_to_rad(-10), 0));
    // 12 camera pixels of feather at 30 deg off-axis are about 10 texels here.
    int prev = -1, max_step = 0, ramp = 0;
    for (int x = int(p20.x()); x <= int(pm10.x()); ++x) {
        const int red = texel(atlas, x, a.height / 2)[0];
        if (prev >= 0) max_step = std::max(max_step, std::abs(red - prev));
        ramp += red > 10 && red < 190;
        prev = red;
    }
    EXPECT_EQ(prev, 200);
    EXPECT_LT(max_step, 40);
    EXPECT_GE(ramp, 6);
}

// A late frame goes under newer content: it fills the newer frame's feathered edge as if
// it had arrived first, so the atlas (colour, coverage and stamps) does not depend on the
// order frames arrive in.
TEST_F(Splice, ArrivalOrderDoesNotShowInTheAtlas) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    const AtlasSize a{2048, 1024};
    const auto older = frame(Eye::Left, 1'000'000'000, {0, 0, 0}, solid(640, 480, 0, 0, 200), 0);
    const auto newer = frame(Eye::Left, 2'000'000'000, {20, 5, 0}, solid(640, 480, 200, 40, 0), 1);
    renderer::PanoramaRenderer in_order(config(a.width, a.height), cams, pinhole_of(cams[0].intrinsics));
    renderer::PanoramaRenderer late(config(a.width, a.height), cams, pinhole_of(cams[0].intrinsics));
    in_order.splice(older);
    in_order.splice(newer);
    late.splice(newer);
    late.splice(older);  // arrives late
    const Image x = in_order.read_atlas(Eye::Left), y = late.read_atlas(Eye::Left);
    // What shows is colour times coverage: compared so (straight colour at a coverage of a
    // few 1/255 carries the 8-bit rounding of the intermediate atlas magnified).
    double worst = 0;
    int filled = 0;
    for (std::size_t i = 0; i < x.pixels.size(); ++i) {
        const int ax = x.pixels[i | 3], ay = y.pixels[i | 3];
        worst = std::max(worst, i % 4 == 3 ? std::abs(ax - ay)
                                           : std::abs(x.pixels[i] * ax - y.pixels[i] * ay) / 255.0);
    }
    // The newer frame's feathered edge over the older frame: partly covered by the newer,
    // fully covered once the older one fills under it.
    for (std::size_t i = 3; i < y.pixels.size(); i += 4) filled += y.pixels[i] == 255 && y.pixels[i - 3] > 10 && y.pixels[i - 1] > 10;
    EXPECT_LE(worst, 1.5);  // rounding, nothing more
    EXPECT_GT(filled, 1000);
    EXPECT_EQ(in_order.read_atlas_stamps(Eye::Left), late.read_atlas_stamps(Eye::Left));
}

TEST_F(Splice, BadFramesAreRejectedAndLeaveTheAtlasAlone) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(config(512, 256), cams, pinhole_of(cams[0].intrinsics));
    auto expect_reject = [&](const StampedFrame& f, const std::string& what) {
        EXPECT_TRUE(test::fails_with([&] { r.splice(f); }, what));
    };
    expect_reject(frame(Eye::Left, 1, {0, 0, 0}, solid(320, 240, 1, 2, 3)), "image is 320x240 but the left camera is 640x480");
    expect_reject(frame(Eye::Right, 1, {std::nan(""), 0, 0}, solid(640, 480, 1, 2, 3)), "NaN");
    expect_reject(frame(Eye::Left, -5, {0, 0, 0}, solid(640, 480, 1, 2, 3)), "negative");
    StampedFrame none;
    expect_reject(none, "no image");
    Image truncated = solid(640, 480, 1, 2, 3);
    truncated.pixels.resize(100);
    expect_reject(frame(Eye::Left, 1, {0, 0, 0}, truncated), "buffer size");
    EXPECT_EQ(r.stats().frames_rejected, 5u);
    EXPECT_EQ(r.stats().frames_spliced, 0u);
    const Image atlas = r.read_atlas(Eye::Left);
    for (size_t i = 3; i < atlas.pixels.size(); i += 4) ASSERT_EQ(atlas.pixels[i], 0);
    // ... and the renderer still works afterwards.
    r.splice(frame(Eye::Left, 1, {0, 0, 0}, solid(640, 480, 1, 2, 3)));
    EXPECT_EQ(r.stats().frames_spliced, 1u);
}

TEST_F(Splice, OnlyTheFootprintIsDispatched) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(config(), cams, pinhole_of(cams[0].intrinsics));
    r.splice(frame(Eye::Left, 1, {0, 0, 0}, solid(640, 480, 1, 2, 3)));
    // 60 x 47 degrees of a 360 x 180 atlas: about 4.4%; allow the lat/lon box margin.
    EXPECT_LT(r.stats().texels_dispatched, 4096ull * 2048 / 12);
}

// GPU timestamps for latency accounting: each mark resolves (without waiting) to a time
// between the CPU's clock before its work was submitted and after the GPU finished; marks
// resolve in submission order; a forgotten mark says so instead of inventing a time.
TEST_F(Splice, GpuMarksFallBetweenSubmissionAndCompletion) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(config(2048, 1024), cams, pinhole_of(cams[0].intrinsics));
    StampedFrame f;
    f.image = std::make_shared<Image>(test::smooth_texture(640, 480, 3));
    f.stamp = {Eye::Left, 1, 1000, {10, 5, 0}};
    const TimeNs t0 = monotonic_now_ns();
    const auto marks = r.splice(f);
    const TimeNs t1 = monotonic_now_ns();
    renderer::ViewParams v;
    r.render(v);
    const std::uint64_t rendered = r.mark_gpu();
    EXPECT_GE(marks.uploaded_ns, t0);
    EXPECT_LE(marks.uploaded_ns, t1);
    r.wait_idle();
    const TimeNs t2 = monotonic_now_ns();
    const auto s = r.gpu_time(marks.spliced_mark), d = r.gpu_time(rendered);
    ASSERT_TRUE(s && d);
    // A millisecond of slack for the clock calibration's own uncertainty.
    EXPECT_GE(*s, marks.uploaded_ns - 1'000'000);
    EXPECT_LE(*s, *d);
    EXPECT_LE(*d, t2 + 1'000'000);
    RecordProperty("splice_submit_to_mark_ms", std::to_string(ns_to_ms(*s - marks.uploaded_ns)));
    RecordProperty("splice_call_ms", std::to_string(ns_to_ms(t1 - t0)));
    RecordProperty("render_done_after_splice_ms", std::to_string(ns_to_ms(*d - *s)));
    EXPECT_FALSE(r.gpu_mark_pending(rendered));  // read once: no longer pending, still known
    EXPECT_EQ(r.gpu_time(rendered), d);
    EXPECT_FALSE(r.gpu_time(rendered + 1000));  // never issued
    for (int i = 0; i < 300; ++i) r.mark_gpu();  // the ring (256) wraps: the old mark is gone
    EXPECT_FALSE(r.gpu_time(rendered));
    EXPECT_FALSE(r.gpu_mark_pending(rendered));
}

// Recording's read-back never stalls the caller and gives exactly what the stalling
// read-back gives; with every slot busy it declines instead of waiting.
TEST_F(Splice, AsyncReadbackMatchesTheStallingOne) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(config(1024, 512), cams, pinhole_of(cams[0].intrinsics));
    StampedFrame f;
    f.image = std::make_shared<Image>(test::smooth_texture(640, 480, 5));
    f.stamp = {Eye::Left, 1, 1000, {0, 0, 0}};
    r.splice(f);
    r.render({});
    ASSERT_TRUE(r.start_output_readback(7));
    const Image sync = r.read_output();
    auto done = r.drain_output_readbacks();
    ASSERT_EQ(done.size(), 1u);
    EXPECT_EQ(done[0].tag, 7u);
    EXPECT_EQ(done[0].image.pixels, sync.pixels);
    int started = 0;
    for (int i = 0; i < 5; ++i) started += r.start_output_readback(i);
    EXPECT_EQ(started, 3);  // three slots, none collected yet
    EXPECT_EQ(r.drain_output_readbacks().size(), 3u);
    EXPECT_FALSE(r.poll_output_readback());
}

// Export: a known frame spliced, exported and read back from the files gives its pixels
// where the JSON side file's projection says, its age in the age image, and the
// top-bottom stereo panorama holds the left eye on top.
TEST_F(Splice, ExportedAtlasHoldsTheFrameAtTheDocumentedProjection) {
    CameraModel cam;
    cam.intrinsics = CameraIntrinsics::ideal(640, 480, 60);
    const std::array<CameraModel, 2> cams{cam, cam};
    renderer::PanoramaRenderer r(config(1024, 512, 0.0), cams, pinhole_of(cam.intrinsics));
    const YprDeg head{30, 10, 0};
    r.splice(frame(Eye::Left, 5'000'000'000, head, solid(640, 480, 0, 0, 220)));   // red (BGR)
    r.splice(frame(Eye::Right, 5'000'000'000, head, solid(640, 480, 0, 200, 0)));  // green
    const fs::path dir = test::test_output_dir("renderer") / "export";
    fs::remove_all(dir);
    const auto res = io::export_panorama(dir, {io::AtlasExport{r.read_atlas(Eye::Left), r.read_atlas_stamps(Eye::Left)},
                                               io::AtlasExport{r.read_atlas(Eye::Right), r.read_atlas_stamps(Eye::Right)}},
                                         5'250'000'000, 0.0);
    EXPECT_GT(res.coverage[0], 0.02);
    EXPECT_LT(res.coverage[0], 0.10);  // a 60x45 deg view of the 360x180 sphere is ~4%

    const auto j = io::read_json(dir / "atlas_left.json", "export side file");
    const auto& p = j["projection"];
    ASSERT_EQ(p["type"], "equirectangular");
    const double W = p["width_px"], H = p["height_px"];
    const double lon_l = p["longitude_deg_at_left_edge"], lon_r = p["longitude_deg_at_right_edge"];
    const double lat_t = p["latitude_deg_at_top_edge"], lat_b = p["latitude_deg_at_bottom_edge"];
    // The camera's optical axis: lon 30, lat 10, by the side file's own numbers.
    auto pixel = [&](double lon, double lat) {
        return std::pair<int, int>{int((lon - lon_l) / (lon_r - lon_l) * W), int((lat - lat_t) / (lat_b - lat_t) * H)};
    };
    const auto [x, y] = pixel(30, 10);
    const Image left = io::read_image(dir / "atlas_left.png");  // BGR
    ASSERT_EQ(left.width, 1024);
    EXPECT_EQ(left.row(y)[3 * x + 2], 220) << x << "," << y;
    EXPECT_EQ(left.row(y)[3 * x + 1], 0);
    const auto [bx, by] = pixel(-150, -40);  // behind and below: never seen
    EXPECT_EQ(left.row(by)[3 * bx + 2], 0);
    const cv::Mat age = cv::imread((dir / "atlas_left_age.png").string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(age.type(), CV_16UC1);
    EXPECT_EQ(age.at<std::uint16_t>(y, x), 250);  // ms before the reference time
    EXPECT_EQ(age.at<std::uint16_t>(by, bx), j["age"]["never_seen"].get<int>());

    const Image tb = io::read_image(dir / "panorama_360_TB.jpg");
    EXPECT_EQ(tb.width, 1024);
    EXPECT_EQ(tb.height, 1024);
    EXPECT_NEAR(tb.row(y)[3 * x + 2], 220, 12);        // left eye (red) on top
    EXPECT_NEAR(tb.row(512 + y)[3 * x + 1], 200, 12);  // right eye (green) below
    EXPECT_NEAR(tb.row(512 + y)[3 * x + 2], 0, 12);
}
