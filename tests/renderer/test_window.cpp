// A real window (GLFW, under Xvfb in the suite): what it presents is the headless render
// of the same state, pixel for pixel.
#include <gtest/gtest.h>

#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/gl/window.hpp"
#include "panoview/renderer/panorama_renderer.hpp"
#include "test_frames.hpp"

using namespace panoview;

TEST(Window, PresentsTheHeadlessRenderExactly) {
    gl::Window::Options o;
    o.width = 1280;
    o.height = 480;
    o.vsync = false;
    gl::Window w(o);
    EXPECT_NE(w.info().version.find("4."), std::string::npos);
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    renderer::RendererConfig cfg;
    cfg.atlas = {2048, 1024};
    cfg.shader_dir = PANOVIEW_TEST_SHADER_DIR;
    const auto& K = cams[0].intrinsics;
    renderer::PanoramaRenderer r(cfg, cams, HmdProfile::pinhole(640, 480, K.fx, K.cx, K.cy));
    StampedFrame f;
    f.stamp = {Eye::Left, 0, 1, {10, 0, 0}};
    f.image = std::make_shared<Image>(test::smooth_texture(640, 480, 3));
    r.splice(f);
    r.render({{12, 2, 0}});
    ASSERT_EQ(w.width(), 1280);
    ASSERT_EQ(w.height(), 480);
    w.draw(r.output());
    const Image shown = w.read_back_buffer();
    w.swap();
    const auto d = test::compare_rgb(shown, r.read_output());
    EXPECT_EQ(d.max_abs, 0);
    EXPECT_TRUE(w.poll_events().empty());
    EXPECT_FALSE(w.should_close());
}

TEST(Window, MissingMonitorIsAClearError) {
    gl::Window::Options o;
    o.monitor = 99;
    EXPECT_THROW(gl::Window w(o), Error);
}
