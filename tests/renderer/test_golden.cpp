// Golden images: deterministic headless renders of the built-in demo, compared with
// golden_images/*.png. A regression net, not proof (the analytic tests are the proof).
// Regenerate after reviewing a deliberate change: scripts/update-goldens.sh
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>

#include "gl_fixture.hpp"
#include "image_compare.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/frame_index.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "panoview/io/image_io.hpp"

using namespace panoview;
using test::GlTest;
namespace fs = std::filesystem;

namespace {

const fs::path kAssets = PANOVIEW_TEST_ASSET_DIR;

// The demo's frames spliced into a fresh renderer; `tweak` changes the test config first.
std::unique_ptr<renderer::PanoramaRenderer> demo_renderer(const std::string& hmd, AtlasSize atlas,
                                                         const std::function<void(renderer::RendererConfig&)>& tweak = {}) {
    const std::array<CameraModel, 2> cams{io::load_camera_yaml(kAssets / "demo/left.yaml"),
                                          io::load_camera_yaml(kAssets / "demo/right.yaml")};
    auto cfg = GlTest::config(atlas.width, atlas.height);
    if (tweak) tweak(cfg);
    auto r = std::make_unique<renderer::PanoramaRenderer>(cfg, cams, io::load_hmd_profile(kAssets / "hmd" / (hmd + ".json")));
    for (const auto& rec : io::read_frame_index(kAssets / "demo/index.csv")) {
        StampedFrame f;
        f.stamp = rec.stamp;
        f.image = std::make_shared<Image>(io::read_image(rec.image));
        r->splice(f);
    }
    return r;
}

// Every pixel its own ray (no lens grid): the reference the interpolation is held to.
void per_pixel(renderer::RendererConfig& c) { c.stereo_path = renderer::StereoPath::PerPixel; }

// One view (hmd, overlays) through two renderers; the difference of their pictures.
test::ImageDiff render_both(renderer::PanoramaRenderer& a, renderer::PanoramaRenderer& b, const YprDeg& hmd,
                            std::uint32_t overlays) {
    renderer::ViewParams v;
    v.hmd = hmd;
    v.overlays = overlays;
    v.display_time_ns = 1'500'000'000;
    a.render(v);
    b.render(v);
    return test::compare_rgb(a.read_output(), b.read_output());
}

// A cheaper path must leave the picture as it was, to the bit: each view (HMD pose,
// overlays) through both renderers; `check` adds the view's own expectations and report.
using View = std::pair<YprDeg, std::uint32_t>;
void expect_same_pictures(renderer::PanoramaRenderer& cheap, renderer::PanoramaRenderer& reference,
                          std::initializer_list<View> views, const std::function<void(const YprDeg&, int)>& check) {
    for (const auto& [hmd, overlays] : views) {
        const test::ImageDiff d = render_both(cheap, reference, hmd, overlays);
        EXPECT_EQ(d.max_abs, 0) << hmd.yaw << " " << hmd.pitch << " " << hmd.roll << ", overlays " << overlays;
        check(hmd, d.max_abs);
    }
}

// llvmpipe is deterministic on one machine; the margin absorbs LLVM/Mesa rounding
// differences between builds, and is far below any geometric error (a 1 px shift of the
// demo's edges costs > 10 dB).
const test::Tolerance kTol{48, 0.6, 38.0};

}  // namespace

class Golden : public GlTest {};

TEST_F(Golden, DemoDk2Panoramic) {
    auto r = demo_renderer("dk2", {4096, 2048});
    renderer::ViewParams v;
    v.hmd = {10, 5, 0};
    v.overlays = renderer::kOverlayFootprint;
    r->render(v);
    EXPECT_TRUE(test::matches_golden(r->read_output(), "demo_dk2_panoramic", kTol));
}

// The per-pixel path of the panoramic stereo pass (every pixel its own ray: the reference
// the lens grid's interpolation is held to); the other panoramic goldens interpolate.
TEST_F(Golden, DemoDk2PanoramicPerPixel) {
    auto r = demo_renderer("dk2", {4096, 2048}, per_pixel);
    renderer::ViewParams v;
    v.hmd = {10, 5, 0};
    r->render(v);
    EXPECT_EQ(r->stats().grid_cells_interpolated, 0u);
    EXPECT_TRUE(test::matches_golden(r->read_output(), "demo_dk2_panoramic_per_pixel", kTol));
}

