// The depth-aware panorama on the GL driver against the CPU reference (core/depth.hpp):
// a marker at a known range, captured by an eye off the sphere centre and viewed from
// elsewhere, lands where the point truly is seen from there; frames without depth, or
// with unknown ranges, keep the sphere; bad range images are refused.
#include <gtest/gtest.h>

#include "expect_error.hpp"
#include "gl_fixture.hpp"
#include "image_compare.hpp"
#include "panoview/core/depth.hpp"
#include "panoview/io/hmd_profile_json.hpp"

using namespace panoview;
using namespace panoview::renderer;
using test::GlTest;

namespace {

HmdProfile dk2() { return io::load_hmd_profile(std::string(PANOVIEW_TEST_ASSET_DIR) + "/hmd/dk2.json"); }

RendererConfig depth_config(StereoPath path = StereoPath::LensGrid) {
    RendererConfig c = GlTest::config();
    c.depth = true;
    c.stereo_path = path;
    return c;
}

std::shared_ptr<DepthImage> constant_range(int w, int h, double range_m) {
    auto d = std::make_shared<DepthImage>(w, h);
    std::fill(d->range_mm.begin(), d->range_mm.end(), range_to_mm(range_m, 0.01));
    return d;
}

// Where the DK2 shows world point `p` (relative to the eye's sphere centre) for an HMD at
// `hmd` and head position `pos`: the lens's panel pixel (green), side-by-side coordinates.
std::optional<Vec2> panel_px_of_point(const HmdProfile& h, const CameraModel& cam, Eye e, const YprDeg& hmd,
                                      const Vec3& pos, const Vec3& p) {
    const Mat3 R_view = rotation_from_ypr(hmd) * rotation_from_ypr(h.eye_calibration[int(e)]);
    const Vec3 eye = rotation_from_ypr(hmd) * cam.extrinsics.t_head_eye_m - cam.extrinsics.t_head_eye_m + pos;
    const Vec3 ray = R_view.transpose() * (p - eye);
    if (ray.x() <= 0) return std::nullopt;
    const auto px = lens_panel_from_tangent(h, e, {-ray.y() / ray.x(), ray.z() / ray.x()}, 1);
    if (!px) return std::nullopt;
    return *px - Vec2(0.5, 0.5) + Vec2(e == Eye::Left ? 0 : h.eye_width_px, 0);
}

}  // namespace

class DepthRender : public GlTest {};

// The analytic test on the GL driver: a marker 0.4 m from the capturing eye, the head
// turned at capture (so the eye sits centimetres off its sphere's centre), viewed with the
// head turned elsewhere and stepped 8 cm sideways. With depth it lands on the pixel where
// the point is; on the 3 m sphere it misses by many pixels. Both stereo-pass paths.
TEST_F(DepthRender, ANearMarkerLandsWhereThePointIsSeenFromTheEyeNow) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, true), test::icub_camera(1, true)};
    const HmdProfile h = dk2();
    const YprDeg P{25, -10, 5};
    const Vec2 mpx{300.4, 225.8};
    const double range = 0.4;
    std::array<Vec3, 2> point;
    for (int e = 0; e < 2; ++e) {
        const PlacedCamera pc = place_camera(cams[e], P);
        point[e] = pc.centre_rel_m + range * (pc.R_world_cam * unproject_pixel(cams[e].intrinsics, mpx)).normalized();
    }
    const std::vector<std::pair<YprDeg, Vec3>> views{
        {{25, -10, 5}, Vec3::Zero()}, {{33, -6, 0}, Vec3(0.0, 0.08, 0.02)}, {{15, -16, -4}, Vec3(0.03, -0.06, -0.02)}};
    for (StereoPath path : {StereoPath::LensGrid, StereoPath::PerPixel}) {
        for (bool depth : {true, false}) {
            RendererConfig cfg = depth_config(path);
            cfg.depth = depth;
            PanoramaRenderer r(cfg, cams, h);
            for (Eye e : {Eye::Left, Eye::Right}) {
                StampedFrame f = frame(e, 1, P, test::marker_frame(640, 480, mpx, 2.5));
                f.depth = constant_range(320, 240, range);
                r.splice(f);
            }
            double worst = 0;
            for (const auto& [Q, pos] : views) {
                ViewParams v;
                v.hmd = Q;
                v.head_position_m = pos;
                r.render(v);
                const Image out = r.read_output();
                for (Eye e : {Eye::Left, Eye::Right}) {
                    const auto expect = panel_px_of_point(h, cams[int(e)], e, Q, pos, point[int(e)]);
                    ASSERT_TRUE(expect);
                    const auto got = test::centroid(out, 1, 40, int(expect->x()) - 60, int(expect->y()) - 60,
                                                    int(expect->x()) + 61, int(expect->y()) + 61);
                    const double miss = got ? (*got - *expect).norm() : 1e9;
                    worst = std::max(worst, miss);
                    // The grid interpolates each vertex's parallax polynomial across its cell:
                    // a little less exact than each pixel's own ray (DK2 pixels, ~0.1 deg).
                    if (depth) {
                        EXPECT_LT(miss, path == StereoPath::LensGrid ? 1.0 : 0.5) << stereo_path_name(path) << " " << eye_name(e) << " hmd " << Q.yaw << ","
                                              << Q.pitch << " at " << pos.transpose();
                    }
                }
            }
            if (!depth) {
                EXPECT_GT(worst, 5.0) << "the sphere alone misplaces a 0.4 m point";
            }
            std::printf("%s %s: worst %.3f px\n", stereo_path_name(path), depth ? "depth" : "sphere", worst);
        }
    }
}

