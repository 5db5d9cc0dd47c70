#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "panoview/renderer/cpu/direct_lens_grid.hpp"
#include "panoview/core/error.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "test_frames.hpp"
#include "expect_error.hpp"

using namespace panoview;
using namespace panoview::renderer;

namespace {
HmdProfile profile(const std::string& name) {
    return io::load_hmd_profile(std::string(PANOVIEW_TEST_ASSET_DIR) + "/hmd/" + name + ".json");
}

const AtlasSize kAtlas{4096, 2048};
constexpr double kBoundPx = 0.25, kBoundTexels = 0.25;

struct Eyed {
    HmdProfile hmd;
    Eye eye;
    CameraModel cam;
    PlacedCamera pc;
    Mat3 R;
    DirectLensGrid g;
};

Eyed make(const std::string& hmd_name, Eye eye) {
    Eyed d{profile(hmd_name), eye, test::icub_camera(int(eye), true), {}, Mat3::Identity(), {}};
    d.pc = place_camera(d.cam, YprDeg{});
    d.R = rotation_from_ypr(d.hmd.eye_calibration[int(eye)]);
    d.g = make_direct_lens_grid(d.hmd, eye, 24, d.R, d.pc, 2.0, kAtlas, kBoundPx, kBoundTexels);
    return d;
}

// The cell's two triangles (c00, c10, c11) and (c00, c11, c01), as the pass draws them.
Vec2 interpolate(const DirectLensGrid& g, std::uint32_t k00, const Vec2& p, int ch) {
    auto uv = [&](std::size_t k) {
        const LensGridVertex& v = g.vertices[k];
        const float* q = ch == 0 ? v.uv_r : ch == 1 ? v.uv_g : v.uv_b;
        return Vec2(q[0], q[1]);
    };
    const LensGridVertex& v00 = g.vertices[k00];
    const LensGridVertex& v11 = g.vertices[k00 + std::size_t(g.stride()) + 1];
    const double s = (p.x() - v00.panel_px[0]) / (v11.panel_px[0] - v00.panel_px[0]);
    const double t = (p.y() - v00.panel_px[1]) / (v11.panel_px[1] - v00.panel_px[1]);
    const Vec2 a = uv(k00), b = uv(k00 + 1), c = uv(k00 + std::size_t(g.stride())), d = uv(k00 + std::size_t(g.stride()) + 1);
    if (s >= t) return a + s * (b - a) + t * (d - b);
    return a + t * (c - a) + s * (d - c);
}

bool inside_image(const CameraIntrinsics& K, const std::optional<Vec2>& px, double margin = 0.0) {
    return px && image_edge_distance(K, *px) > margin;
}

template <typename F>
void each_pixel(const DirectLensGrid& g, std::uint32_t k00, F f) {
    const LensGridVertex& v00 = g.vertices[k00];
    const LensGridVertex& v11 = g.vertices[k00 + std::size_t(g.stride()) + 1];
    for (int y = int(v00.panel_px[1]); y < int(v11.panel_px[1]); ++y)
        for (int x = int(v00.panel_px[0]); x < int(v11.panel_px[0]); ++x) f(Vec2(x + 0.5, y + 0.5));
}
}  // namespace

// Every pixel of an inside cell shows, per channel, its own camera pixel within the bound
// (recomputed here from the lens and camera models, pixel by pixel), every pixel of an
// outside cell sees nothing of the image, and border cells decide each pixel as its own
// rays would: the grid draws what per-pixel rays would.
class DirectLensGridPerHmd : public ::testing::TestWithParam<const char*> {};