// Interpolating the lens grid's vertices against every pixel's own ray, on the demo
// scene: a level view, one across the atlas seam, one near the pole (most cells there
// interpolate directions), one with the age tint, one with the footprint outline. A
// lookup misplaced by at most 0.25 texel changes colours only at sharp edges, and only
// slightly.
TEST_F(Golden, InterpolatedLookupMatchesPerPixelRays) {
    auto fast = demo_renderer("dk2", {4096, 2048});
    auto exact = demo_renderer("dk2", {4096, 2048}, per_pixel);
    // Merged blocks interpolating linearly (as before quadratic blocks): the quadratic
    // ones must be at least as close to the per-pixel picture with fewer cells drawn.
    auto linear = demo_renderer("dk2", {4096, 2048}, [](renderer::RendererConfig& c) { c.lens_grid_quadratic = false; });
    for (const auto& [hmd, overlays] : {std::pair{YprDeg{10, 5, 0}, renderer::kOverlayNone},
                                        std::pair{YprDeg{-25, 12, 8}, renderer::kOverlayAgeTint},
                                        std::pair{YprDeg{5, -8, 0}, renderer::kOverlayFootprint},
                                        std::pair{YprDeg{150, 0, 0}, renderer::kOverlayNone},
                                        std::pair{YprDeg{0, 80, 0}, renderer::kOverlayNone}}) {
        const test::ImageDiff d = render_both(*fast, *exact, hmd, overlays);
        EXPECT_GT(fast->stats().grid_cells_interpolated, 0u);
        EXPECT_EQ(exact->stats().grid_cells_interpolated + exact->stats().grid_cells_direction, 0u);
        if (hmd.pitch > 60) {
            EXPECT_GT(fast->stats().grid_cells_direction, fast->stats().grid_cells_interpolated);
        }
        EXPECT_GE(d.psnr_db, 40.0) << hmd.yaw << " " << hmd.pitch;
        EXPECT_LT(d.mean, 0.3) << hmd.yaw << " " << hmd.pitch;
        const test::ImageDiff dl = render_both(*linear, *exact, hmd, overlays);
        EXPECT_GE(d.psnr_db, dl.psnr_db - 0.5) << hmd.yaw << " " << hmd.pitch;
        EXPECT_LE(fast->stats().grid_cells_drawn, linear->stats().grid_cells_drawn) << hmd.yaw << " " << hmd.pitch;
        const auto& st = fast->stats();
        std::printf("view (%g %g %g): max %d, mean %.3f, PSNR %.1f dB (linear blocks %.1f dB); of %u cells %u interpolate "
                    "coordinates, %u directions; %u drawn (linear blocks %u)\n",
                    hmd.yaw, hmd.pitch, hmd.roll, d.max_abs, d.mean, d.psnr_db, dl.psnr_db,
                    st.grid_cells_interpolated + st.grid_cells_direction + st.grid_cells_exact, st.grid_cells_interpolated,
                    st.grid_cells_direction, st.grid_cells_drawn, linear->stats().grid_cells_drawn);
    }
}

TEST_F(Golden, UnseenCellsSkipTheirLookupsWithoutChangingThePicture) {
    // Cells that look only at atlas no splice has reached draw the unseen grid without
    // their lookups: the picture must be the same to the bit, wherever the operator looks
    // past the robot's reach, with every overlay.
    auto skip = demo_renderer("dk2", {4096, 2048});
    auto full = demo_renderer("dk2", {4096, 2048}, [](renderer::RendererConfig& c) { c.skip_unseen_cells = false; });
    expect_same_pictures(*skip, *full,
                         {View{{10, 5, 0}, renderer::kOverlayFootprint},
                          View{{70, 20, 0}, renderer::kOverlayAgeTint | renderer::kOverlayFootprint},
                          View{{180, 0, 0}, renderer::kOverlayNone}, View{{-20, 75, 10}, renderer::kOverlayFootprint},
                          View{{30, -88, 0}, renderer::kOverlayAgeTint}},
                         [&](const YprDeg& hmd, int max_abs) {
                             EXPECT_EQ(full->stats().grid_cells_unseen, 0u);
                             std::printf("view (%g %g %g): %u of %u grid cells unseen, max difference %d\n", hmd.yaw,
                                         hmd.pitch, hmd.roll, skip->stats().grid_cells_unseen,
                                         skip->stats().grid_cells_interpolated + skip->stats().grid_cells_direction +
                                             skip->stats().grid_cells_exact,
                                         max_abs);
                             // Behind the robot and straight up or down nothing was ever seen.
                             if (std::abs(hmd.yaw) > 150 || std::abs(hmd.pitch) > 70) {
                                 EXPECT_GT(skip->stats().grid_cells_unseen, 1000u) << hmd.yaw << " " << hmd.pitch;
                             }
                         });
    // The second eye's grid on the worker thread or not: the same picture.
    auto one_thread = demo_renderer("dk2", {4096, 2048}, [](renderer::RendererConfig& c) { c.lens_grid_threads = 1; });
    EXPECT_EQ(render_both(*skip, *one_thread, {20, 10, 5}, renderer::kOverlayFootprint).max_abs, 0);
    EXPECT_EQ(skip->stats().grid_cells_drawn, one_thread->stats().grid_cells_drawn);
    // A cleared atlas: everything unseen; then one frame, and its cells are drawn again.
    skip->clear();
    renderer::ViewParams v;
    v.hmd = {0, 0, 0};
    skip->render(v);
    EXPECT_EQ(skip->stats().grid_cells_unseen, skip->stats().grid_cells_interpolated + skip->stats().grid_cells_direction);
}

