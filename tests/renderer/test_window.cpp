// A real window (GLFW, under Xvfb in the suite): what it presents is the headless render
// of the same state, pixel for pixel.
#include <gtest/gtest.h>

#include <memory>

#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/gl/window.hpp"
#include "panoview/renderer/gl_interop.hpp"
#include "panoview/renderer/panorama_renderer.hpp"
#include "test_frames.hpp"

using namespace panoview;

namespace {

// A 1280x480 window: the panel of a pinhole HMD whose eyes are the iCub camera's.
gl::Window::Options panel_window() {
    gl::Window::Options o;
    o.width = 1280;
    o.height = 480;
    o.vsync = false;
    return o;
}

// A renderer for that HMD with one frame spliced (created after the window: its context).
std::unique_ptr<renderer::PanoramaRenderer> spliced_renderer() {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::RendererConfig cfg;
    cfg.atlas = {2048, 1024};
    cfg.shader_dir = PANOVIEW_TEST_SHADER_DIR;
    const auto& K = cams[0].intrinsics;
    auto r = std::make_unique<renderer::PanoramaRenderer>(cfg, cams, HmdProfile::pinhole(640, 480, K.fx, K.cx, K.cy));
    StampedFrame f;
    f.stamp = {Eye::Left, 0, 1, {10, 0, 0}};
    f.image = std::make_shared<Image>(test::smooth_texture(640, 480, 3));
    r->splice(f);
    return r;
}

}  // namespace

TEST(Window, PresentsTheHeadlessRenderExactly) {
    gl::Window w(panel_window());
    EXPECT_NE(w.info().version.find("4."), std::string::npos);
    const auto rp = spliced_renderer();
    renderer::PanoramaRenderer& r = *rp;
    r.render({{12, 2, 0}});
    ASSERT_EQ(w.width(), 1280);
    ASSERT_EQ(w.height(), 480);
    w.draw(renderer::GlAccess::output(r));
    const Image shown = w.read_back_buffer();
    w.swap();
    const auto d = test::compare_rgb(shown, r.read_output());
    EXPECT_EQ(d.max_abs, 0);
    EXPECT_TRUE(w.poll_events().empty());
    EXPECT_FALSE(w.should_close());
}

// The compositor's present without a copy: render() straight into a window of the panel's
// size gives the picture it gives its own output, and the read-backs (stalling and
// asynchronous) then read that window's back buffer.
TEST(Window, RenderingIntoTheWindowIsTheHeadlessRender) {
    gl::Window w(panel_window());
    const auto rp = spliced_renderer();
    renderer::PanoramaRenderer& r = *rp;
    const renderer::ViewParams v{{12, 2, 0}};
    r.render(v);
    const Image headless = r.read_output();
    r.render({{40, -10, 0}});  // the output now holds another picture, which the window must not show
    const Image other = r.read_output();
    ASSERT_GT(test::compare_rgb(other, headless).mean, 1.0);

    r.set_render_target(renderer::RenderTarget::DefaultFramebuffer);
    ASSERT_EQ(r.render_target(), renderer::RenderTarget::DefaultFramebuffer);
    r.render(v);
    // The window's colour buffer is BGRA, the output RGBA: llvmpipe's store for each rounds
    // a few exact halves differently (measured: 1 of 255 at 0.02 % of the values).
    auto same = [&](const Image& shown) {
        const auto d = test::compare_rgb(shown, headless);
        EXPECT_LE(d.max_abs, 1);
        EXPECT_LT(d.mean, 1e-3);
    };
    same(w.read_back_buffer());
    same(r.read_output());
    ASSERT_TRUE(r.start_output_readback(7));
    const auto copies = r.drain_output_readbacks();
    ASSERT_EQ(copies.size(), 1u);
    EXPECT_EQ(copies[0].tag, 7u);
    same(copies[0].image);
    w.swap();
    // The texture output was not drawn over.
    r.set_render_target(renderer::RenderTarget::Output);
    EXPECT_EQ(test::compare_rgb(r.read_output(), other).max_abs, 0);
}

TEST(Window, MissingMonitorIsAClearError) {
    gl::Window::Options o;
    o.monitor = 99;
    EXPECT_THROW(gl::Window w(o), Error);
}
