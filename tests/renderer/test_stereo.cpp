// The stereo pass against the CPU reference: markers on predicted HMD pixels through the
// DK2 lens, direct mode, the unseen grid and the overlays.
#include <gtest/gtest.h>

#include "gl_fixture.hpp"
#include "expect_error.hpp"
#include "image_compare.hpp"
#include "panoview/io/hmd_profile_json.hpp"

using namespace panoview;
using namespace panoview::renderer;
using test::GlTest;

namespace {

HmdProfile dk2() { return io::load_hmd_profile(std::string(PANOVIEW_TEST_ASSET_DIR) + "/hmd/dk2.json"); }

// Where the stereo pass should draw sphere direction `dir` of eye `e`, for channel ch.
std::optional<Vec2> predicted_panel_px(const HmdProfile& h, const CameraModel& cam, Eye e, const YprDeg& hmd,
                                       const Vec3& dir, double radius, int ch) {
    const Mat3 R_view = rotation_from_ypr(hmd) * rotation_from_ypr(h.eye_calibration[int(e)]);
    const Vec3 origin = rotation_from_ypr(hmd) * cam.extrinsics.t_head_eye_m - cam.extrinsics.t_head_eye_m;
    const Vec3 ray = R_view.transpose() * (radius * dir - origin);
    if (ray.x() <= 0) return std::nullopt;
    return lens_panel_from_tangent(h, e, {-ray.y() / ray.x(), ray.z() / ray.x()}, ch);
}

}  // namespace

class Stereo : public GlTest {};

TEST_F(Stereo, MarkerLandsOnItsPredictedHmdPixelThroughTheDk2Lens) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, true), test::icub_camera(1, true)};
    const HmdProfile h = dk2();
    renderer::PanoramaRenderer r(config(), cams, h);
    const YprDeg P{20, -10, 5};
    const PlacedCamera pl = place_camera(cams[0], P), pr = place_camera(cams[1], P);
    const Vec2 mpx{290.4, 205.8};
    const Vec3 dir_l = direction_for_camera_pixel(pl, mpx, 3.0);
    const Vec3 dir_r = direction_for_camera_pixel(pr, mpx, 3.0);
    r.splice(frame(Eye::Left, 1, P, test::marker_frame(640, 480, mpx, 2.5)));
    r.splice(frame(Eye::Right, 1, P, test::marker_frame(640, 480, mpx, 2.5)));
    // Several HMD orientations, none equal to the capture pose: the operator looked away.
    double worst = 0;
    for (const YprDeg Q : {YprDeg{20, -10, 5}, YprDeg{30, -5, 0}, YprDeg{8, -20, -6}}) {
        r.render({Q});
        const Image out = r.read_output();
        for (Eye e : {Eye::Left, Eye::Right}) {
            const Vec3& dir = e == Eye::Left ? dir_l : dir_r;
            const auto p = predicted_panel_px(h, cams[int(e)], e, Q, dir, 3.0, 1);
            ASSERT_TRUE(p);
            const Vec2 expect = *p - Vec2(0.5, 0.5) + Vec2(e == Eye::Left ? 0 : h.eye_width_px, 0);
            const auto got = test::centroid(out, 1, 40, int(expect.x()) - 25, int(expect.y()) - 25,
                                            int(expect.x()) + 26, int(expect.y()) + 26);
            ASSERT_TRUE(got) << "no marker near " << expect.transpose();
            EXPECT_LT((*got - expect).norm(), 0.5)
                << eye_name(e) << " hmd " << Q.yaw << "," << Q.pitch << " got " << got->transpose() << " expected "
                << expect.transpose();
            worst = std::max(worst, (*got - expect).norm());
        }
    }
    RecordProperty("worst_px", std::to_string(worst));
}