TEST_F(Golden, CoveredCellsSkipTheBlendWithoutChangingThePicture) {
    // Interpolated cells whose lookups all read atlas the splices covered fully draw
    // without the unseen grid's blend: the same picture to the bit, with every overlay,
    // at the covered content's edge, across the seam and past the robot's reach.
    auto skip = demo_renderer("dk2", {4096, 2048});
    auto full = demo_renderer("dk2", {4096, 2048}, [](renderer::RendererConfig& c) { c.skip_covered_blend = false; });
    expect_same_pictures(*skip, *full,
                         {View{{10, 5, 0}, renderer::kOverlayNone},
                          View{{10, 5, 0}, renderer::kOverlayFootprint | renderer::kOverlayAgeTint},
                          View{{-40, 25, 10}, renderer::kOverlayFootprint}, View{{175, 0, 0}, renderer::kOverlayAgeTint},
                          View{{0, 60, 0}, renderer::kOverlayNone}},
                         [&](const YprDeg& hmd, int max_abs) {
                             EXPECT_EQ(full->stats().grid_cells_covered, 0u);
                             std::printf("view (%g %g %g): %u of %u drawn cells covered, max difference %d\n", hmd.yaw,
                                         hmd.pitch, hmd.roll, skip->stats().grid_cells_covered,
                                         skip->stats().grid_cells_drawn, max_abs);
                         });
    // Looking where the demo's frames reached, most cells are covered.
    renderer::ViewParams v;
    v.hmd = {10, 5, 0};
    skip->render(v);
    EXPECT_GT(skip->stats().grid_cells_covered * 2, skip->stats().grid_cells_drawn);
    // Cleared: nothing is covered any more.
    skip->clear();
    skip->render(v);
    EXPECT_EQ(skip->stats().grid_cells_covered, 0u);
}

TEST_F(Golden, OutlineOnlyWhereItCanBeKeepsThePicture) {
    // With the footprint outline, cells that cannot hold an outline pixel (all corners
    // well inside the newest frame or beyond one of its sides) draw the variant without
    // it: the picture must be the same to the bit, the frame's border in view or not.
    auto near = demo_renderer("dk2", {4096, 2048});
    auto every = demo_renderer("dk2", {4096, 2048}, [](renderer::RendererConfig& c) { c.outline_only_near_border = false; });
    const std::uint32_t both = renderer::kOverlayFootprint | renderer::kOverlayAgeTint;
    expect_same_pictures(*near, *every,
                         {View{{10, 5, 0}, both}, View{{-25, 12, 8}, both}, View{{40, -20, -10}, both},
                          View{{0, 60, 0}, both}, View{{170, 0, 0}, both}},
                         [&](const YprDeg& hmd, int max_abs) {
                             EXPECT_EQ(every->stats().grid_cells_outline, every->stats().grid_cells_drawn);
                             EXPECT_LE(near->stats().grid_cells_outline, every->stats().grid_cells_outline);
                             std::printf("view (%g %g %g): %u of %u drawn cells with the outline's variant (%u without "
                                         "this), max difference %d\n",
                                         hmd.yaw, hmd.pitch, hmd.roll, near->stats().grid_cells_outline,
                                         near->stats().grid_cells_drawn, every->stats().grid_cells_outline, max_abs);
                         });
    // Looking at the newest frame, most cells are well inside or outside it.
    renderer::ViewParams v;
    v.hmd = {10, 5, 0};
    v.overlays = renderer::kOverlayFootprint;
    near->render(v);
    EXPECT_LT(near->stats().grid_cells_outline * 2, near->stats().grid_cells_drawn);
    // No outline without the overlay.
    v.overlays = renderer::kOverlayNone;
    near->render(v);
    EXPECT_EQ(near->stats().grid_cells_outline, 0u);
}

