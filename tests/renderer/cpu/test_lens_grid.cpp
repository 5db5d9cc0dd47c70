#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <random>

#include "panoview/core/error.hpp"
#include "panoview/renderer/cpu/lens_grid.hpp"
#include "panoview/io/hmd_profile_json.hpp"

using namespace panoview;
using namespace panoview::renderer;

namespace {
HmdProfile dk2() { return io::load_hmd_profile(std::string(PANOVIEW_TEST_ASSET_DIR) + "/hmd/dk2.json"); }

const AtlasSize kAtlas{4096, 2048};
const Vec3 kOrigin(0.01, -0.02, 0.005);  // an eye a little off the sphere centre
constexpr double kRadius = 3.0;
constexpr double kBound = 0.25;  // the renderer's default

double wrap_half(double d) { return d - std::round(d); }

// A grid vertex's atlas coordinates for one colour channel.
Vec2 corner_uv(const LensGridFrame& f, std::uint32_t k, int ch) {
    const LensGridVertex& v = f.vertices[k];
    const float* p = ch == 0 ? v.uv_r : ch == 1 ? v.uv_g : v.uv_b;
    return {p[0], p[1]};
}

// Linear interpolation on the cell's two triangles (c00, c10, c11) and (c00, c11, c01),
// u unwrapped from c00 as the vertex shader does; s, t in [0,1] across the cell. `cell` is
// a list entry: a merged cell spans several grid cells each way. Written out here as a
// check on lens_grid_interpolate, which the renderer's shaders follow.
Vec2 interpolate_linear(const LensGridFrame& f, const LensGrid& g, std::uint32_t cell, double s, double t, int ch) {
    auto uv = [&](std::uint32_t k) { return corner_uv(f, k, ch); };
    const std::uint32_t k00 = lens_grid_cell_vertex(cell), n = std::uint32_t(lens_grid_cell_span(cell));
    const double u_ref = f.vertices[k00].uv_g[0];
    auto unwrapped = [&](std::uint32_t k) {
        Vec2 b = uv(k);
        b.x() = u_ref + wrap_half(b.x() - u_ref);
        return b;
    };
    const Vec2 a0 = unwrapped(k00), b = unwrapped(k00 + n), c = unwrapped(k00 + n * g.stride()),
               d = unwrapped(k00 + n * (g.stride() + 1));
    if (s >= t) return a0 + s * (b - a0) + t * (d - b);  // triangle c00, c10, c11
    return a0 + t * (c - a0) + s * (d - c);              // triangle c00, c11, c01
}

// What the stereo pass looks up (linear in a grid cell, quadratic in a merged block).
Vec2 interpolate(const LensGridFrame& f, const LensGrid& g, std::uint32_t cell, double s, double t, int ch) {
    return lens_grid_interpolate(g, f, cell, s, t, ch);
}

// Direction cells: the corners' directions (from their exact coordinates) interpolated on
// the same triangles, then mapped to the atlas as each pixel does.
Vec2 interpolate_direction(const LensGridFrame& f, const LensGrid& g, std::uint32_t k00, double s, double t, int ch) {
    auto dir = [&](std::uint32_t k) { return atlas_direction_from_pixel({1, 1}, corner_uv(f, k, ch)); };
    const Vec3 a = dir(k00), b = dir(k00 + 1), c = dir(k00 + g.stride()), d = dir(k00 + g.stride() + 1);
    const Vec3 m = s >= t ? Vec3(a + s * (b - a) + t * (d - b)) : Vec3(a + t * (c - a) + s * (d - c));
    return atlas_pixel_from_direction({1, 1}, m);
}

Vec2 cell_px(const LensGridFrame& f, std::uint32_t cell, const LensGrid& g, double s, double t) {
    const std::uint32_t k00 = lens_grid_cell_vertex(cell), n = std::uint32_t(lens_grid_cell_span(cell));
    const LensGridVertex& a = f.vertices[k00];
    const LensGridVertex& d = f.vertices[k00 + n * (g.stride() + 1)];
    return {a.panel_px[0] + s * (d.panel_px[0] - a.panel_px[0]), a.panel_px[1] + t * (d.panel_px[1] - a.panel_px[1])};
}

// The angle between two atlas coordinates, in texels at the equator (as the bound counts).
double error_texels(const Vec2& exact, const Vec2& got) {
    const double cos_lat = std::cos((0.5 - exact.y()) * kPi);
    return std::hypot(wrap_half(exact.x() - got.x()) * kAtlas.width * cos_lat, (exact.y() - got.y()) * kAtlas.height);
}

// The worst error, any channel, at `samples` random points of random cells of `cells`,
// each interpolated by `interp` (interpolate or interpolate_direction).
template <class Interp>
double worst_sampled_error(const HmdProfile& h, const LensGrid& g, const LensGridFrame& f, Eye eye, const Mat3& R,
                           const std::vector<std::uint32_t>& cells, int samples, std::mt19937& rng, Interp interp) {
    if (cells.empty()) return 0;
    std::uniform_real_distribution<double> u01(0, 1);
    std::uniform_int_distribution<size_t> pick(0, cells.size() - 1);
    double worst = 0;
    for (int n = 0; n < samples; ++n) {
        const std::uint32_t cell = cells[pick(rng)];
        const double s = u01(rng), t = u01(rng);
        const Vec2 px = cell_px(f, cell, g, s, t);
        for (int ch = 0; ch < 3; ++ch)
            worst = std::max(worst, error_texels(LensGrid::exact_uv(h, eye, px, ch, R, kOrigin, kRadius),
                                                 interp(f, g, cell, s, t, ch)));
    }
    return worst;
}

struct Stats {
    double max_err = 0, max_err_dir = 0, frac_exact = 0, frac_dir = 0, frac_merged = 0;
    size_t drawn = 0;
};

// Grid cells an interpolated list covers (merged entries count every cell they span).
size_t covered(const std::vector<std::uint32_t>& list) {
    size_t n = 0;
    for (std::uint32_t c : list) n += size_t(lens_grid_cell_span(c) * lens_grid_cell_span(c));
    return n;
}

Stats check_view(const HmdProfile& h, const LensGrid& g, Eye eye, const YprDeg& hmd, int samples, bool expect) {
    LensGridFrame f;
    const Mat3 R = rotation_from_ypr(hmd);
    g.update(R, kOrigin, kRadius, kAtlas, kBound, true, f);
    Stats st;
    std::mt19937 rng(7);
    EXPECT_EQ(covered(f.interpolated) + f.direction.size() + f.exact.size(), size_t(g.cell_count()));
    st.drawn = f.interpolated.size() + f.direction.size() + f.exact.size();
    st.frac_merged = double(covered(f.interpolated) - std::count_if(f.interpolated.begin(), f.interpolated.end(), [](std::uint32_t c) {
                         return lens_grid_cell_span(c) == 1;
                     })) / g.cell_count();
    st.frac_exact = double(f.exact.size()) / g.cell_count();
    st.frac_dir = double(f.direction.size()) / g.cell_count();
    st.max_err_dir = worst_sampled_error(h, g, f, eye, R, f.direction, samples, rng, interpolate_direction);
    st.max_err = worst_sampled_error(h, g, f, eye, R, f.interpolated, samples, rng, interpolate);
    // The check points bound the error well: anywhere inside an interpolated cell, any
    // channel stays within twice the bound (the bound is checked on green at 5 points).
    if (expect) {
        EXPECT_LT(st.max_err, 2 * kBound) << "view " << hmd.yaw << " " << hmd.pitch << " " << hmd.roll;
        EXPECT_LT(st.max_err_dir, 2 * kBound) << "view " << hmd.yaw << " " << hmd.pitch << " " << hmd.roll;
    }
    return st;
}
}  // namespace