// Direct mode: the newest frame head-locked, wherever the operator looks.
TEST_F(Stereo, DirectModeShowsTheNewestFrameHeadLocked) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    const auto& K = cams[0].intrinsics;
    renderer::PanoramaRenderer r(config(), cams, pinhole_of(K));
    const Image old_frame = test::smooth_texture(640, 480, 1);
    const Image newest = test::smooth_texture(640, 480, 2);
    r.splice(frame(Eye::Left, 2000, {30, 10, 0}, newest));
    r.splice(frame(Eye::Left, 1000, {-20, 0, 0}, old_frame));  // late and older: not shown
    renderer::ViewParams v;
    v.mode = renderer::ViewMode::Direct;
    v.hmd = {-25, 7, 3};
    r.render(v);
    const Image mask = interior_mask(640, 480, 2);
    EXPECT_GT(test::psnr_db(eye_half(r.read_output(), Eye::Left), newest, &mask), 40.0);
}

TEST_F(Stereo, UnseenTexelsShowADarkGrid) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(config(1024, 512), cams, dk2());
    r.render({{0, 0, 0}});
    const Image out = r.read_output();
    int lines = 0, brightest = 0;
    for (size_t i = 0; i < out.pixels.size(); i += 4) {
        const int v = out.pixels[i + 1];
        brightest = std::max(brightest, v);
        lines += v > 25;
        EXPECT_EQ(out.pixels[i], out.pixels[i + 2]) << "grid is neutral grey";
    }
    EXPECT_LE(brightest, 45);   // dark
    EXPECT_GT(lines, 2000);     // but a grid, not a flat colour
}

TEST_F(Stereo, FootprintOverlayOutlinesTheNewestFrame) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    const auto& K = cams[0].intrinsics;
    // A view wider than the camera so the whole outline is visible.
    const HmdProfile wide = HmdProfile::pinhole(640, 480, K.fx * 0.6, K.cx, K.cy);
    renderer::PanoramaRenderer r(config(), cams, wide);
    r.splice(frame(Eye::Left, 1, {0, 0, 0}, test::smooth_texture(640, 480, 3)));
    auto orange = [&](const Image& img) {
        int n = 0;
        for (size_t i = 0; i < img.pixels.size(); i += 4)
            n += img.pixels[i] == 255 && img.pixels[i + 1] == 140 && img.pixels[i + 2] == 0;
        return n;
    };
    renderer::ViewParams v;
    r.render(v);
    EXPECT_EQ(orange(eye_half(r.read_output(), Eye::Left)), 0);
    v.overlays = renderer::kOverlayFootprint;
    r.render(v);
    const Image left = eye_half(r.read_output(), Eye::Left);
    // The outline: about 2 x (640 + 480) x 0.6 pixels long, a few pixels wide.
    EXPECT_GT(orange(left), 1500);
    // The frame centre stays clear; a point on the frame's left edge is outlined.
    const auto edge = test::centroid(left, 0, 250, 0, 230, 200, 250);
    ASSERT_TRUE(edge);
    EXPECT_NEAR(edge->x(), K.cx - 0.6 * (K.cx + 0.5), 2.0);
}