TEST_F(Golden, DemoDk2Direct) {
    auto r = demo_renderer("dk2", {4096, 2048});
    renderer::ViewParams v;
    v.hmd = {-30, 10, 0};
    v.mode = renderer::ViewMode::Direct;
    r->render(v);
    EXPECT_TRUE(test::matches_golden(r->read_output(), "demo_dk2_direct", kTol));
}

// Direct mode's grid (renderer/cpu/direct_lens_grid.hpp) against every pixel's own rays: inside
// cells interpolate camera coordinates within 0.25 px, outside cells draw the unseen grid
// from interpolated view coordinates, the border band per pixel; with and without the
// outline (two widths), through the DK2 lens and without one, and before any frame.
TEST_F(Golden, DirectModeGridMatchesPerPixelRays) {
    auto direct_per_pixel = [](renderer::RendererConfig& c) { c.direct_lens_grid = false; };
    for (const char* hmd_name : {"dk2", "undistorted"}) {
        auto grid = demo_renderer(hmd_name, {4096, 2048});
        auto exact = demo_renderer(hmd_name, {4096, 2048}, direct_per_pixel);
        for (const auto& [overlays, outline_px] : {std::pair{renderer::kOverlayNone, 2.5}, std::pair{renderer::kOverlayFootprint, 2.5},
                                                   std::pair{renderer::kOverlayFootprint, 8.0}}) {
            renderer::ViewParams v;
            v.hmd = {-30, 10, 0};  // head-locked: the HMD's orientation does not matter
            v.mode = renderer::ViewMode::Direct;
            v.overlays = overlays;
            v.outline_px = outline_px;
            grid->render(v);
            exact->render(v);
            const test::ImageDiff d = test::compare_rgb(grid->read_output(), exact->read_output());
            const auto& st = grid->stats();
            EXPECT_EQ(exact->stats().grid_cells_interpolated, 0u);
            EXPECT_GT(st.grid_cells_interpolated - st.grid_cells_unseen, 1000u) << hmd_name;  // inside cells
            EXPECT_GT(st.grid_cells_unseen, 1000u) << hmd_name;                              // outside cells
            EXPECT_GE(d.psnr_db, 40.0) << hmd_name << " outline " << outline_px;
            EXPECT_LT(d.mean, 0.3) << hmd_name << " outline " << outline_px;
            std::printf("%s, overlays %u, outline %.1f px: max %d, mean %.3f, PSNR %.1f dB; of %u cells %u inside, %u "
                        "outside, %u with the outline's variant\n",
                        hmd_name, overlays, outline_px, d.max_abs, d.mean, d.psnr_db,
                        st.grid_cells_interpolated + st.grid_cells_exact, st.grid_cells_interpolated - st.grid_cells_unseen,
                        st.grid_cells_unseen, st.grid_cells_outline);
        }
        // No frame yet: the unseen grid everywhere, per pixel, the same picture.
        grid->clear();
        exact->clear();
        renderer::ViewParams v;
        v.mode = renderer::ViewMode::Direct;
        grid->render(v);
        exact->render(v);
        EXPECT_EQ(test::compare_rgb(grid->read_output(), exact->read_output()).max_abs, 0) << hmd_name;
    }
}

TEST_F(Golden, DemoUndistortedAgeTint) {
    auto r = demo_renderer("undistorted", {4096, 2048});
    renderer::ViewParams v;
    v.hmd = {-35, -10, 0};
    v.overlays = renderer::kOverlayAgeTint | renderer::kOverlayFootprint;
    v.display_time_ns = 1'500'000'000;
    v.age_full_tint_s = 0.5;
    r->render(v);
    EXPECT_TRUE(test::matches_golden(r->read_output(), "demo_undistorted_age", kTol));
}

TEST_F(Golden, DemoAtlasLeft) {
    auto r = demo_renderer("dk2", {2048, 1024});
    EXPECT_TRUE(test::matches_golden(r->read_atlas(Eye::Left), "demo_atlas_left", kTol));
}