TEST(LensGrid, VerticesCarryTheExactCoordinates) {
    const HmdProfile h = dk2();
    const LensGrid g(h, Eye::Right, 32);
    EXPECT_EQ(g.cols(), 30);
    EXPECT_EQ(g.rows(), 34);  // 1080 = 33 * 32 + 24: the last row of cells is shorter
    LensGridFrame f;
    const Mat3 R = rotation_from_ypr({20, -10, 5});
    g.update(R, kOrigin, kRadius, kAtlas, kBound, true, f);
    ASSERT_EQ(f.vertices.size(), size_t(31 * 35));
    const LensGridVertex& last = f.vertices.back();
    EXPECT_EQ(last.panel_px[0], 960.f);
    EXPECT_EQ(last.panel_px[1], 1080.f);
    for (size_t k : {size_t(0), size_t(500), f.vertices.size() - 1}) {
        const LensGridVertex& v = f.vertices[k];
        // Its direction maps to its green coordinates.
        const Vec2 from_dir = atlas_pixel_from_direction({1, 1}, g.vertex_direction(int(k)));
        EXPECT_NEAR(wrap_half(from_dir.x() - v.uv_g[0]) * kAtlas.width, 0, 2e-3) << k;
        EXPECT_NEAR((from_dir.y() - v.uv_g[1]) * kAtlas.height, 0, 2e-3) << k;
        const Vec2 px(v.panel_px[0], v.panel_px[1]);
        for (int ch = 0; ch < 3; ++ch) {
            const float* p = ch == 0 ? v.uv_r : ch == 1 ? v.uv_g : v.uv_b;
            const Vec2 e = LensGrid::exact_uv(h, Eye::Right, px, ch, R, kOrigin, kRadius);
            EXPECT_NEAR(wrap_half(p[0] - e.x()) * kAtlas.width, 0, 2e-3) << k << " ch " << ch;
            EXPECT_NEAR((p[1] - e.y()) * kAtlas.height, 0, 2e-3);
        }
    }
}