TEST_F(Stereo, AgeTintGrowsWithAge) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(config(), cams, pinhole_of(cams[0].intrinsics));
    r.splice(frame(Eye::Left, 1'000'000'000, {0, 0, 0}, test::smooth_texture(640, 480, 4)));
    auto blue_minus_red = [&](TimeNs now) {
        renderer::ViewParams v;
        v.overlays = renderer::kOverlayAgeTint;
        v.display_time_ns = now;
        r.render(v);
        const Image img = eye_half(r.read_output(), Eye::Left);
        double s = 0;
        for (size_t i = 0; i < img.pixels.size(); i += 4) s += int(img.pixels[i + 2]) - int(img.pixels[i]);
        return s / (img.pixels.size() / 4);
    };
    const double fresh = blue_minus_red(1'000'000'000);
    const double aged = blue_minus_red(6'000'000'000);
    const double untinted = [&] {
        r.render({});
        const Image img = eye_half(r.read_output(), Eye::Left);
        double s = 0;
        for (size_t i = 0; i < img.pixels.size(); i += 4) s += int(img.pixels[i + 2]) - int(img.pixels[i]);
        return s / (img.pixels.size() / 4);
    }();
    EXPECT_NEAR(fresh, untinted, 0.5);
    EXPECT_GT(aged, fresh + 20);
}

TEST(StereoPath, NamesRoundTripAndAutoFollowsTheRasteriser) {
    using renderer::StereoPath;
    for (StereoPath p : {StereoPath::Auto, StereoPath::LensGrid, StereoPath::PerPixel})
        EXPECT_EQ(renderer::parse_stereo_path(renderer::stereo_path_name(p)), p);
    EXPECT_TRUE(test::fails_with([] { renderer::parse_stereo_path("mesh"); }, "'mesh'"));
    EXPECT_EQ(renderer::resolve_stereo_path(StereoPath::Auto, true), StereoPath::LensGrid);
    EXPECT_EQ(renderer::resolve_stereo_path(StereoPath::Auto, false), StereoPath::PerPixel);
    for (bool software : {false, true}) {
        EXPECT_EQ(renderer::resolve_stereo_path(StereoPath::LensGrid, software), StereoPath::LensGrid);
        EXPECT_EQ(renderer::resolve_stereo_path(StereoPath::PerPixel, software), StereoPath::PerPixel);
    }
}

// Auto takes the lens grid here only because llvmpipe is a CPU rasteriser; per pixel, no
// grid cell is worked out or drawn (one whole-viewport cell per eye), on any GL.
TEST_F(Stereo, StereoPathIsResolvedAtStartAndPerPixelDrawsNoGrid) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::RendererConfig c = config(512, 256);
    EXPECT_EQ(renderer::RendererConfig{}.stereo_path, renderer::StereoPath::Auto);
    c.stereo_path = renderer::StereoPath::Auto;
    {
        renderer::PanoramaRenderer r(c, cams, dk2());
        EXPECT_EQ(r.config().stereo_path,
                  context().info().software ? renderer::StereoPath::LensGrid : renderer::StereoPath::PerPixel);
    }
    c.stereo_path = renderer::StereoPath::LensGrid;
    renderer::PanoramaRenderer grid(c, cams, dk2());
    grid.render({{10, 5, 0}});
    EXPECT_GT(grid.stats().grid_cells_interpolated, 0u);
    c.stereo_path = renderer::StereoPath::PerPixel;
    renderer::PanoramaRenderer per_pixel(c, cams, dk2());
    per_pixel.render({{10, 5, 0}});
    EXPECT_EQ(per_pixel.stats().grid_cells_interpolated, 0u);
    EXPECT_EQ(per_pixel.stats().grid_cells_direction, 0u);
    EXPECT_EQ(per_pixel.stats().grid_cells_drawn, 2u);
}

TEST_F(Stereo, NonFiniteHmdPoseIsRefused) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(config(512, 256), cams, dk2());
    EXPECT_THROW(r.render({{0, std::nan(""), 0}}), std::exception);
    EXPECT_NO_THROW(r.render({{0, 0, 0}}));
}

TEST_F(Stereo, StatusPanelIsDrawnOverBothEyesAndRemovable) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(config(512, 256), cams, dk2());
    r.render({});
    const Image plain = r.read_output();
    Image panel(100, 40, PixelFormat::Rgba8);
    for (size_t i = 0; i < panel.pixels.size(); i += 4) {
        panel.pixels[i] = 255;  // opaque red
        panel.pixels[i + 3] = 255;
    }
    r.set_hud(panel);
    r.render({});
    const Image with = r.read_output();
    int red_left = 0, red_right = 0;
    for (int y = 0; y < with.height; ++y)
        for (int x = 0; x < with.width; ++x) {
            const std::uint8_t* p = with.row(y) + 4 * x;
            if (p[0] == 255 && p[1] == 0 && p[2] == 0) (x < 960 ? red_left : red_right)++;
        }
    EXPECT_EQ(red_left, 100 * 40);
    EXPECT_EQ(red_right, 100 * 40);
    r.set_hud({});
    r.render({});
    EXPECT_EQ(test::compare_rgb(r.read_output(), plain).max_abs, 0);
    EXPECT_THROW(r.set_hud(Image(4, 4, PixelFormat::Bgr8)), std::exception);
}

