// panoview as an OpenXR application against a real runtime: Monado (../shared/peers, its
// null compositor and simulated HMD, in-process), with the Khronos validation layer.
// Run through tests/xr/with_monado.sh, which sets the runtime's environment or skips.
// The null compositor composites nothing, so the checks stop at panoview's side of the
// boundary: the session's states, the frames and layers submitted, and what panoview
// wrote into the runtime's swapchain images, read back here by panoview's own GL.
#include <gtest/gtest.h>

#include <cstdlib>
#include <thread>

#include "expect_error.hpp"
#include "gl_fixture.hpp"
#include "image_compare.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/operator/display_loop.hpp"
#include "panoview/operator/xr_display.hpp"
#include "panoview/renderer/gl_interop.hpp"

using namespace panoview;
using test::GlTest;

namespace {

// Rows of a GL texture read back (bottom-up) turned top row first.
Image flipped(Image img) {
    const std::size_t row = std::size_t(img.width) * 4;
    std::vector<std::uint8_t> tmp(row);
    for (int y = 0; y < img.height / 2; ++y) {
        std::uint8_t* a = img.pixels.data() + std::size_t(y) * row;
        std::uint8_t* b = img.pixels.data() + std::size_t(img.height - 1 - y) * row;
        std::copy_n(a, row, tmp.data());
        std::copy_n(b, row, a);
        std::copy_n(tmp.data(), row, b);
    }
    return img;
}

// The image a swapchain shows next (its last released), read back top row first.
Image shown_image(const xr::Swapchain& sc) {
    return flipped(gl::read_texture_rgba8(sc.images()[sc.last_released()], sc.width(), sc.height()));
}

// A run that went as asked: at least `frames` submitted, nothing refused or reported,
// FOCUSED reached, and the session ended (EXITING) because panoview asked.
void expect_clean_run(const op::XrSummary& s, std::uint64_t frames) {
    EXPECT_GE(s.frames_submitted, frames);
    EXPECT_EQ(s.validation_errors, 0u);
    EXPECT_EQ(s.layers_refused, 0u);
    EXPECT_FALSE(s.lost);
    EXPECT_NE(std::find(s.states.begin(), s.states.end(), "FOCUSED"), s.states.end()) << s.json();
    ASSERT_FALSE(s.states.empty());
    EXPECT_EQ(s.states.back(), "EXITING") << s.json();
    EXPECT_EQ(s.end, "the session ended as asked");
}

// As golden images are compared: per-test tolerance; on failure both pictures written.
::testing::AssertionResult same_picture(const Image& actual, const Image& expected, const std::string& name, int max_abs,
                                        double max_mean) {
    const test::ImageDiff d = test::compare_rgb(actual, expected);
    if (!d.size_mismatch && d.max_abs <= max_abs && d.mean <= max_mean) return ::testing::AssertionSuccess();
    const auto dir = test::test_output_dir("openxr");
    io::write_image(dir / (name + "_actual.png"), actual);
    io::write_image(dir / (name + "_expected.png"), expected);
    return ::testing::AssertionFailure() << name << ": max " << d.max_abs << " mean " << d.mean
                                         << (d.size_mismatch ? " (sizes differ)" : "") << "; pictures in " << dir;
}

// Until the runtime has begun the session (READY came), or a few seconds.
void wait_until_running(xr::Session& s) {
    for (int i = 0; i < 300 && !s.running(); ++i) {
        s.poll_events();
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

class OpenXr : public GlTest {
protected:
    void SetUp() override {
        if (!std::getenv("XR_RUNTIME_JSON")) GTEST_SKIP() << "no XR_RUNTIME_JSON: run through tests/xr/with_monado.sh";
    }
    // Validation is Monado's own: it checks every call (a refused one throws here) and
    // reports through XR_EXT_debug_utils (counted in validation_errors), and the test's
    // FAIL_REGULAR_EXPRESSION fails on any error it logs. Debian's Khronos layer (1.0.20)
    // predates XR_MNDX_egl_enable and refuses its binding, so it cannot run here.
    static xr::SessionOptions options() { return {}; }
    // A renderer with a few frames spliced around straight ahead.
    struct Scene {
        std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
        std::vector<StampedFrame> frames;
        Scene() {
            const auto& K = cams[0].intrinsics;
            // Fresh captures: the compositor drops frames that waited past its limit.
            const TimeNs now = monotonic_now_ns();
            for (int i = 0; i < 6; ++i)
                for (int e = 0; e < 2; ++e)
                    frames.push_back(frame(Eye(e), now + i * 1'000'000, YprDeg{-25.0 + 10 * i, 4.0 * (i % 2), 0},
                                           test::smooth_texture(K.width, K.height, unsigned(7 + i + 10 * e)), std::uint64_t(i)));
        }
    };
};

}  // namespace

// The whole path with projection layers: the session reaches FOCUSED, N frames go out,
// the picture in the swapchain is the headless renderer's at the same located views, and
// the session ends cleanly when asked, with nothing reported by the validation layer.
TEST_F(OpenXr, ProjectionLayersShowTheHeadlessRenderersPicture) {
    xr::Session session(context(), options());
    EXPECT_NE(session.runtime_name().find("Monado"), std::string::npos) << session.runtime_name();
    Scene scene;
    renderer::PanoramaRenderer r(config(1024, 512), scene.cams, HmdProfile::pinhole(64, 64, 40, 31.5, 31.5));
    op::XrHeadPose pose(session);
    op::CompositorConfig ccfg;
    op::Compositor comp(r, nullptr, pose, ccfg);
    op::DisplayLoopConfig dcfg;
    dcfg.status = false;  // compared with a renderer that draws none
    op::DisplayLoop display(r, comp, nullptr, nullptr, nullptr, dcfg);
    op::XrDisplayConfig xcfg;
    xcfg.layers = xr::LayerMode::Projection;
    xcfg.until_frames = 8;
    xcfg.until_spliced = 12;
    xcfg.duration_ns = 60'000'000'000;  // a deadline only
    Image shown;
    op::XrFrameInfo last;
    std::unique_ptr<op::XrDisplay> xd;
    bool pushed = false;
    xcfg.on_submitted = [&](const op::XrFrameInfo& info) {
        // The frames arrive once the session runs (captured now: the compositor drops
        // frames that waited too long, and a cold start can take seconds).
        if (!pushed) {
            const TimeNs now = monotonic_now_ns();
            for (auto f : scene.frames) {
                f.stamp.capture_time_ns += now - scene.frames.front().stamp.capture_time_ns;
                comp.push(f);
            }
            pushed = true;
        }
        if (!info.rendered) return;
        const xr::Swapchain* sc = xd->projection_swapchain();
        ASSERT_NE(sc, nullptr);
        shown = shown_image(*sc);
        last = info;
    };
    xd = std::make_unique<op::XrDisplay>(r, comp, display, pose, session, xcfg);
    const op::XrSummary s = xd->run({});

    expect_clean_run(s, 8);
    EXPECT_EQ(r.stats().frames_spliced, scene.frames.size());
    // The runtime predicts the pose for the display time: ahead of when it was located
    // (a frame late on a busy machine may have none left, so not every frame).
    ASSERT_FALSE(s.horizon_ms.empty());
    EXPECT_GT(*std::max_element(s.horizon_ms.begin(), s.horizon_ms.end()), 0);

    // The headless renderer, made afresh at the same views, shows the same picture.
    ASSERT_TRUE(last.rendered && last.views);
    const auto& layout = *xd->layout();
    renderer::PanoramaRenderer ref(config(1024, 512), scene.cams, layout.profile);
    for (const auto& f : scene.frames) ref.splice(f);
    renderer::ViewParams v;
    v.hmd = last.head;
    v.head_position_m = last.head_position_m;  // (a 6-DoF runtime's head moves the eyes)
    v.overlays = ccfg.overlays;
    v.display_time_ns = 0;
    ref.render(v);
    const Image expected = ref.read_output();
    ASSERT_EQ(shown.width, 2 * layout.eye_width_px);
    ASSERT_EQ(shown.height, layout.eye_height_px);
    // Not bit-exact: the two renderers' footprint outline and age differ only in the
    // frame times they were given, which the default overlay (footprint) ignores.
    EXPECT_TRUE(same_picture(shown, expected, "projection", 2, 0.05));
    // And the picture is not empty: the frames' texture shows.
    const test::ImageDiff vs_black = test::compare_rgb(shown, Image(shown.width, shown.height, PixelFormat::Rgba8));
    EXPECT_GT(vs_black.mean, 10);
}

// Equirect layers: each eye's swapchain holds that eye's atlas as OpenXR's GL images are
// (bottom row first), and after the first full copy only what the splices changed is
// copied, never the whole atlas each frame.
TEST_F(OpenXr, EquirectLayersHoldTheAtlasAndCopyOnlyWhatChanged) {
    xr::Session session(context(), options());
    ASSERT_TRUE(session.equirect()) << "Monado 24 offers XR_KHR_composition_layer_equirect2";
    Scene scene;
    renderer::PanoramaRenderer r(config(1024, 512), scene.cams, HmdProfile::pinhole(64, 64, 40, 31.5, 31.5));
    op::XrHeadPose pose(session);
    op::CompositorConfig ccfg;
    ccfg.render_view = false;  // the runtime re-projects the atlases itself
    op::Compositor comp(r, nullptr, pose, ccfg);
    op::DisplayLoopConfig dcfg;
    std::unique_ptr<op::XrDisplay> xd;
    Image panel_shown;
    dcfg.on_status = [&](const Image& panel) {
        if (xd) xd->set_status(panel);
        panel_shown = panel;
    };
    op::DisplayLoop display(r, comp, nullptr, nullptr, nullptr, dcfg);
    op::XrDisplayConfig xcfg;
    xcfg.layers = xr::LayerMode::Equirect;
    xcfg.until_frames = 16;
    xcfg.until_spliced = 12;
    xcfg.duration_ns = 60'000'000'000;  // a deadline only
    std::size_t pushed = 0;
    Image panel_at_last_render;  // what the quad layer got (only rendered frames refresh it)
    xcfg.on_submitted = [&](const op::XrFrameInfo& info) {
        if (info.rendered) panel_at_last_render = panel_shown;
        // A frame pair arrives each refresh, as from a network, captured now.
        for (int k = 0; k < 2 && pushed < scene.frames.size(); ++k) {
            StampedFrame f = scene.frames[pushed++];
            f.stamp.capture_time_ns = monotonic_now_ns();
            comp.push(f);
        }
    };
    xd = std::make_unique<op::XrDisplay>(r, comp, display, pose, session, xcfg);
    const op::XrSummary s = xd->run({});
    EXPECT_EQ(s.layers, xr::LayerMode::Equirect);
    expect_clean_run(s, 12);
    ASSERT_EQ(r.stats().frames_spliced, scene.frames.size());

    const long long atlas = 1024LL * 512;
    for (int e = 0; e < 2; ++e) {
        const xr::Swapchain* sc = xd->equirect_swapchain(Eye(e));
        ASSERT_NE(sc, nullptr);
        EXPECT_EQ(sc->width(), 1024);
        EXPECT_EQ(sc->height(), 512);
        // Every image held the whole atlas once; after that, the changes only.
        EXPECT_LT(double(s.atlas_texels_copied), double(2 * sc->image_count() * atlas) + double(s.frames_submitted * atlas) * 0.6)
            << s.atlas_texels_copied;
    }
    // The last frames copied only the splices' footprints, not the whole atlas: after the
    // last frame spliced, one more frame per image brings every image up to date.
    const Image atlas_left = r.read_atlas(Eye::Left);
    const xr::Swapchain* sc = xd->equirect_swapchain(Eye::Left);
    const Image held = shown_image(*sc);
    EXPECT_TRUE(same_picture(held, atlas_left, "equirect_left", 0, 0.0));
    // The status panel went out as a quad layer: its image holds the last panel.
    const xr::Swapchain* quad = xd->quad_swapchain();
    ASSERT_NE(quad, nullptr) << "no quad layer for the status panel";
    ASSERT_FALSE(panel_at_last_render.pixels.empty());
    EXPECT_EQ(quad->width(), panel_at_last_render.width);
    EXPECT_EQ(quad->height(), panel_at_last_render.height);
    const Image quad_held = shown_image(*quad);
    EXPECT_TRUE(same_picture(quad_held, panel_at_last_render, "equirect_status_quad", 0, 0.0));
}

// Bad values never reach the runtime: a negative radius (Monado would take it) and a NaN
// pose are left out of the frame by panoview, the frame still goes out, and the
// validation layer sees nothing wrong.
TEST_F(OpenXr, BadLayerValuesNeverReachTheRuntime) {
    xr::Session session(context(), options());
    auto img = session.make_swapchain(64, 32);
    wait_until_running(session);
    ASSERT_TRUE(session.running());
    std::uint64_t rendered = 0;
    for (int k = 0; k < 3; ++k) {
        const xr::FrameTiming t = session.begin_frame();
        rendered += t.should_render ? 1 : 0;
        img->acquire();
        img->release();
        xr::FrameLayers layers;
        xr::FrameLayers::Equirect eq;
        eq.image = {img.get(), img.get()};
        eq.geometry.radius_m = k == 0 ? -3.0 : 3.0;
        if (k == 1) eq.geometry.pose.orientation = Eigen::Quaterniond(NAN, 0, 0, 0);
        if (k == 2) eq.geometry.pose.position_m.y() = NAN;
        layers.equirect = eq;
        xr::FrameLayers::Projection p;
        p.image = img.get();
        p.eye_width_px = 32;
        p.eye_height_px = 32;
        p.fov = {xr::Fov{-0.5, 0.5, 0.5, -0.5}, xr::Fov{-0.5, 0.5, NAN, -0.5}};
        layers.projection = p;
        session.end_frame(t, layers);
    }
    // Both layers of every frame the runtime wanted drawn (the projection's right field is NaN).
    EXPECT_EQ(session.layers_refused(), 2 * rendered);
    EXPECT_EQ(session.validation_errors(), 0u);
    session.request_exit();
    for (int i = 0; i < 200 && !session.done(); ++i) {
        session.poll_events();
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_TRUE(session.done()) << "the runtime did not end the session";
}

// Without a runtime the error says so and how to point at one (no Monado needed: the
// loader is told to look where there is none).
class OpenXrWithoutRuntime : public GlTest {};
TEST_F(OpenXrWithoutRuntime, AMissingRuntimeIsNamed) {
    const auto manifest = test::test_output_dir("openxr") / "no_such_runtime.json";
    setenv("XR_RUNTIME_JSON", manifest.c_str(), 1);
    EXPECT_TRUE(test::fails_with([&] { xr::Session s(context(), {}); }, "no OpenXR runtime"));
    EXPECT_TRUE(test::fails_with([&] { xr::Session s(context(), {}); }, "XR_RUNTIME_JSON"));
}

// Recentring makes a new reference space turned to the head's heading: at the same
// display time, the head then looks straight ahead (yaw 0), its pitch and roll kept.
// And a session without equirect2 falls back to projection layers.
TEST_F(OpenXr, RecentringTurnsTheAppSpaceToTheHeadsHeading) {
    xr::SessionOptions o = options();
    o.want_equirect = false;
    xr::Session session(context(), o);
    EXPECT_FALSE(session.equirect());
    EXPECT_EQ(xr::usable_layers(session, xr::LayerMode::Equirect), xr::LayerMode::Projection);
    wait_until_running(session);
    ASSERT_TRUE(session.running());
    xr::FrameTiming t = session.begin_frame();
    session.end_frame(t, {});
    t = session.begin_frame();
    const auto before = session.locate_head(t);
    ASSERT_TRUE(before);
    session.recentre(t);
    const auto after = session.locate_head(t);
    ASSERT_TRUE(after);
    const YprDeg b = xr::ypr_from_xr(before->orientation), a = xr::ypr_from_xr(after->orientation);
    // (The simulated HMD barely turns: its heading is a fraction of a degree; the maths
    // is tested at large angles in test_xr_views.)
    EXPECT_NEAR(a.yaw, 0, 0.01) << "before: yaw " << b.yaw;
    EXPECT_NEAR(a.pitch, b.pitch, 0.05);
    EXPECT_NEAR(a.roll, b.roll, 0.05);
    EXPECT_LT(after->position_m.norm(), 1e-3);  // the head is the new origin
    session.end_frame(t, {});
    EXPECT_EQ(session.validation_errors(), 0u);
}

// The desktop binding: a window's GLX objects go to the runtime through
// XrGraphicsBindingOpenGLXlibKHR. The Monado built here has no GLX support, so it must
// refuse the session, and the error must name the call; the window's objects are checked
// on the way. (Run under Xvfb; a runtime with GLX, such as SteamVR, takes the session.)
TEST(OpenXrDesktop, TheWindowBindingIsHandedOverAndARefusalNamed) {
    if (!std::getenv("DISPLAY") || !std::getenv("XR_RUNTIME_JSON")) GTEST_SKIP() << "needs an X display and a runtime";
    gl::Window::Options wo;
    wo.width = 320;
    wo.height = 180;
    wo.vsync = false;
    gl::Window window(wo);
    const gl::Window::NativeGlx n = window.native_glx();
    EXPECT_NE(n.x_display, nullptr);
    EXPECT_NE(n.glx_context, nullptr);
    EXPECT_NE(n.glx_fbconfig, nullptr);
    EXPECT_NE(n.glx_drawable, 0u);
    EXPECT_NE(n.visual_id, 0u);
    const std::string e = test::error_message([&] { xr::Session s(window, {}); });
    EXPECT_NE(e.find("xr: xrCreateSession: XR_ERROR_"), std::string::npos) << e;
}

// The desktop binding end to end, against a Monado built with GLX (scripts/peers.sh builds
// that variant too): the session on a window's GLX context reaches FOCUSED, frames go out
// with projection layers, and the picture in the swapchain is the renderer's output.
TEST(OpenXrDesktop, AWindowSessionSubmitsProjectionFrames) {
    if (!std::getenv("DISPLAY") || !std::getenv("XR_RUNTIME_JSON")) GTEST_SKIP() << "needs an X display and a runtime";
    gl::Window::Options wo;
    wo.width = 320;
    wo.height = 180;
    wo.vsync = false;
    gl::Window window(wo);
    xr::Session session(window, {});
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::PanoramaRenderer r(GlTest::config(1024, 512), cams, xr::provisional_profile(session));
    op::XrHeadPose pose(session);
    op::CompositorConfig ccfg;
    op::Compositor comp(r, nullptr, pose, ccfg);
    op::DisplayLoopConfig dcfg;
    dcfg.status = false;
    dcfg.window_mirrors = true;
    op::DisplayLoop display(r, comp, nullptr, &window, nullptr, dcfg);
    op::XrDisplayConfig xcfg;
    xcfg.until_frames = 8;
    xcfg.until_spliced = 2;
    xcfg.duration_ns = 60'000'000'000;  // a deadline only
    bool pushed = false;
    Image shown, output;
    std::unique_ptr<op::XrDisplay> xd;
    xcfg.on_submitted = [&](const op::XrFrameInfo& info) {
        if (!pushed) {
            const auto& K = cams[0].intrinsics;
            for (int e = 0; e < 2; ++e)
                comp.push(GlTest::frame(Eye(e), monotonic_now_ns(), {}, test::smooth_texture(K.width, K.height, 3 + e)));
            pushed = true;
        }
        if (!info.rendered) return;
        const xr::Swapchain* sc = xd->projection_swapchain();
        shown = shown_image(*sc);
        output = flipped(renderer::GlAccess::output(r).read_rgba8());
    };
    xd = std::make_unique<op::XrDisplay>(r, comp, display, pose, session, xcfg);
    const op::XrSummary s = xd->run({});
    expect_clean_run(s, 8);
    ASSERT_FALSE(shown.pixels.empty());
    EXPECT_TRUE(same_picture(shown, output, "glx_projection", 0, 0.0));
}