TEST(LensGrid, InterpolatedCellsStayWithinTheBound) {
    const HmdProfile h = dk2();
    for (int cell : {16, 24, 32}) {
        const LensGrid g(h, Eye::Left, cell);
        for (const YprDeg v : {YprDeg{0, 0, 0}, YprDeg{35, 15, -10}, YprDeg{179, 0, 0}, YprDeg{-120, -40, 20},
                               YprDeg{10, 70, 0}, YprDeg{0, 90, 0}, YprDeg{60, -85, 30}}) {
            const Stats s = check_view(h, g, Eye::Left, v, 4000, true);
            std::printf("cell %2d px, view (%4.0f %4.0f %4.0f): %5.1f %% directions, %5.1f %% exact, %5.1f %% merged, "
                        "%zu drawn of %d, max error %.3f / %.3f texels\n",
                        cell, v.yaw, v.pitch, v.roll, 100 * s.frac_dir, 100 * s.frac_exact, 100 * s.frac_merged, s.drawn,
                        g.cell_count(), s.max_err, s.max_err_dir);
            // Directions carry every view the operator can take: hardly a cell per pixel.
            EXPECT_LT(s.frac_exact, 0.05);
        }
    }
}

TEST(LensGrid, ThePoleAndTheSeamAreHandled) {
    const HmdProfile h = dk2();
    const LensGrid g(h, Eye::Left, 24);  // the renderer's default
    LensGridFrame f;
    // Straight up: the cell whose pixels look at the pole (the lens centre's) cannot
    // interpolate atlas coordinates (the equirectangular map is singular there), but its
    // directions.
    g.update(rotation_from_ypr({0, 90, 0}), Vec3::Zero(), 0.0, kAtlas, kBound, true, f);
    const Vec2 c = h.lens[0].centre_m;
    const int ci = int(c.x() / h.viewport_width_m * h.eye_width_px) / 24;
    const int cj = int(c.y() / h.viewport_height_m * h.eye_height_px) / 24;
    const std::uint32_t pole_cell = std::uint32_t(cj * g.stride() + ci);
    EXPECT_NE(std::find(f.direction.begin(), f.direction.end(), pole_cell), f.direction.end());
    EXPECT_EQ(std::find(f.interpolated.begin(), f.interpolated.end(), pole_cell), f.interpolated.end());
    // Looking behind (the +-180 seam runs through the view): the seam is no reason to
    // leave interpolation; a level view interpolates (almost) everywhere.
    g.update(rotation_from_ypr({180, 0, 0}), Vec3::Zero(), 0.0, kAtlas, kBound, true, f);
    EXPECT_LT(f.exact.size() + f.direction.size(), size_t(g.cell_count() / 50));
    // Asked for every pixel's own ray: every cell exact.
    g.update(rotation_from_ypr({180, 0, 0}), Vec3::Zero(), 0.0, kAtlas, kBound, false, f);
    EXPECT_EQ(f.exact.size(), size_t(g.cell_count()));
    EXPECT_TRUE(f.interpolated.empty());
    EXPECT_TRUE(f.direction.empty());
    EXPECT_THROW(LensGrid(h, Eye::Left, 2), panoview::Error);
}