TEST_P(DirectLensGridPerHmd, EveryPixelOfAClassifiedCellIsWhatPerPixelRaysWouldShow) {
    for (Eye eye : {Eye::Left, Eye::Right}) {
        const Eyed d = make(GetParam(), eye);
        const DirectLensGrid& g = d.g;
        const CameraIntrinsics& K = d.cam.intrinsics;
        const int channels = d.hmd.has_aberration() ? 3 : 1;
        ASSERT_EQ(g.inside.size() + g.outside.size() + g.border.size() + g.exact.size(), std::size_t(g.cols * g.rows));
        ASSERT_EQ(g.outside.size(), g.outside_interpolates.size());
        ASSERT_EQ(g.inside.size(), g.inside_clearance_px.size());
        ASSERT_EQ(g.outside.size(), g.outside_clearance_px.size());
        double worst = 0;
        for (std::size_t n = 0; n < g.inside.size(); ++n)
            each_pixel(g, g.inside[n], [&](const Vec2& p) {
                for (int c = 0; c < channels; ++c) {
                    const int ch = channels == 1 ? 1 : c;
                    const auto exact = direct_camera_pixel(d.hmd, eye, p, ch, d.R, d.pc, 2.0);
                    // Fully covered: beyond the antialiased border.
                    ASSERT_TRUE(inside_image(K, exact, kDirectEdgeRampPx)) << "pixel " << p.transpose() << " channel " << ch;
                    const Vec2 uv = interpolate(g, g.inside[n], p, ch);
                    const Vec2 px(uv.x() * K.width - 0.5, uv.y() * K.height - 0.5);
                    worst = std::max(worst, (px - *exact).norm());
                }
                const auto green = direct_camera_pixel(d.hmd, eye, p, 1, d.R, d.pc, 2.0);
                const double edge = image_edge_distance(K, *green);
                EXPECT_GE(edge, g.inside_clearance_px[n] - 1e-4);
            });
        // Border cells: every pixel's camera pixels interpolate within the bound, so each
        // pixel's own test against the image border decides as the exact pixel would
        // wherever that lies further from the border than the bound.
        for (std::uint32_t k : g.border)
            each_pixel(g, k, [&](const Vec2& p) {
                for (int c = 0; c < channels; ++c) {
                    const int ch = channels == 1 ? 1 : c;
                    const auto exact = direct_camera_pixel(d.hmd, eye, p, ch, d.R, d.pc, 2.0);
                    ASSERT_TRUE(exact) << "pixel " << p.transpose() << " channel " << ch;
                    const Vec2 uv = interpolate(g, k, p, ch);
                    const Vec2 px(uv.x() * K.width - 0.5, uv.y() * K.height - 0.5);
                    worst = std::max(worst, (px - *exact).norm());
                    const double edge = image_edge_distance(K, *exact);
                    if (std::abs(edge) > kBoundPx + 1e-3) {
                        EXPECT_EQ(inside_image(K, px), edge > 0) << "pixel " << p.transpose() << " channel " << ch;
                    }
                }
            });
        EXPECT_LE(worst, kBoundPx);
        EXPECT_NEAR(worst, g.max_error_px, 1e-3);
        for (std::uint32_t k : g.outside)
            each_pixel(g, k, [&](const Vec2& p) {
                for (int ch = 0; ch < 3; ++ch)
                    ASSERT_FALSE(inside_image(K, direct_camera_pixel(d.hmd, eye, p, ch, d.R, d.pc, 2.0)))
                        << "pixel " << p.transpose() << " channel " << ch;
            });
        // The camera's 60 degrees fill the middle of the DK2's view; its border is a band of
        // cells a few wide.
        const double cells = g.cols * g.rows;
        EXPECT_GT(g.inside.size() / cells, 0.25) << GetParam();
        EXPECT_GT(g.outside.size() / cells, 0.35) << GetParam();
        EXPECT_GT(g.border.size() / cells, 0.03) << GetParam();
        // Per pixel only where both lenses bend hardest (near the image's corners, 0.25 to
        // 0.5 px of interpolation error at 24 px cells).
        EXPECT_LT(g.exact.size() / cells, 0.06) << GetParam();
        EXPECT_LE(g.max_error_texels, kBoundTexels);
    }
}

INSTANTIATE_TEST_SUITE_P(Hmds, DirectLensGridPerHmd, ::testing::Values("dk2", "undistorted"));

// A known direction: the camera's optical axis. The inverse lens model says which panel
// point's green ray it is; the grid, interpolated there, must give the principal point.
TEST(DirectLensGrid, TheCameraAxisLandsOnThePrincipalPoint) {
    for (Eye eye : {Eye::Left, Eye::Right}) {
        const Eyed d = make("dk2", eye);
        const Vec3 axis_view = d.R.transpose() * d.pc.R_world_cam * Vec3(0, 0, 1);
        const Vec2 tangent(-axis_view.y() / axis_view.x(), axis_view.z() / axis_view.x());
        const auto panel = lens_panel_from_tangent(d.hmd, eye, tangent, 1);
        ASSERT_TRUE(panel);
        const int i = int(panel->x()) / d.g.cell_px, j = int(panel->y()) / d.g.cell_px;
        const std::uint32_t k00 = std::uint32_t(j * d.g.stride() + i);
        ASSERT_TRUE(std::count(d.g.inside.begin(), d.g.inside.end(), k00)) << "the axis's cell is not inside";
        const Vec2 uv = interpolate(d.g, k00, *panel, 1);
        const CameraIntrinsics& K = d.cam.intrinsics;
        EXPECT_NEAR(uv.x() * K.width - 0.5, K.cx, kBoundPx);
        EXPECT_NEAR(uv.y() * K.height - 0.5, K.cy, kBoundPx);
        // Beside it, the cell corner's green camera pixel (the outline's input) and the
        // atlas coordinates of its view ray (the unseen grid's).
        const Vec2 c00(d.g.vertices[k00].panel_px[0], d.g.vertices[k00].panel_px[1]);
        const auto corner = direct_camera_pixel(d.hmd, eye, c00, 1, d.R, d.pc, 2.0);
        ASSERT_TRUE(corner);
        EXPECT_NEAR(d.g.camera[4 * k00], corner->x(), 1e-3);
        EXPECT_NEAR(d.g.camera[4 * k00 + 1], corner->y(), 1e-3);
        const Vec2 view = atlas_pixel_from_direction({1, 1}, d.R * eye_ray_from_tangent(lens_tangent(d.hmd, eye, c00, 1)));
        EXPECT_NEAR(d.g.camera[4 * k00 + 2], view.x(), 1e-6);
        EXPECT_NEAR(d.g.camera[4 * k00 + 3], view.y(), 1e-6);
    }
}

TEST(DirectLensGrid, BadArgumentsAreNamed) {
    const HmdProfile hmd = profile("dk2");
    const CameraModel cam = test::icub_camera(0, true);
    const PlacedCamera pc = place_camera(cam, YprDeg{});
    EXPECT_TRUE(test::fails_with(
        [&] { make_direct_lens_grid(hmd, Eye::Left, 3, Mat3::Identity(), pc, 2.0, kAtlas, kBoundPx, kBoundTexels); },
        "cell size"));
    EXPECT_TRUE(test::fails_with(
        [&] { make_direct_lens_grid(hmd, Eye::Left, 24, Mat3::Identity(), PlacedCamera{}, 2.0, kAtlas, kBoundPx, kBoundTexels); },
        "no camera"));
}
