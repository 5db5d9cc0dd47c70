// The stereo pass: both eyes' atlases re-projected through the HMD's lens for the current
// orientation (shaders/lens_grid.vert.glsl + stereo.frag.glsl, EyePassBlock), through the
// lens grid (renderer/cpu/lens_grid.hpp) or every pixel's own rays; direct mode draws the
// newest frame head-locked through its fixed grid.
#include "stereo_pass.hpp"

#include <tuple>

#include "panoview/renderer/cpu/depth_parallax.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstring>

#include "bindings.hpp"
#include "panoview/core/error.hpp"
#include "panoview/renderer/programs.hpp"
#include "worker.hpp"

namespace panoview::renderer {

namespace {

// Camera pixels beyond the outline's width that keep merged lens-grid cells off the newest
// frame's border (their interpolated camera pixels stay well within this over a cell).
constexpr double kOutlineMergeMarginPx = 24.0;
// Where a grid vertex's camera pixel lies against the newest frame's outline, as bits:
// a cell none of whose pixels can be on the outline has a bit all its corners share.
// Its pixels interpolate their camera pixel between its corners (a convex combination),
// so: all corners inside by more than the outline's width stay inside (the distance to
// the border is concave), all beyond one side stay beyond it (a half-plane), and with
// every corner unseen no pixel counts as seen.
constexpr std::uint8_t kOutlineInside = 1, kOutlineBeyondLeft = 2, kOutlineBeyondRight = 4, kOutlineBeyondTop = 8,
                       kOutlineBeyondBottom = 16, kOutlineUnseen = 32;
// Beyond the outline's half-width by this much more: its antialiased edge (half a camera
// pixel, stereo.frag.glsl) and the interpolated camera pixels' error (a quarter pixel).
constexpr double kOutlineSlackPx = 1.0;
// Direct mode's grid: the largest misplacement of a camera lookup (or of the frame's
// border) its cells may interpolate with, in camera pixels (the panoramic grid's bound is
// 0.25 atlas texels, and the eye cameras have about as many pixels per degree as the 4096
// atlas).
constexpr double kDirectGridMaxErrorPx = 0.25;

// Depth on interpolated cells: the largest move (atlas texels) between the nearest and
// farthest surface under a cell that may be taken at its vertices; beyond it, each pixel
// looks its depth up (an object's edge). A cell's vertices interpolate the move found
// at them, so this bounds how far a surface between them can be misplaced (3 texels of
// the 4096 atlas: 0.26 deg; 2 sent a fifth of a smooth room's cells per pixel, docs/depth.md),
// and a smooth surface is misplaced far less.
constexpr double kDepthVertexMaxErrorTexels = 3.0;

std::size_t round_up(std::size_t v, std::size_t a) { return (v + a - 1) / a * a; }

// Whether a lens-grid cell may see atlas content: its box against the coverage map, which
// looks one coarse cell further. A direction cell near a pole, or whose corners spread far
// in u, may wrap around the pole: it is tested against the whole cap beyond its nearest
// corner.
bool cell_may_see_content(LensGridBox b, bool direction, const AtlasCoverage& coverage) {
    if (direction && (b.u1 - b.u0 > 0.25 || b.v0 < 0.1 || b.v1 > 0.9)) {
        b.u0 = 0, b.u1 = 1;
        if (b.v0 < 0.5) b.v0 = 0;
        if (b.v1 > 0.5) b.v1 = 1;
    }
    return coverage.any(b.u0, b.u1, b.v0, b.v1);
}

}  // namespace

StereoPass::StereoPass(PassContext ctx) : ctx_(std::move(ctx)) {
    eye_ubo_stride_ = round_up(sizeof(EyePassBlock), gl::uniform_buffer_offset_alignment());
    eye_ubo_ = gl::Buffer(2 * eye_ubo_stride_, gl::Buffer::Usage::Dynamic);
    eye_ubo_staging_.assign(2 * eye_ubo_stride_, 0);
}

StereoPass::~StereoPass() = default;

void StereoPass::set_hmd() { build_lens_grids(); }

std::vector<std::string> StereoPass::stereo_program_keys() const {
    std::vector<std::string> keys;
    for (const ProgramVariant& v :
         stereo_variants(ctx_.hmd.has_aberration(), {ctx_.cfg.stereo_path == StereoPath::LensGrid, ctx_.cfg.skip_unseen_cells,
                                                 ctx_.cfg.direct_lens_grid, ctx_.cfg.skip_covered_blend, ctx_.cfg.lens_grid_quadratic,
                                                 ctx_.cfg.depth}))
        keys.push_back(stereo_program_key(v));
    return keys;
}

void StereoPass::for_both_eyes(const std::function<void(int)>& f) {
    if (!worker_) {
        f(0);
        f(1);
        return;
    }
    worker_->run([&f] { f(1); });
    try {
        f(0);
    } catch (...) {
        worker_->wait();
        throw;
    }
    worker_->wait();
}

void StereoPass::build_lens_grids() {
    if (ctx_.cfg.lens_grid_threads == 2 && !worker_) worker_ = std::make_unique<Worker>();
    grids_.clear();
    for (int e = 0; e < 2; ++e) grids_.emplace_back(ctx_.hmd, Eye(e), ctx_.cfg.lens_grid_cell_px, ctx_.cfg.lens_grid_merge_levels,
                                                      ctx_.cfg.lens_grid_quadratic);
    if (ctx_.cfg.direct_lens_grid) {
        // Direct mode's view is head-locked: its grid is fixed for the HMD and cameras,
        // classified here at every pixel (0.1 s for both eyes side by side on this
        // project's machines), never in the display loop.
        auto build = [this](int e) {
            const PlacedCamera pc = place_camera(ctx_.cameras[e], YprDeg{});
            direct_grids_[e] = make_direct_lens_grid(ctx_.hmd, Eye(e), ctx_.cfg.lens_grid_cell_px,
                                                     rotation_from_ypr(ctx_.hmd.eye_calibration[e]), pc, ctx_.eyes[e].r2_limit,
                                                     ctx_.cfg.atlas, kDirectGridMaxErrorPx, ctx_.cfg.lens_grid_max_error_texels);
        };
        const TimeNs t0 = monotonic_now_ns();
        for_both_eyes(build);
        const DirectLensGrid& d = direct_grids_[0];
        spdlog::debug("renderer: direct mode's grid in {:.0f} ms: per eye {} cells inside the image, {} outside, {} across its "
                      "border, {} per pixel",
                      double(monotonic_now_ns() - t0) / 1e6, d.inside.size(), d.outside.size(), d.border.size(), d.exact.size());
    }
    const std::size_t vertices = std::size_t(grids_[0].stride()) * (grids_[0].rows() + 1);
    const std::size_t cells = std::size_t(grids_[0].cell_count());
    for (GridSlot& g : grid_slots_) {
        g.fence = gl::Fence();  // the old buffers go with their draws
        g.vertices = gl::Buffer(2 * vertices * sizeof(LensGridVertex), gl::Buffer::Usage::PersistentWrite);
        g.cells = gl::Buffer(2 * cells * sizeof(std::uint32_t), gl::Buffer::Usage::PersistentWrite);
        g.camera = gl::Buffer(2 * vertices * 4 * sizeof(float), gl::Buffer::Usage::PersistentWrite);
        if (ctx_.cfg.depth) g.depth = gl::Buffer(2 * vertices * 8 * sizeof(float), gl::Buffer::Usage::PersistentWrite);
    }
}

// One eye's lens grid for this frame: vertices, the outline's camera pixels and merge
// regions (when the outline is drawn), the cell lists with the cells that look only at
// unseen atlas at the back of theirs; fills the slot's mapped buffers. Returns how many
// interpolated and direction cells (from the front of their lists) may see content.
// Runs on the render thread or the worker, one eye each: touches only that eye's state.
void StereoPass::prepare_eye_grid(int e, EyeGridJob& job) {
    const Mat3& R_world_view = job.R_world_view;
    const Vec3& origin = job.origin;
    const PlacedCamera& pc = job.pc;
    const bool outline = job.outline, interpolate = job.interpolate;
    const double outline_px = job.outline_px;
    GridSlot& gs = *job.slot;
    const std::size_t eye_vertices = job.eye_vertices;
    std::vector<float>& grid_camera = grid_camera_[e];
    std::vector<std::uint8_t>& grid_regions = grid_regions_[e];
    std::vector<std::uint8_t>& grid_outline = grid_outline_[e];
    const EyeAtlas& s = ctx_.eyes[e];
    const CameraModel& cam = ctx_.cameras[e];
    LensGridFrame& f = grid_frames_[e];
    if (interpolate) {
        grids_[e].update_vertices(R_world_view, origin, ctx_.cfg.sphere_radius_m, f);
        const std::uint8_t* regions = nullptr;
        if (outline) {
            // The outline's camera pixels, once per grid vertex (not per drawn vertex in
            // the vertex stage), interpolated across each cell like the atlas
            // coordinates. They bend more than those over a merged cell: cells merge only
            // well inside or well outside the newest frame, never across its border.
            const double margin = outline_px + kOutlineMergeMarginPx;
            const double w = cam.intrinsics.width, h = cam.intrinsics.height;
            const double clear = outline_px + kOutlineSlackPx;
            grid_camera.resize(4 * f.vertices.size());
            grid_regions.resize(f.vertices.size());
            grid_outline.resize(f.vertices.size());
            for (std::size_t k = 0; k < f.vertices.size(); ++k) {
                const auto px = camera_pixel_for_direction(pc, grids_[e].vertex_direction(int(k)), ctx_.cfg.sphere_radius_m,
                                                           s.r2_limit);
                float* c = &grid_camera[4 * k];
                c[0] = px ? float(px->x()) : 0.0f;
                c[1] = px ? float(px->y()) : 0.0f;
                c[2] = px ? 1.0f : 0.0f;
                c[3] = 0.0f;
                // Distances to the four sides (> 0 inside), as the shader's image_edge_distance.
                const double left = px ? px->x() + 0.5 : -1e9, top = px ? px->y() + 0.5 : -1e9;
                const double right = px ? w - 0.5 - px->x() : -1e9, bottom = px ? h - 0.5 - px->y() : -1e9;
                const double edge = std::min({left, top, right, bottom});
                grid_regions[k] = edge > margin ? 0 : edge < -margin ? 1 : kLensGridNoMerge;
                grid_outline[k] = !px ? kOutlineUnseen
                                      : std::uint8_t((edge > clear ? kOutlineInside : 0) | (left < -clear ? kOutlineBeyondLeft : 0) |
                                                     (right < -clear ? kOutlineBeyondRight : 0) |
                                                     (top < -clear ? kOutlineBeyondTop : 0) |
                                                     (bottom < -clear ? kOutlineBeyondBottom : 0));
            }
            std::memcpy(gs.camera.mapped() + e * eye_vertices * 4 * sizeof(float), grid_camera.data(),
                        grid_camera.size() * sizeof(float));
            regions = grid_regions.data();
        }
        grids_[e].classify(ctx_.cfg.atlas, ctx_.cfg.lens_grid_max_error_texels, true, f, regions);
        std::memcpy(gs.vertices.mapped() + e * eye_vertices * sizeof(LensGridVertex), f.vertices.data(),
                    f.vertices.size() * sizeof(LensGridVertex));
    } else {
        f.interpolated.clear();  // no grid needed: the whole viewport per pixel (below)
        f.direction.clear();
    }
    if (f.interpolated.empty() && f.direction.empty()) {
        // Every pixel computes its ray: one whole-viewport cell (lens_grid.vert.glsl's
        // kWholeViewport) instead of thousands of small triangles.
        f.exact.assign(1, 0x80000000u);
    }
    // Per interpolated cell, from its corner box (worked out once): whether it may see
    // content, and whether every lookup reads fully covered atlas (the map of where
    // splices wrote at full weight), as flags at its head vertex.
    constexpr std::uint8_t kMaySee = 1, kCovered = 2;
    const bool test_unseen = ctx_.cfg.skip_unseen_cells && interpolate;
    const bool test_covered = ctx_.cfg.skip_covered_blend && interpolate && !s.full.empty();
    std::vector<std::uint8_t>& flags = grid_cell_flags_[e];
    flags.resize(f.vertices.size());
    // With depth a lookup moves from the sphere's coordinates to its surface's. For an eye
    // e from the sphere centre, a surface at inverse range w lies asin(p w) from the
    // direction of the eye's ray v (p = |e x v|, the eye's offset across the ray: its
    // parallax), so between the surfaces at w1 and w2 a lookup moves by the difference. The cell's box grows by the move from the sphere of the surfaces under it
    // (found under the sphere's box, then under the grown one: a smooth surface's span
    // hardly grows), and the span so found says whether its vertices can stand in for its
    // pixels (the vertex stage finds the exact move at each) or it is over an object's
    // edge: its own batch, each pixel looking its depth up through the vertices'
    // polynomials (renderer/cpu/depth_parallax.hpp).
    const double w_r = 1.0 / ctx_.cfg.sphere_radius_m, w_near = 1.0 / ctx_.cfg.depth_near_m;
    // The offset across a cell's rays: the largest at its corners (whose rays bound its own
    // to a fraction of a degree over a cell), with a margin.
    auto across = [&](std::uint32_t c) {
        const std::uint32_t k = lens_grid_cell_vertex(c), n = std::uint32_t(lens_grid_cell_span(c));
        const std::uint32_t m = n * std::uint32_t(grids_[e].stride());
        double p = 0;
        for (std::uint32_t q : {k, k + n, k + m, k + m + n}) p = std::max(p, origin.cross(grids_[e].vertex_direction(int(q))).norm());
        return std::min(p * 1.05 + 2e-3, 0.99 / w_near);
    };
    double eye_off = 0;  // the cell's, set by depth_box
    auto angle_at = [&](double w) { return std::asin(std::clamp(eye_off * std::clamp(w, 0.0, w_near), 0.0, 1.0)); };
    // A move of `angle` as normalised atlas coordinates inside the box (longitude stretches
    // by 1/cos(latitude) towards the poles).
    auto uv_move = [](const LensGridBox& b, double angle) {
        const double lat = std::max(std::abs(0.5 - b.v0), std::abs(0.5 - b.v1)) * kPi + angle;
        return Vec2(angle / (2 * kPi * std::max(std::cos(std::min(lat, kPi / 2)), 0.02)), angle / kPi);
    };
    auto depth_box = [&](std::uint32_t c) {
        DepthBox out{lens_grid_cell_box(grids_[e], f, c)};
        if (!(ctx_.cfg.depth && interpolate)) return out;
        const LensGridBox sphere_box = out.box;
        eye_off = across(c);
        out.across = eye_off;
        auto grown = [&](float lo, float hi) {
            const double a = std::max(std::abs(angle_at(lo) - angle_at(w_r)), std::abs(angle_at(hi) - angle_at(w_r)));
            const Vec2 d = uv_move(sphere_box, a);
            LensGridBox b = sphere_box;
            b.u0 -= d.x(), b.u1 += d.x(), b.v0 -= d.y(), b.v1 += d.y();
            return b;
        };
        auto [lo, hi] = s.depth_span.span(sphere_box.u0, sphere_box.u1, sphere_box.v0, sphere_box.v1);
        if (lo > hi) return out;  // nothing spliced under it: nothing moves
        const LensGridBox b1 = grown(lo, hi);
        std::tie(lo, hi) = s.depth_span.span(b1.u0, b1.u1, b1.v0, b1.v1);
        out.box = b1;
        if (lo > hi) return out;
        out.box = grown(lo, hi);
        out.lo = lo, out.hi = hi;
        return out;
    };
    // Worked out once per cell (by its head vertex): the edge test and the coverage tests
    // below both read it.
    std::vector<DepthBox>& boxes = grid_boxes_[e];
    boxes.resize(f.vertices.size());
    if (ctx_.cfg.depth && interpolate) {
        for (std::uint32_t c : f.interpolated) boxes[lens_grid_cell_vertex(c)] = depth_box(c);
        for (std::uint32_t c : f.direction) boxes[lens_grid_cell_vertex(c)] = depth_box(c);
    }
    auto cell_box = [&](std::uint32_t c) {
        return ctx_.cfg.depth && interpolate ? boxes[lens_grid_cell_vertex(c)].box : lens_grid_cell_box(grids_[e], f, c);
    };
    std::vector<std::uint32_t>& edge = grid_edge_[e];
    edge.clear();
    if (ctx_.cfg.depth && interpolate) {
        const double W = ctx_.cfg.atlas.width, H = ctx_.cfg.atlas.height;
        auto is_edge = [&](std::uint32_t c) {
            const DepthBox& db = boxes[lens_grid_cell_vertex(c)];
            if (db.hi - db.lo <= 0) return false;
            eye_off = db.across;
            const Vec2 d = uv_move(db.box, angle_at(db.hi) - angle_at(db.lo));
            return d.x() * W > kDepthVertexMaxErrorTexels || d.y() * H > kDepthVertexMaxErrorTexels;
        };
        const auto mid = std::stable_partition(f.interpolated.begin(), f.interpolated.end(), [&](std::uint32_t c) { return !is_edge(c); });
        edge.assign(mid, f.interpolated.end());
        f.interpolated.erase(mid, f.interpolated.end());
        // The edge cells' corners get their parallax polynomials (the only vertices whose
        // pixels look their depth up).
        if (!edge.empty()) {
            const ParallaxFit fit(ctx_.cfg.sphere_radius_m, ctx_.cfg.depth_near_m);
            std::vector<float>& coeffs = grid_depth_[e];
            coeffs.assign(8 * f.vertices.size(), 0.0f);
            std::vector<std::uint8_t>& done = grid_depth_done_[e];
            done.assign(f.vertices.size(), 0);
            const int stride = grids_[e].stride();
            for (std::uint32_t c : edge) {
                const std::uint32_t k = lens_grid_cell_vertex(c), n = std::uint32_t(lens_grid_cell_span(c)), m = n * std::uint32_t(stride);
                for (std::uint32_t q : {k, k + n, k + m, k + m + n})
                    if (!done[q]) {
                        fit.coefficients(origin, grids_[e].vertex_direction(int(q)), &coeffs[8 * q]);
                        done[q] = 1;
                    }
            }
            std::memcpy(gs.depth.mapped() + e * eye_vertices * 8 * sizeof(float), coeffs.data(), coeffs.size() * sizeof(float));
        }
    }
    if (test_unseen || test_covered)
        for (std::uint32_t c : f.interpolated) {
            const LensGridBox b = cell_box(c);
            flags[lens_grid_cell_vertex(c)] =
                std::uint8_t((!test_unseen || cell_may_see_content(b, false, s.coverage) ? kMaySee : 0) |
                             (test_covered && s.full.all(b.u0, b.u1, b.v0, b.v1) ? kCovered : 0));
        }
    auto has = [&](std::uint8_t flag) {
        return [&flags, flag](std::uint32_t c) { return (flags[lens_grid_cell_vertex(c)] & flag) != 0; };
    };
    // Cells that look only at never-filled atlas to the back of their lists, drawn
    // without lookups.
    const std::size_t interp_seen =
        test_unseen ? std::size_t(std::partition(f.interpolated.begin(), f.interpolated.end(), has(kMaySee)) -
                                  f.interpolated.begin())
                    : f.interpolated.size();
    const std::size_t dir_seen =
        test_unseen ? std::size_t(std::partition(f.direction.begin(), f.direction.end(),
                                                 [&](std::uint32_t c) {
                                                     return cell_may_see_content(cell_box(c), true, s.coverage);
                                                 }) -
                                  f.direction.begin())
                    : f.direction.size();
    job.seen = {interp_seen, dir_seen};
    // Of the cells that may see content, those that may hold an outline pixel first
    // (none without a newest frame).
    job.outline_cells = outline ? interp_seen : 0;
    if (outline && interpolate && ctx_.cfg.outline_only_near_border) {
        const int stride = grids_[e].stride();
        job.outline_cells = std::size_t(
            std::partition(f.interpolated.begin(), f.interpolated.begin() + std::ptrdiff_t(interp_seen),
                           [&](std::uint32_t c) {
                               const std::uint32_t k = lens_grid_cell_vertex(c);
                               const std::uint32_t n = std::uint32_t(lens_grid_cell_span(c)), m = n * std::uint32_t(stride);
                               return (grid_outline[k] & grid_outline[k + n] & grid_outline[k + m] & grid_outline[k + m + n]) == 0;
                           }) -
            f.interpolated.begin());
    }
    // Within each of those two groups, the cells whose lookups all read fully covered atlas
    // first: drawn without the unseen grid's blend.
    job.covered = {0, 0};
    if (test_covered) {
        const auto begin = f.interpolated.begin(), mid = begin + std::ptrdiff_t(job.outline_cells),
                   end = begin + std::ptrdiff_t(interp_seen);
        job.covered = {std::size_t(std::partition(begin, mid, has(kCovered)) - begin),
                       std::size_t(std::partition(mid, end, has(kCovered)) - mid)};
    }
    // Within each group the quadratic blocks first: only they pay for the bend per pixel.
    const std::size_t ends[5] = {job.covered.first, job.outline_cells, job.outline_cells + job.covered.second,
                                 interp_seen, f.interpolated.size()};
    job.quadratic = {};
    for (int g = 0; g < 5; ++g) {
        const auto first = f.interpolated.begin() + std::ptrdiff_t(g == 0 ? 0 : ends[g - 1]);
        job.quadratic[std::size_t(g)] = std::size_t(
            std::partition(first, f.interpolated.begin() + std::ptrdiff_t(ends[g]), lens_grid_cell_quadratic) - first);
    }
}

// Direct mode's grid for one eye this frame: the fixed vertices and camera buffer into the
// slot; as "interpolated" the inside cells (those that may hold the outline first) and then
// the outside cells (drawn as unseen), as "direction" the border cells, which join the
// outside cells the outline may reach (those that cannot interpolate their camera pixels
// join the exact ones). Without a newest frame the whole viewport per pixel (unseen).
void StereoPass::prepare_direct_eye_grid(int e, EyeGridJob& job) {
    const DirectLensGrid& d = direct_grids_[e];
    LensGridFrame& f = grid_frames_[e];
    f.interpolated.clear();
    f.direction.clear();
    f.exact.clear();
    job.seen = {0, 0};
    job.outline_cells = 0;
    job.covered = {0, 0};  // (its inside cells have no unseen grid to skip)
    job.quadratic = {};
    if (ctx_.eyes[e].newest_slot < 0) {
        f.exact.assign(1, 0x80000000u);  // lens_grid.vert.glsl's kWholeViewport
        return;
    }
    GridSlot& gs = *job.slot;
    std::memcpy(gs.vertices.mapped() + e * job.eye_vertices * sizeof(LensGridVertex), d.vertices.data(),
                d.vertices.size() * sizeof(LensGridVertex));
    std::memcpy(gs.camera.mapped() + e * job.eye_vertices * 4 * sizeof(float), d.camera.data(),
                d.camera.size() * sizeof(float));
    // Within the outline's width (plus the interpolation's slack) of the border.
    const double reach = job.outline_px + kOutlineSlackPx;
    auto near = [&](float clearance) { return job.outline && clearance <= reach; };
    for (std::size_t n = 0; n < d.inside.size(); ++n)
        if (near(d.inside_clearance_px[n])) f.interpolated.push_back(d.inside[n]);
    job.outline_cells = f.interpolated.size();
    for (std::size_t n = 0; n < d.inside.size(); ++n)
        if (!near(d.inside_clearance_px[n])) f.interpolated.push_back(d.inside[n]);
    job.seen.first = f.interpolated.size();
    f.direction = d.border;
    f.exact = d.exact;
    for (std::size_t n = 0; n < d.outside.size(); ++n) {
        if (!near(d.outside_clearance_px[n]))
            f.interpolated.push_back(d.outside[n]);
        else
            (d.outside_interpolates[n] ? f.direction : f.exact).push_back(d.outside[n]);
    }
    job.seen.second = f.direction.size();
}

void StereoPass::draw(const ViewParams& v, const gl::VertexArray& no_attributes, const std::function<void()>& bind_target) {
    const bool direct = v.mode == ViewMode::Direct;
    const bool footprint = (v.overlays & kOverlayFootprint) != 0;
    ProgramVariant variant{direct, ctx_.hmd.has_aberration(), footprint, (v.overlays & kOverlayAgeTint) != 0};
    variant.depth = ctx_.cfg.depth && !direct;
    const gl::Program& exact_prog = ctx_.program(stereo_program_key(variant));
    // Not in direct mode: that draws the newest frame, not the atlas, through its own grid.
    const bool interpolate = ctx_.cfg.stereo_path == StereoPath::LensGrid && !direct;
    const bool direct_grid = direct && ctx_.cfg.direct_lens_grid;
    // Interpolated cells by group, in prepare_eye_grid's order: covered with the outline,
    // with the outline, covered without it, plain (seen cells that cannot hold the
    // outline), unseen; each for linear cells and blocks [0] and quadratic blocks [1]
    // (drawn first in each group).
    enum Group { kCoveredOutline, kOutline, kCoveredPlain, kPlain, kUnseen };
    std::array<std::array<const gl::Program*, 5>, 2> interp_progs{};
    const gl::Program* direction_prog = nullptr;
    const gl::Program* direction_unseen_prog = nullptr;
    const gl::Program* edge_prog = nullptr;  // depth's edge cells
    if (interpolate) {
        variant.lookup = ProgramVariant::Lookup::Coordinates;
        if (variant.depth) {
            ProgramVariant g = variant;
            g.quadratic = ctx_.cfg.lens_grid_quadratic;  // (its linear cells draw the same with it)
            g.depth_edge = true;
            edge_prog = &ctx_.program(stereo_program_key(g));
        }
        for (bool quadratic : {false, true}) {
            if (quadratic && !ctx_.cfg.lens_grid_quadratic) break;
            auto& progs = interp_progs[quadratic ? 1 : 0];
            // This view's variant as one group draws it.
            auto group = [&](bool outline, bool covered, bool unseen) {
                ProgramVariant g = variant;
                g.quadratic = quadratic;
                g.footprint = variant.footprint && outline;
                g.covered = covered;
                g.unseen = unseen;
                return &ctx_.program(stereo_program_key(g));
            };
            progs[kOutline] = group(true, false, false);
            progs[kPlain] = group(false, false, false);
            if (ctx_.cfg.skip_covered_blend) {
                progs[kCoveredOutline] = group(true, true, false);
                progs[kCoveredPlain] = group(false, true, false);
            }
            if (ctx_.cfg.skip_unseen_cells) progs[kUnseen] = group(true, false, true);
        }
        variant.lookup = ProgramVariant::Lookup::Directions;
        direction_prog = &ctx_.program(stereo_program_key(variant));
        if (ctx_.cfg.skip_unseen_cells) {
            variant.unseen = true;
            direction_unseen_prog = &ctx_.program(stereo_program_key(variant));
        }
    } else if (direct_grid) {
        // Inside cells (with and without the outline), outside cells (the unseen grid alone)
        // and border cells in the slots of the panoramic pass's interpolated, unseen and
        // direction cells (prepare_direct_eye_grid).
        ProgramVariant cells = variant;
        cells.lookup = ProgramVariant::Lookup::Coordinates;
        interp_progs[0][kOutline] = &ctx_.program(stereo_program_key(cells));
        cells.border = true;
        direction_prog = &ctx_.program(stereo_program_key(cells));
        cells.border = false;
        cells.footprint = false;
        interp_progs[0][kPlain] = &ctx_.program(stereo_program_key(cells));
        cells.unseen = true;
        interp_progs[0][kUnseen] = &ctx_.program(stereo_program_key(cells));
    }
    const Mat3 R_world_hmd = rotation_from_ypr(v.hmd);

    // A lens-grid buffer set the GPU has finished with (three in turn: never waits in a
    // display loop that runs at most two frames ahead).
    GridSlot& gs = grid_slots_[grid_next_];
    grid_next_ = (grid_next_ + 1) % int(grid_slots_.size());
    if (!gs.fence.signalled()) {
        ++ctx_.stats.grid_waits;
        gs.fence.wait(std::int64_t(1'000'000'000));
    }
    const std::size_t eye_vertices = std::size_t(grids_[0].stride()) * (grids_[0].rows() + 1);
    // Per eye: interpolated coordinates, interpolated directions, per pixel.
    struct Batch {
        const gl::Program* prog = nullptr;
        int first = 0, count = 0;
    };
    constexpr int kBatchesPerEye = 14;
    std::array<std::array<Batch, kBatchesPerEye>, 2> batches{};
    std::uint32_t* cells = reinterpret_cast<std::uint32_t*>(gs.cells.mapped());
    std::size_t n_cells = 0;
    ctx_.stats.grid_cells_interpolated = ctx_.stats.grid_cells_direction = ctx_.stats.grid_cells_exact = 0;
    ctx_.stats.grid_cells_drawn = ctx_.stats.grid_cells_unseen = ctx_.stats.grid_cells_outline = ctx_.stats.grid_cells_covered = 0;
    ctx_.stats.grid_cells_depth_edge = 0;

    std::vector<std::uint8_t>& ubo = eye_ubo_staging_;
    for (int e = 0; e < 2; ++e) {
        const EyeAtlas& s = ctx_.eyes[e];
        const CameraModel& cam = ctx_.cameras[e];
        const Mat3 R_calib = rotation_from_ypr(ctx_.hmd.eye_calibration[e]);
        EyePassBlock b{};
        // Direct mode: the view is head-locked (no HMD rotation) and the newest frame is
        // placed as if the head were at rest, so it is drawn straight in front of the eye.
        const Mat3 R_world_view = direct ? R_calib : Mat3(R_world_hmd * R_calib);
        store_mat3(R_world_view, b.R_world_view);
        // The eye where the robot's camera would be with its head at the operator's pose and
        // position (the view follows the robot's stereo baseline, docs/depth.md).
        const Vec3 origin = direct ? Vec3::Zero()
                                   : Vec3(R_world_hmd * cam.extrinsics.t_head_eye_m - cam.extrinsics.t_head_eye_m +
                                          v.head_position_m);
        b.eye_origin[0] = float(origin.x());
        b.eye_origin[1] = float(origin.y());
        b.eye_origin[2] = float(origin.z());
        b.eye_origin[3] = float(direct ? 0.0 : ctx_.cfg.sphere_radius_m);
        b.atlas_flags[0] = ctx_.cfg.atlas.width;
        b.atlas_flags[1] = ctx_.cfg.atlas.height;
        store_stamp(v.display_time_ns, b.now);
        b.age[0] = float(v.age_full_tint_s);
        b.age[1] = float(v.age_tint_strength);
        b.age[2] = float(std::clamp(v.grid_spacing_deg, 1.0, 90.0));
        b.age[3] = float(v.outline_px);
        const bool has = s.newest_slot >= 0;
        const PlacedCamera pc = place_camera(cam, direct || !has ? YprDeg{} : s.newest_stamp.head);
        b.newest = make_camera_block(pc, direct ? 0.0 : ctx_.cfg.sphere_radius_m, ctx_.cfg.feather_px, s.r2_limit, has);
        b.lens = make_lens_block(ctx_.hmd, Eye(e));
        b.viewport[0] = float(e * ctx_.hmd.eye_width_px);
        b.viewport[1] = 0;
        b.viewport[2] = float(ctx_.hmd.eye_width_px);
        b.viewport[3] = float(ctx_.hmd.eye_height_px);
        b.grid[0] = grids_[e].stride();
        b.grid[1] = int(e * eye_vertices);
        if (ctx_.cfg.depth) {
            b.depth[0] = float(1.0 / ctx_.cfg.sphere_radius_m);
            b.depth[1] = float(1.0 / ctx_.cfg.depth_near_m);
        }
        std::memcpy(ubo.data() + e * eye_ubo_stride_, &b, sizeof(b));

        eye_jobs_[e] = {R_world_view, origin, pc, footprint && has, interpolate, v.outline_px, &gs, eye_vertices, {0, 0}};
    }
    for (auto& g : grid_edge_) g.clear();  // (refilled by the panoramic grids)
    if (direct_grid) {
        for (int e = 0; e < 2; ++e) prepare_direct_eye_grid(e, eye_jobs_[e]);  // copies and a few partitions
    } else {
        // The eyes' grids side by side: the rasteriser's threads are idle until the draws.
        for_both_eyes([this](int e) { prepare_eye_grid(e, eye_jobs_[e]); });
    }
    for (int e = 0; e < 2; ++e) {
        const LensGridFrame& f = grid_frames_[e];
        const auto [interp_seen, dir_seen] = eye_jobs_[e].seen;
        const std::size_t interp_outline = eye_jobs_[e].outline_cells;
        const auto [covered_outline, covered_plain] = eye_jobs_[e].covered;
        struct Part {
            const std::vector<std::uint32_t>* list;
            std::size_t first, count;
            const gl::Program* prog;
        };
        // The interpolated cells' five groups, each its quadratic blocks first.
        const std::size_t group_end[5] = {covered_outline, interp_outline, interp_outline + covered_plain, interp_seen,
                                          f.interpolated.size()};
        std::array<Part, kBatchesPerEye> parts;
        for (int g = 0; g < 5; ++g) {
            const std::size_t begin = g == 0 ? 0 : group_end[g - 1], q = eye_jobs_[e].quadratic[g];
            parts[2 * g] = {&f.interpolated, begin, q, interp_progs[1][g]};
            parts[2 * g + 1] = {&f.interpolated, begin + q, group_end[g] - begin - q, interp_progs[0][g]};
        }
        parts[10] = {&f.direction, 0, dir_seen, direction_prog};
        parts[11] = {&f.direction, dir_seen, f.direction.size() - dir_seen, direction_unseen_prog};
        parts[12] = {&f.exact, 0, f.exact.size(), &exact_prog};
        parts[13] = {&grid_edge_[e], 0, edge_prog ? grid_edge_[e].size() : 0, edge_prog};
        for (int i = 0; i < kBatchesPerEye; ++i) {
            batches[e][i] = {parts[i].prog, int(n_cells), int(parts[i].count)};
            if (parts[i].count > 0)  // (an empty list's data() may be null, which memcpy must not get)
                std::memcpy(cells + n_cells, parts[i].list->data() + parts[i].first, parts[i].count * sizeof(std::uint32_t));
            n_cells += parts[i].count;
        }
        for (std::size_t i = interp_seen; i < f.interpolated.size(); ++i)
            ctx_.stats.grid_cells_unseen += std::uint32_t(lens_grid_cell_span(f.interpolated[i]) * lens_grid_cell_span(f.interpolated[i]));
        ctx_.stats.grid_cells_unseen += std::uint32_t(f.direction.size() - dir_seen);
        ctx_.stats.grid_cells_covered += std::uint32_t(covered_outline + covered_plain);
        std::uint32_t interpolated = 0;
        for (std::uint32_t c : f.interpolated) interpolated += std::uint32_t(lens_grid_cell_span(c) * lens_grid_cell_span(c));
        for (std::uint32_t c : grid_edge_[e]) interpolated += std::uint32_t(lens_grid_cell_span(c) * lens_grid_cell_span(c));
        ctx_.stats.grid_cells_depth_edge += std::uint32_t(grid_edge_[e].size());
        // (Direct mode's border cells, drawn in the direction cells' slot, interpolate.)
        if (direct_grid) interpolated += std::uint32_t(f.direction.size());
        ctx_.stats.grid_cells_interpolated += interpolated;
        ctx_.stats.grid_cells_direction += direct_grid ? 0u : std::uint32_t(f.direction.size());
        ctx_.stats.grid_cells_exact += std::uint32_t(grids_[e].cell_count()) - interpolated -
                                   (direct_grid ? 0u : std::uint32_t(f.direction.size()));
        const std::size_t drawn = f.interpolated.size() + f.direction.size() + f.exact.size() + grid_edge_[e].size();
        ctx_.stats.grid_cells_drawn += std::uint32_t(drawn);
        // Cells drawn with an outline variant: all but the plain ones (and direct mode's
        // outside cells, drawn without it where it cannot reach).
        if (footprint)
            ctx_.stats.grid_cells_outline += std::uint32_t(drawn - (interp_seen - interp_outline) -
                                                       (direct_grid ? f.interpolated.size() - interp_seen : 0));
    }
    eye_ubo_.write(0, ubo.data(), ubo.size());

    bind_target();
    // Every pixel is drawn below, but llvmpipe's fragment code reads the colour buffer for
    // each 4x4 block before its masked store; cleared first, in the same tile pass, those
    // reads hit the cache instead of missing: 1.4-3.1 ms less per DK2 frame (paired).
    gl::clear_color(0, 0, 0, 1);
    gs.vertices.bind_storage(BINDING_GRID_VERTICES);
    gs.cells.bind_storage(BINDING_GRID_CELLS);
    gs.camera.bind_storage(BINDING_GRID_CAMERA);
    if (ctx_.cfg.depth) gs.depth.bind_storage(BINDING_GRID_DEPTH);
    for (int e = 0; e < 2; ++e) {
        const EyeAtlas& s = ctx_.eyes[e];
        if (ctx_.cfg.depth) s.atlas_depth.bind_sampler(BINDING_STEREO_ATLAS_DEPTH);
        gl::viewport(e * ctx_.hmd.eye_width_px, 0, ctx_.hmd.eye_width_px, ctx_.hmd.eye_height_px);
        eye_ubo_.bind_uniform_range(BINDING_EYE_PASS_BLOCK, e * eye_ubo_stride_, sizeof(EyePassBlock));
        s.atlas_color.bind_sampler(BINDING_STEREO_ATLAS_COLOR);
        s.atlas_stamp.bind_sampler(BINDING_STEREO_ATLAS_STAMP);
        s.slots[std::max(s.newest_slot, 0)].texture.bind_sampler(BINDING_STEREO_NEWEST_FRAME);
        for (const Batch& b : batches[e])
            if (b.count > 0) {
                b.prog->use();
                no_attributes.draw_triangles(6 * b.first, 6 * b.count);
            }
    }
    gs.fence.insert();
}

void StereoPass::warm_up(bool fresh_buffers, const gl::VertexArray& no_attributes) {
    // Fresh grid buffers (at construction and after set_hmd) get a zeroed first cell and
    // vertex to read; later (a new target) slot 0 holds an earlier frame's, which a frame
    // in flight may still be drawing from, so it is read as it is, never written or waited for.
    const GridSlot& gs = grid_slots_[0];
    if (fresh_buffers) {
        std::memset(gs.cells.mapped(), 0, sizeof(std::uint32_t));
        std::memset(gs.vertices.mapped(), 0, sizeof(LensGridVertex));
        const std::vector<std::uint8_t> zeros(eye_ubo_stride_, 0);
        eye_ubo_.write(0, zeros.data(), zeros.size());
    }
    const EyeAtlas& s = ctx_.eyes[0];
    eye_ubo_.bind_uniform_range(BINDING_EYE_PASS_BLOCK, 0, sizeof(EyePassBlock));
    s.atlas_color.bind_sampler(BINDING_STEREO_ATLAS_COLOR);
    s.atlas_stamp.bind_sampler(BINDING_STEREO_ATLAS_STAMP);
    s.slots[0].texture.bind_sampler(BINDING_STEREO_NEWEST_FRAME);
    gs.vertices.bind_storage(BINDING_GRID_VERTICES);
    gs.cells.bind_storage(BINDING_GRID_CELLS);
    gs.camera.bind_storage(BINDING_GRID_CAMERA);
    if (ctx_.cfg.depth) {
        if (fresh_buffers) std::memset(gs.depth.mapped(), 0, 8 * sizeof(float));
        gs.depth.bind_storage(BINDING_GRID_DEPTH);
        s.atlas_depth.bind_sampler(BINDING_STEREO_ATLAS_DEPTH);
    }
    for (const std::string& k : stereo_program_keys()) {
        ctx_.program(k).use();
        no_attributes.draw_triangles(0, 3);
    }
}

}  // namespace panoview::renderer