TEST(LensGrid, MergedCellsMeetTheSameBoundWithFewerTriangles) {
    const HmdProfile h = dk2();
    const LensGrid merged(h, Eye::Left, 24), single(h, Eye::Left, 24, 0);
    EXPECT_EQ(merged.max_merge_level(), kLensGridMaxMergeLevel);
    LensGridFrame f, f1;
    std::mt19937 rng(11);
    for (const YprDeg v : {YprDeg{0, 0, 0}, YprDeg{35, 15, -10}, YprDeg{179, 0, 0}, YprDeg{-120, -40, 20}}) {
        const Mat3 R = rotation_from_ypr(v);
        merged.update(R, kOrigin, kRadius, kAtlas, kBound, true, f);
        single.update(R, kOrigin, kRadius, kAtlas, kBound, true, f1);
        // The same cells are interpolated, directions or per pixel either way.
        EXPECT_EQ(covered(f.interpolated), f1.interpolated.size());
        EXPECT_EQ(f.direction, f1.direction);
        EXPECT_EQ(f.exact, f1.exact);
        for (std::uint32_t c : f1.interpolated) EXPECT_EQ(lens_grid_cell_span(c), 1);
        // Near the lens centre the map is nearly linear: a view near the horizon merges
        // a good part, and fewer cells are drawn.
        std::vector<std::uint32_t> big;
        std::copy_if(f.interpolated.begin(), f.interpolated.end(), std::back_inserter(big),
                     [](std::uint32_t c) { return lens_grid_cell_span(c) > 1; });
        ASSERT_FALSE(big.empty());
        const size_t drawn = f.interpolated.size() + f.direction.size() + f.exact.size();
        if (std::abs(v.pitch) <= 15) {
            EXPECT_GT(covered(big), size_t(merged.cell_count() / 5)) << v.yaw << " " << v.pitch;
            EXPECT_LT(drawn, size_t(merged.cell_count() * 85 / 100)) << v.yaw << " " << v.pitch;
        }
        // Blocks are aligned to their span and inside the grid.
        for (std::uint32_t c : big) {
            const int n = lens_grid_cell_span(c), k = int(lens_grid_cell_vertex(c));
            const int i = k % merged.stride(), j = k / merged.stride();
            EXPECT_EQ(i % n, 0);
            EXPECT_EQ(j % n, 0);
            EXPECT_LE(i + n, merged.cols());
            EXPECT_LE(j + n, merged.rows());
        }
        // Anywhere inside a merged cell, every channel within twice the bound (as for
        // single cells: the bound is checked on green at the check points).
        const double worst = worst_sampled_error(h, merged, f, Eye::Left, R, big, 4000, rng, interpolate);
        EXPECT_LT(worst, 2 * kBound) << v.yaw << " " << v.pitch;
        EXPECT_LE(f.max_interpolated_error_texels, kBound);
        std::printf("view (%4.0f %4.0f %4.0f): %zu cells drawn instead of %zu, merged cells' worst error %.3f texels\n",
                    v.yaw, v.pitch, v.roll, drawn, f1.interpolated.size() + f1.direction.size() + f1.exact.size(), worst);
    }
    EXPECT_THROW(LensGrid(h, Eye::Left, 24, 3), panoview::Error);
}

