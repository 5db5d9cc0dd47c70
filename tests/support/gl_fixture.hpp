#pragma once
// One headless GL context per test binary, shared by every GL test suite.
#include <gtest/gtest.h>

#include <memory>

#include "panoview/gl/gl.hpp"
#include "panoview/renderer/panorama_renderer.hpp"
#include "test_frames.hpp"

namespace panoview::test {

class GlTest : public ::testing::Test {
public:
    static void SetUpTestSuite() { context(); }

    static gl::HeadlessContext& context() {
        // Deliberately never destroyed: tearing EGL down during static destruction races
        // the driver's own atexit handlers; the process exit reclaims it.
        static gl::HeadlessContext* ctx = new gl::HeadlessContext();
        return *ctx;
    }

    static renderer::RendererConfig config(int atlas_w = 4096, int atlas_h = 2048, double radius = 3.0) {
        renderer::RendererConfig c;
        c.atlas = {atlas_w, atlas_h};
        c.sphere_radius_m = radius;
        c.shader_dir = PANOVIEW_TEST_SHADER_DIR;
        c.warm_up_programs = false;  // ~0.15 s per renderer; tested on its own (test_stereo)
        // The suite tests the lens grid on any GL (Auto would choose per pixel on a GPU);
        // what Auto chooses is tested on its own (test_stereo).
        c.stereo_path = renderer::StereoPath::LensGrid;
        return c;
    }

    /// A distortion-free HMD whose eyes are the camera's own pinhole.
    static HmdProfile pinhole_of(const CameraIntrinsics& K) {
        return HmdProfile::pinhole(K.width, K.height, K.fx, K.cx, K.cy);
    }

    static StampedFrame frame(Eye eye, TimeNs t, YprDeg head, Image img, std::uint64_t seq = 0) {
        StampedFrame f;
        f.stamp = {eye, seq, t, head};
        f.image = std::make_shared<Image>(std::move(img));
        return f;
    }

    /// One eye's half of a side-by-side panel image.
    static Image eye_half(const Image& panel, Eye eye) {
        const int w = panel.width / 2;
        Image out(w, panel.height, panel.format);
        const int bpp = bytes_per_pixel(panel.format);
        for (int y = 0; y < panel.height; ++y)
            std::copy_n(panel.row(y) + (eye == Eye::Left ? 0 : w * bpp), w * bpp, out.row(y));
        return out;
    }

    /// Mask selecting pixels at least `border` pixels inside a w x h image.
    static Image interior_mask(int w, int h, int border) {
        Image m(w, h, PixelFormat::Rgba8);
        for (int y = border; y < h - border; ++y)
            for (int x = border; x < w - border; ++x) m.row(y)[4 * x] = 255;
        return m;
    }
};

}  // namespace panoview::test
