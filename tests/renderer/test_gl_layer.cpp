#include <gtest/gtest.h>

#include <algorithm>

#include "gl_fixture.hpp"
#include "panoview/core/error.hpp"
#include "expect_error.hpp"

using namespace panoview;

class GlLayer : public test::GlTest {};

TEST_F(GlLayer, ContextIsOpenGl45CoreWithCompute) {
    const gl::ContextInfo i = gl::query_context_info();
    EXPECT_NE(i.version.find("4."), std::string::npos) << i.version;
    EXPECT_FALSE(i.renderer.empty());
    EXPECT_GE(i.max_compute_work_group_invocations, 128);
    RecordProperty("gl_renderer", i.renderer);
}

TEST(GlRendererName, CpuRasterisersAreToldFromGpus) {
    for (const char* cpu : {"llvmpipe (LLVM 15.0.6, 256 bits)", "softpipe", "SWR (LLVM 12.0.0, 256 bits)",
                            "Software Rasterizer", "SwiftShader Device (Subzero)", "LLVMPIPE"})
        EXPECT_TRUE(gl::is_software_renderer(cpu)) << cpu;
    // GPU drivers built on LLVM name it too, but not llvmpipe.
    for (const char* gpu : {"NVIDIA H100 80GB HBM3/PCIe/SSE2", "AMD Radeon RX 7900 XTX (radeonsi, navi31, LLVM 15.0.6, DRM 3.54)",
                            "Mesa Intel(R) UHD Graphics 630 (CFL GT2)", "Apple M2 Max", ""})
        EXPECT_FALSE(gl::is_software_renderer(gpu)) << gpu;
}

TEST_F(GlLayer, ContextInfoSaysWhetherItRunsOnTheCpu) {
    const gl::ContextInfo& i = context().info();
    EXPECT_EQ(i.software, gl::is_software_renderer(i.renderer));
    EXPECT_EQ(i.summary().find("software rasteriser") != std::string::npos, i.software);
}

TEST_F(GlLayer, HeadlessPlatformIsNamedAndChosen) {
    const std::string& p = context().platform();
    EXPECT_TRUE(p == "surfaceless" || p.rfind("device ", 0) == 0) << p;
    // A hardware EGL device is preferred; llvmpipe comes through the surfaceless platform.
    if (context().info().renderer.find("llvmpipe") != std::string::npos) {
        EXPECT_EQ(p, "surfaceless");
    }
    RecordProperty("egl_platform", p);
    // A platform that does not exist is refused by name, before any EGL state changes.
    gl::HeadlessContext::Options o;
    o.platform = "wayland";
    EXPECT_TRUE(test::fails_with([&] { gl::HeadlessContext c(o); }, "'wayland'"));
}

TEST_F(GlLayer, TextureRoundTrip) {
    Image img(7, 5, PixelFormat::Rgba8);
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = std::uint8_t(i * 13);
    gl::Texture2D t(7, 5, gl::TexFormat::Rgba8);
    t.upload(img);
    EXPECT_EQ(t.read_rgba8().pixels, img.pixels);
}

TEST_F(GlLayer, BgrUploadLandsAsRgb) {
    Image img(2, 1, PixelFormat::Bgr8);
    img.pixels = {10, 20, 30, 40, 50, 60};
    gl::Texture2D t(2, 1, gl::TexFormat::Rgba8);
    t.upload(img);
    const Image back = t.read_rgba8();
    EXPECT_EQ(back.pixels, (std::vector<std::uint8_t>{30, 20, 10, 255, 60, 50, 40, 255}));
}

TEST_F(GlLayer, PersistentPixelBufferUpload) {
    Image img(4, 4, PixelFormat::Rgba8);
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = std::uint8_t(255 - i);
    gl::Buffer pbo(img.pixels.size(), gl::Buffer::Usage::PersistentWrite);
    ASSERT_NE(pbo.mapped(), nullptr);
    std::copy(img.pixels.begin(), img.pixels.end(), pbo.mapped());
    gl::Texture2D t(4, 4, gl::TexFormat::Rgba8);
    t.upload_from(pbo, 0, PixelFormat::Rgba8, 4, 4);
    gl::Fence f;
    f.insert();
    EXPECT_TRUE(f.wait(1'000'000'000));
    EXPECT_EQ(t.read_rgba8().pixels, img.pixels);
}

TEST_F(GlLayer, BufferCopyStaysOnTheGlSide) {
    std::vector<std::uint8_t> data(1000);
    for (size_t i = 0; i < data.size(); ++i) data[i] = std::uint8_t(i * 7);
    const gl::Buffer src(data.size(), gl::Buffer::Usage::Static, data.data());
    gl::Buffer dst(data.size() + 24, gl::Buffer::Usage::PersistentRead);
    dst.copy_from(src, data.size());
    gl::finish();
    EXPECT_TRUE(std::equal(data.begin(), data.end(), dst.mapped()));
    EXPECT_TRUE(test::fails_with([&] { dst.copy_from(src, data.size() + 1); }, "Buffer::copy_from"));
}

TEST_F(GlLayer, ErrorsNameTheCall) {
    EXPECT_THROW(gl::Texture2D(0, 10, gl::TexFormat::Rgba8), Error);
    try {
        gl::Texture2D(1 << 20, 4, gl::TexFormat::Rgba8);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("GL_MAX_TEXTURE_SIZE"), std::string::npos);
    }
    gl::Texture2D t(4, 4, gl::TexFormat::Rgba8);
    EXPECT_THROW(t.upload(Image(3, 3, PixelFormat::Rgba8)), Error);
}