TEST(LensGrid, RegionsKeepMergedCellsOffABorder) {
    const HmdProfile h = dk2();
    const LensGrid g(h, Eye::Left, 24);
    LensGridFrame whole, split, none;
    g.update(rotation_from_ypr({0, 0, 0}), kOrigin, kRadius, kAtlas, kBound, true, whole);
    // A border down the middle of the panel: vertices left of it region 0, right 1, on it
    // (one column of vertices) kLensGridNoMerge.
    g.update_vertices(rotation_from_ypr({0, 0, 0}), kOrigin, kRadius, split);
    std::vector<std::uint8_t> region(split.vertices.size());
    const int border = g.cols() / 2;
    for (size_t k = 0; k < region.size(); ++k) {
        const int i = int(k) % g.stride();
        region[k] = i < border ? 0 : i > border ? 1 : kLensGridNoMerge;
    }
    g.classify(kAtlas, kBound, true, split, region.data());
    for (std::uint32_t c : split.interpolated) {
        const int n = lens_grid_cell_span(c), i = int(lens_grid_cell_vertex(c)) % g.stride();
        if (n > 1) {
            EXPECT_TRUE(i + n < border || i > border) << "a merged cell touches the border at column " << i;
        }
    }
    // Fewer merges than without the border, the same cells covered either way.
    EXPECT_GT(split.interpolated.size(), whole.interpolated.size());
    EXPECT_EQ(covered(split.interpolated), covered(whole.interpolated));
    // Every vertex kLensGridNoMerge: no merged cell at all.
    std::fill(region.begin(), region.end(), kLensGridNoMerge);
    g.update_vertices(rotation_from_ypr({0, 0, 0}), kOrigin, kRadius, none);
    g.classify(kAtlas, kBound, true, none, region.data());
    for (std::uint32_t c : none.interpolated) EXPECT_EQ(lens_grid_cell_span(c), 1);
    // classify() needs the grid's vertices first.
    LensGridFrame empty;
    EXPECT_THROW(g.classify(kAtlas, kBound, true, empty), panoview::Error);
}

TEST(LensGrid, BlocksBendThroughTheirMidpointsAndCellsStayLinear) {
    const HmdProfile h = dk2();
    const LensGrid quad(h, Eye::Left, 24), lin(h, Eye::Left, 24, kLensGridMaxMergeLevel, false);
    EXPECT_TRUE(quad.quadratic_blocks());
    EXPECT_FALSE(lin.quadratic_blocks());
    const Mat3 R = rotation_from_ypr({35, 15, -10});
    LensGridFrame fq, fl;
    quad.update(R, kOrigin, kRadius, kAtlas, kBound, true, fq);
    lin.update(R, kOrigin, kRadius, kAtlas, kBound, true, fl);
    // Without quadratic blocks, and in single cells and linear blocks of either grid: the
    // linear interpolation. Only blocks are ever quadratic, and only where linear misses.
    for (const auto& [g, f] : {std::pair{&lin, &fl}, std::pair{&quad, &fq}})
        for (std::uint32_t c : f->interpolated) {
            if (lens_grid_cell_quadratic(c)) continue;
            for (double s : {0.0, 0.3, 0.7, 1.0})
                for (double t : {0.0, 0.45, 1.0})
                    for (int ch = 0; ch < 3; ++ch) {
                        const Vec2 a = lens_grid_interpolate(*g, *f, c, s, t, ch), b = interpolate_linear(*f, *g, c, s, t, ch);
                        ASSERT_NEAR(a.x(), b.x(), 1e-9);
                        ASSERT_NEAR(a.y(), b.y(), 1e-9);
                    }
        }
    // A quadratic block passes through every one of its nine nodes' green coordinates (its
    // corners, edge midpoints and centre), and through its corners in every channel.
    for (std::uint32_t c : fl.interpolated) EXPECT_FALSE(lens_grid_cell_quadratic(c));
    size_t blocks = 0;
    for (std::uint32_t c : fq.interpolated) {
        const int n = lens_grid_cell_span(c);
        if (!lens_grid_cell_quadratic(c)) continue;
        EXPECT_GT(n, 1);
        ++blocks;
        const std::uint32_t k00 = lens_grid_cell_vertex(c);
        for (int b = 0; b <= 2; ++b)
            for (int a = 0; a <= 2; ++a) {
                const std::uint32_t k = k00 + std::uint32_t(a * n / 2 + b * n / 2 * quad.stride());
                for (int ch = 0; ch < 3; ++ch) {
                    if (ch != 1 && (a == 1 || b == 1)) continue;
                    const Vec2 got = lens_grid_interpolate(quad, fq, c, a / 2.0, b / 2.0, ch);
                    EXPECT_LT(error_texels(corner_uv(fq, k, ch), got), 1e-3) << "block " << c << " node " << a << b;
                }
            }
    }
    EXPECT_GT(blocks, 0u);
    // Entries outside the grid are refused.
    EXPECT_THROW(lens_grid_interpolate(quad, fq, std::uint32_t(quad.cols()), 0, 0, 1), panoview::Error);
    EXPECT_THROW(lens_grid_interpolate(quad, fq, 0, 0, 0, 3), panoview::Error);
}