// Every program is built (and, warmed up, drawn once hidden) at start: switching overlays,
// modes and the status panel in the display loop builds nothing, and the warm-up draws
// leave nothing behind (state that would change a later frame).
TEST_F(Stereo, EveryProgramIsReadyAtStartAndTheWarmUpLeavesNothingBehind) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    Image panel(64, 16, PixelFormat::Rgba8);
    for (size_t i = 3; i < panel.pixels.size(); i += 4) panel.pixels[i] = 200;
    // The same frames and views through a renderer built with and one without the
    // warm-up; the second is built after the first has drawn (one GL context: state the
    // warm-up left behind would reach both if they were built together).
    auto run = [&](bool warm_up, std::uint32_t* built_at_start) {
        auto cfg = config(1024, 512);
        cfg.warm_up_programs = warm_up;
        renderer::PanoramaRenderer r(cfg, cams, dk2());
        *built_at_start = r.stats().programs_built;
        r.splice(frame(Eye::Left, 1'000'000, {0, 0, 0}, test::marker_frame(640, 480, {320, 240}, 3)));
        r.splice(frame(Eye::Right, 1'000'000, {0, 0, 0}, test::marker_frame(640, 480, {320, 240}, 3)));
        std::vector<Image> out;
        for (int i = 0; i < 10; ++i) {
            renderer::ViewParams v;
            v.hmd = {double(i) - 5, 2, 0};
            v.overlays = std::uint32_t(i % 4);
            v.mode = i == 8 ? renderer::ViewMode::Direct : renderer::ViewMode::Panoramic;
            v.display_time_ns = 2'000'000;
            if (i == 5) r.set_hud(panel);
            r.render(v);
            out.push_back(r.read_output());
        }
        // Nothing was built in the loop.
        EXPECT_EQ(r.stats().programs_built, *built_at_start);
        return out;
    };
    std::uint32_t built_cold = 0, built_warm = 0;
    const std::vector<Image> cold = run(false, &built_cold);
    const std::vector<Image> warm = run(true, &built_warm);
    EXPECT_GT(built_cold, 20u);  // 4 overlay sets x (per pixel, 2 lookups x seen/unseen), direct, splice, HUD
    EXPECT_EQ(built_warm, built_cold);
    for (std::size_t i = 0; i < cold.size(); ++i)
        EXPECT_EQ(test::compare_rgb(warm[i], cold[i]).max_abs, 0) << i;
}

// No growth: frames, renders and read-backs reuse the renderer's GL storage, and
// destroying it gives every byte back.
TEST_F(Stereo, GlStorageIsFixedWhileRunningAndReleased) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    const std::size_t before = gl::allocated_bytes();
    {
        renderer::PanoramaRenderer r(config(1024, 512), cams, dk2());
        EXPECT_GT(gl::allocated_bytes(), before + 2 * 1024 * 512 * 12);  // both eyes' colour and stamps
        std::size_t built = 0;
        for (int i = 0; i < 40; ++i) {
            if (i == 4) built = gl::allocated_bytes();  // after the first read-back made its buffers
            const YprDeg P{double(i % 20) - 10, 5, 0};
            r.splice(frame(Eye(i % 2), 1'000'000 + i, P, test::marker_frame(640, 480, {320, 240}, 3)));
            renderer::ViewParams v;
            v.hmd = P;
            v.overlays = i % 4 == 0 ? renderer::kOverlayFootprint : renderer::kOverlayNone;
            r.render(v);
            r.start_output_readback(std::uint64_t(i));
            r.poll_output_readback();
        }
        r.drain_output_readbacks();
        EXPECT_EQ(gl::allocated_bytes(), built);
    }
    EXPECT_EQ(gl::allocated_bytes(), before);
}