// An object's edge: the marker on a near surface whose right half of the image is far.
// The cells over the edge look each pixel's depth up (counted), the others take it at
// their vertices, and the marker lands where the point is all the same.
TEST_F(DepthRender, CellsOverAnEdgeLookEachPixelsDepthUp) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, true), test::icub_camera(1, true)};
    const HmdProfile h = dk2();
    const YprDeg P{25, -10, 5};
    const Vec2 mpx{250.4, 225.8};
    PanoramaRenderer r(depth_config(), cams, h);
    std::array<Vec3, 2> point;
    for (Eye e : {Eye::Left, Eye::Right}) {
        auto d = std::make_shared<DepthImage>(320, 240);
        for (int y = 0; y < 240; ++y)
            for (int x = 0; x < 320; ++x) d->range_mm[std::size_t(y) * 320 + x] = x < 150 ? 400 : 3000;
        StampedFrame f = frame(e, 1, P, test::marker_frame(640, 480, mpx, 2.5));
        f.depth = d;
        r.splice(f);
        const PlacedCamera pc = place_camera(cams[int(e)], P);
        point[int(e)] = pc.centre_rel_m + 0.4 * (pc.R_world_cam * unproject_pixel(cams[int(e)].intrinsics, mpx)).normalized();
    }
    ViewParams v;
    v.hmd = {27, -9, 3};
    v.head_position_m = {0.0, 0.05, 0.01};
    r.render(v);
    EXPECT_GT(r.stats().grid_cells_depth_edge, 0u);
    EXPECT_LT(r.stats().grid_cells_depth_edge, r.stats().grid_cells_drawn / 2) << "only the edge's cells";
    const Image out = r.read_output();
    for (Eye e : {Eye::Left, Eye::Right}) {
        const auto expect = panel_px_of_point(h, cams[int(e)], e, v.hmd, v.head_position_m, point[int(e)]);
        ASSERT_TRUE(expect);
        const auto got = test::centroid(out, 1, 40, int(expect->x()) - 30, int(expect->y()) - 30, int(expect->x()) + 31,
                                        int(expect->y()) + 31);
        const auto anywhere = test::centroid(out, 1, 40, e == Eye::Left ? 0 : h.eye_width_px, 0,
                                             e == Eye::Left ? h.eye_width_px : 2 * h.eye_width_px, h.eye_height_px);
        ASSERT_TRUE(got) << eye_name(e) << " expected at " << expect->transpose() << ", the marker is at "
                         << (anywhere ? *anywhere : Vec2(-1, -1)).transpose();
        EXPECT_LT((*got - *expect).norm(), 1.0) << eye_name(e);
    }
}