TEST(LensGrid, QuadraticBlocksCoverMoreOfTheViewWithinTheSameBound) {
    const HmdProfile h = dk2();
    const LensGrid quad(h, Eye::Left, 24), lin(h, Eye::Left, 24, kLensGridMaxMergeLevel, false);
    std::mt19937 rng(5);
    for (const YprDeg v : {YprDeg{0, -5, 0}, YprDeg{20, 30, 0}, YprDeg{-40, -30, 10}, YprDeg{179, 0, 0}}) {
        const Mat3 R = rotation_from_ypr(v);
        LensGridFrame fq, fl;
        quad.update(R, kOrigin, kRadius, kAtlas, kBound, true, fq);
        lin.update(R, kOrigin, kRadius, kAtlas, kBound, true, fl);
        auto in_blocks = [](const std::vector<std::uint32_t>& list, int span) {
            size_t n = 0;
            for (std::uint32_t c : list)
                if (lens_grid_cell_span(c) == span) n += size_t(span * span);
            return n;
        };
        // The same cells interpolate; more of them in 4x4 blocks, so fewer are drawn.
        EXPECT_EQ(covered(fq.interpolated), covered(fl.interpolated));
        EXPECT_GT(in_blocks(fq.interpolated, 4), in_blocks(fl.interpolated, 4) + size_t(quad.cell_count() / 4));
        EXPECT_LT(fq.interpolated.size(), fl.interpolated.size() / 2);
        // Anywhere inside a block, every channel within the bound (a little over where a
        // check point misses the worst of a cubic error; the linear bound's margin is 2x).
        std::vector<std::uint32_t> big;
        std::copy_if(fq.interpolated.begin(), fq.interpolated.end(), std::back_inserter(big),
                     [](std::uint32_t c) { return lens_grid_cell_span(c) > 1; });
        const double worst = worst_sampled_error(h, quad, fq, Eye::Left, R, big, 6000, rng, interpolate);
        EXPECT_LT(worst, 1.5 * kBound) << v.yaw << " " << v.pitch;
        EXPECT_LE(fq.max_interpolated_error_texels, kBound);
        std::printf("view (%4.0f %4.0f %4.0f): %zu interpolated entries (linear blocks: %zu), %zu of %d cells in 96 px "
                    "blocks (linear: %zu), worst error in blocks %.3f texels\n",
                    v.yaw, v.pitch, v.roll, fq.interpolated.size(), fl.interpolated.size(), in_blocks(fq.interpolated, 4),
                    quad.cell_count(), in_blocks(fl.interpolated, 4), worst);
    }
}

TEST(LensGrid, EveryLookupOfAnEntryLiesInItsBox) {
    // The renderer tests a cell's box against the coverage maps to skip lookups that read
    // nothing or to skip the unseen grid's blend: a lookup outside it would be wrong.
    const HmdProfile h = dk2();
    const LensGrid g(h, Eye::Left, 24);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u01(0, 1);
    size_t quadratic = 0;
    for (const YprDeg v : {YprDeg{0, -5, 0}, YprDeg{30, 35, 10}, YprDeg{179, 0, 0}, YprDeg{-60, -45, 0}}) {
        LensGridFrame f;
        g.update(rotation_from_ypr(v), kOrigin, kRadius, kAtlas, kBound, true, f);
        for (std::uint32_t c : f.interpolated) {
            quadratic += lens_grid_cell_quadratic(c);
            const LensGridBox b = lens_grid_cell_box(g, f, c);
            for (int n = 0; n < 40; ++n) {
                const double s = n < 4 ? double(n & 1) : u01(rng), t = n < 4 ? double(n >> 1) : u01(rng);
                for (int ch = 0; ch < 3; ++ch) {
                    const Vec2 p = lens_grid_interpolate(g, f, c, s, t, ch);
                    ASSERT_TRUE(p.x() >= b.u0 - 1e-9 && p.x() <= b.u1 + 1e-9 && p.y() >= b.v0 - 1e-9 && p.y() <= b.v1 + 1e-9)
                        << "entry " << c << " at (" << s << ", " << t << ") channel " << ch;
                }
            }
        }
    }
    EXPECT_GT(quadratic, 0u);
    EXPECT_THROW(lens_grid_cell_box(g, LensGridFrame{}, 0), panoview::Error);
}