// The atlas keeps the surface's inverse range where the frame gave one, the sphere's
// elsewhere.
TEST_F(DepthRender, TheAtlasKeepsEachTexelsInverseRange) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, true), test::icub_camera(1, true)};
    RendererConfig cfg = depth_config();
    cfg.atlas = {1024, 512};
    PanoramaRenderer r(cfg, cams, dk2());
    const YprDeg P{20, 5, 0};
    StampedFrame f = frame(Eye::Left, 1, P, test::smooth_texture(640, 480, 3));
    f.depth = constant_range(320, 240, 0.6);
    r.splice(f);
    const std::vector<float> w = r.read_atlas_depth(Eye::Left);
    const int ds = cfg.depth_atlas_downscale, dw = 1024 / ds;
    ASSERT_EQ(w.size(), std::size_t(dw * (512 / ds)));
    const PlacedCamera pc = place_camera(cams[0], P);
    const Vec3 centre_point = pc.centre_rel_m + 0.6 * (pc.R_world_cam * Vec3(0, 0, 1));
    const Vec2 t = atlas_pixel_from_direction(cfg.atlas, centre_point);
    const std::size_t at = std::size_t(t.y() / ds) * dw + std::size_t(t.x() / ds);
    EXPECT_NEAR(w[at], 1.0 / centre_point.norm(), 2e-3);
    EXPECT_NEAR(w[0], 1.0 / 3.0, 1e-3);  // never seen: the sphere
    // A newer frame without depth (depth at a lower rate than frames) keeps what is known.
    r.splice(frame(Eye::Left, 2, P, test::smooth_texture(640, 480, 3)));
    const std::vector<float> kept = r.read_atlas_depth(Eye::Left);
    EXPECT_EQ(kept[at], w[at]);
    EXPECT_TRUE(r.read_atlas_depth(Eye::Right).size() == w.size());
    PanoramaRenderer off(config(1024, 512), cams, dk2());
    EXPECT_TRUE(off.read_atlas_depth(Eye::Left).empty());
}

// Missing, unknown or nonsense depth degrades to the sphere, texel by texel: the picture
// is the one the renderer without depth draws.
TEST_F(DepthRender, MissingOrUnknownDepthDrawsTheSphere) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, true), test::icub_camera(1, true)};
    const HmdProfile h = dk2();
    PanoramaRenderer sphere(config(), cams, h);
    PanoramaRenderer none(depth_config(), cams, h);
    PanoramaRenderer unknown(depth_config(), cams, h);
    PanoramaRenderer too_near(depth_config(), cams, h);
    const YprDeg P{20, -5, 0};
    for (Eye e : {Eye::Left, Eye::Right}) {
        const StampedFrame f = frame(e, 1, P, test::smooth_texture(640, 480, 4));
        sphere.splice(f);
        none.splice(f);
        StampedFrame u = f;
        u.depth = std::make_shared<DepthImage>(320, 240);  // every range unknown
        unknown.splice(u);
        StampedFrame n = f;
        n.depth = constant_range(160, 120, 0.1);  // nearer than trusted: unknown to the splice
        too_near.splice(n);
    }
    ViewParams v;
    v.hmd = {28, -2, 0};
    v.head_position_m = {0, 0.05, 0};
    sphere.render(v);
    none.render(v);
    unknown.render(v);
    too_near.render(v);
    const Image want = sphere.read_output();
    for (PanoramaRenderer* r : {&none, &unknown, &too_near}) {
        const test::ImageDiff d = test::compare_rgb(r->read_output(), want);
        EXPECT_LE(d.max_abs, 2) << "max difference from the sphere";
        EXPECT_LT(d.mean, 0.05);
    }
}

// A range image that does not fit its frame is refused by name; the atlas is untouched.
TEST_F(DepthRender, BadRangeImagesAreRefused) {
    const std::array<CameraModel, 2> cams{test::icub_camera(0, false), test::icub_camera(1, false)};
    PanoramaRenderer r(depth_config(), cams, dk2());
    StampedFrame f = frame(Eye::Left, 1, {}, test::smooth_texture(640, 480, 5));
    f.depth = std::make_shared<DepthImage>(300, 240);
    EXPECT_TRUE(test::fails_with([&] { r.splice(f); }, "does not divide"));
    auto short_one = std::make_shared<DepthImage>(320, 240);
    short_one->range_mm.resize(7);
    f.depth = short_one;
    EXPECT_TRUE(test::fails_with([&] { r.splice(f); }, "7 values"));
    EXPECT_EQ(r.stats().frames_rejected, 2u);
    EXPECT_EQ(r.stats().frames_spliced, 0u);
    // Depth needs the sphere to fall back on.
    RendererConfig bad = depth_config();
    bad.sphere_radius_m = 0;
    EXPECT_TRUE(test::fails_with([&] { PanoramaRenderer x(bad, cams, dk2()); }, "sphere radius > 0"));
    // A head position that is not a position.
    ViewParams v;
    v.head_position_m = {std::nan(""), 0, 0};
    EXPECT_TRUE(test::fails_with([&] { r.render(v); }, "head position"));
}
