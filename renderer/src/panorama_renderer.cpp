#include "panoview/renderer/panorama_renderer.hpp"

#include "bindings.hpp"
#include "panoview/renderer/gl_interop.hpp"
#include "renderer_impl.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstring>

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
constexpr std::int64_t kSlotWaitNs = 200'000'000;
// Direct mode's grid: the largest misplacement of a camera lookup (or of the frame's
// border) its cells may interpolate with, in camera pixels (the panoramic grid's bound is
// 0.25 atlas texels, and the eye cameras have about as many pixels per degree as the 4096
// atlas).
constexpr double kDirectGridMaxErrorPx = 0.25;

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

const char* view_mode_name(ViewMode m) { return m == ViewMode::Panoramic ? "panoramic" : "direct"; }

ViewMode parse_view_mode(const std::string& s) {
    if (s == "panoramic") return ViewMode::Panoramic;
    if (s == "direct") return ViewMode::Direct;
    throw Error("view mode", "unknown mode '" + s + "' (expected panoramic or direct)");
}

const char* stereo_path_name(StereoPath p) {
    return p == StereoPath::LensGrid ? "grid" : p == StereoPath::PerPixel ? "per-pixel" : "auto";
}

StereoPath parse_stereo_path(const std::string& s) {
    for (StereoPath p : {StereoPath::Auto, StereoPath::LensGrid, StereoPath::PerPixel})
        if (s == stereo_path_name(p)) return p;
    throw Error("stereo path", "unknown path '" + s + "' (expected auto, grid or per-pixel)");
}

StereoPath resolve_stereo_path(StereoPath p, bool software_rasteriser) {
    if (p != StereoPath::Auto) return p;
    return software_rasteriser ? StereoPath::LensGrid : StereoPath::PerPixel;
}

std::uint32_t parse_overlays(const std::vector<std::string>& names) {
    std::uint32_t bits = kOverlayNone;
    for (const auto& ov : names) {
        if (ov == "footprint")
            bits |= kOverlayFootprint;
        else if (ov == "age")
            bits |= kOverlayAgeTint;
        else if (ov != "none")
            throw Error("--overlay", "unknown overlay '" + ov + "' (footprint, age, none)");
    }
    return bits;
}

namespace {
// SPIR-V where the driver takes it (ARB_gl_spirv), GLSL source otherwise.
gl::ShaderBackend usable_backend(gl::ShaderBackend wanted) {
    if (wanted == gl::ShaderBackend::Spirv && !gl::query_context_info().spirv) {
        spdlog::warn("renderer: the GL driver lacks ARB_gl_spirv; handing it GLSL source instead");
        return gl::ShaderBackend::Glsl;
    }
    return wanted;
}
}  // namespace

PanoramaRenderer::Impl::Impl(const RendererConfig& cfg, const std::array<CameraModel, 2>& cameras,
                             const HmdProfile& hmd)
    : cfg_(cfg), cameras_(cameras), hmd_(hmd), compiler_(cfg.shader_dir, usable_backend(cfg.shader_backend == ShaderBackend::Glsl ? gl::ShaderBackend::Glsl : gl::ShaderBackend::Spirv)) {
    if (cfg_.atlas.width < 16 || cfg_.atlas.height < 8 || cfg_.atlas.width > 16384 || cfg_.atlas.height > 16384)
        throw Error("renderer", "atlas size " + std::to_string(cfg_.atlas.width) + "x" +
                                    std::to_string(cfg_.atlas.height) + " is outside 16x8..16384x16384");
    if (!std::isfinite(cfg_.sphere_radius_m) || cfg_.sphere_radius_m < 0)
        throw Error("renderer", "sphere radius must be >= 0 (0 = infinitely far)");
    {
        const gl::ContextInfo gl_info = gl::query_context_info();
        const StereoPath asked = cfg_.stereo_path;
        cfg_.stereo_path = resolve_stereo_path(asked, gl_info.software);
        spdlog::info("renderer: stereo pass {}{}", stereo_path_name(cfg_.stereo_path),
                     asked != StereoPath::Auto ? " (as configured)"
                     : gl_info.software         ? " (auto: a software rasteriser, " + gl_info.renderer + ")"
                                                : " (auto: a GPU, " + gl_info.renderer + ")");
    }
    if (cfg_.sphere_radius_m > 0) {
        for (const auto& c : cameras_)
            if (c.extrinsics.t_head_eye_m.norm() * 2 >= cfg_.sphere_radius_m)
                throw Error("renderer", "sphere radius must be at least twice the eye offset");
    }
    if (cfg_.frame_slots < 2 || cfg_.frame_slots > 64) throw Error("renderer", "frame_slots must be 2..64");
    if (cfg_.lens_grid_cell_px < 4 || cfg_.lens_grid_cell_px > 512)
        throw Error("renderer", "lens grid cell size must be 4..512 pixels");
    if (cfg_.lens_grid_threads != 1 && cfg_.lens_grid_threads != 2)
        throw Error("renderer", "lens grid threads must be 1 or 2");
    if (cfg_.lens_grid_merge_levels < 0 || cfg_.lens_grid_merge_levels > kLensGridMaxMergeLevel)
        throw Error("renderer", "lens grid merge levels must be 0.." + std::to_string(kLensGridMaxMergeLevel));
    if (!(cfg_.lens_grid_max_error_texels >= 0) || !std::isfinite(cfg_.lens_grid_max_error_texels))
        throw Error("renderer", "lens grid error bound must be a finite number >= 0");
    hmd_.validate("renderer: hmd profile " + hmd_.name);
    for (int e = 0; e < 2; ++e) {
        const CameraIntrinsics& K = cameras_[e].intrinsics;
        K.validate(std::string("renderer: ") + eye_name(Eye(e)) + " camera");
        EyeAtlas& s = eyes_[e];
        s.atlas_color = gl::Texture2D(cfg_.atlas.width, cfg_.atlas.height, gl::TexFormat::Rgba8);
        s.atlas_color.set_sampling(gl::Filter::Linear, gl::Wrap::RepeatXClampY);
        s.atlas_stamp = gl::Texture2D(cfg_.atlas.width, cfg_.atlas.height, gl::TexFormat::Rg32ui);
        s.coverage = AtlasCoverage(cfg_.atlas);
        s.full = AtlasCoverage(cfg_.atlas);
        const std::size_t bytes = static_cast<std::size_t>(K.width) * K.height * 4;
        for (int i = 0; i < cfg_.frame_slots; ++i) {
            UploadSlot slot{gl::Buffer(bytes, gl::Buffer::Usage::PersistentWrite),
                      gl::Texture2D(K.width, K.height, gl::TexFormat::Rgba8), gl::Fence()};
            slot.texture.set_sampling(gl::Filter::Linear, gl::Wrap::ClampToEdge);
            s.slots.push_back(std::move(slot));
        }
        s.r2_limit = calibrated_r2_limit(K);
    }
    eye_ubo_stride_ = round_up(sizeof(EyePassBlock), gl::uniform_buffer_offset_alignment());
    eye_ubo_ = gl::Buffer(2 * eye_ubo_stride_, gl::Buffer::Usage::Dynamic);
    eye_ubo_staging_.assign(2 * eye_ubo_stride_, 0);
    set_hmd(hmd_);
    clear();
    build_programs();
}

std::vector<std::string> PanoramaRenderer::Impl::stereo_program_keys() const {
    std::vector<std::string> keys;
    for (const ProgramVariant& v :
         stereo_variants(hmd_.has_aberration(), {cfg_.stereo_path == StereoPath::LensGrid, cfg_.skip_unseen_cells,
                                                 cfg_.direct_lens_grid, cfg_.skip_covered_blend, cfg_.lens_grid_quadratic}))
        keys.push_back(stereo_program_key(v));
    return keys;
}

void PanoramaRenderer::Impl::build_programs() {
    // Every variant now: a broken shader is reported at start, and no program is built
    // in the display loop when the operator switches an overlay or the mode.
    program(splice_program_key());
    for (const std::string& k : stereo_program_keys()) program(k);
    program("hud");
    if (cfg_.warm_up_programs) warm_up_draws(true);
}

void PanoramaRenderer::Impl::bind_target() const {
    if (target_ == RenderTarget::Output)
        output_fb_.bind();
    else
        gl::Framebuffer::bind_default();
}

void PanoramaRenderer::Impl::set_render_target(RenderTarget t) {
    if (t == target_) return;
    target_ = t;
    // Its colour format may differ (an X window's is BGRA): llvmpipe compiles a program's
    // draw code per target format, so the new one's first frame would compile it.
    if (cfg_.warm_up_programs && !programs_.empty()) warm_up_draws(false);
}

void PanoramaRenderer::Impl::warm_up_draws(bool fresh_buffers) {
    // Some of a program's code a driver compiles only at its first draw, for that draw's
    // state (on llvmpipe a first frame without this takes 3.5 times as long): draw each once as render() will,
    // with an empty scissor, so nothing reaches the target. Fresh grid buffers (at
    // construction and after set_hmd) get a zeroed first cell and vertex to read; later
    // (a new target) slot 0 holds an earlier frame's, which a frame in flight may still
    // be drawing from, so it is read as it is, never written or waited for.
    const GridSlot& gs = grid_slots_[0];
    if (fresh_buffers) {
        std::memset(gs.cells.mapped(), 0, sizeof(std::uint32_t));
        std::memset(gs.vertices.mapped(), 0, sizeof(LensGridVertex));
        const std::vector<std::uint8_t> zeros(eye_ubo_stride_, 0);
        eye_ubo_.write(0, zeros.data(), zeros.size());
    }
    const EyeAtlas& s = eyes_[0];
    bind_target();
    gl::viewport(0, 0, hmd_.eye_width_px, hmd_.eye_height_px);
    gl::scissor(true, 0, 0, 0, 0);
    eye_ubo_.bind_uniform_range(BINDING_EYE_PASS_BLOCK, 0, sizeof(EyePassBlock));
    s.atlas_color.bind_sampler(BINDING_STEREO_ATLAS_COLOR);
    s.atlas_stamp.bind_sampler(BINDING_STEREO_ATLAS_STAMP);
    s.slots[0].texture.bind_sampler(BINDING_STEREO_NEWEST_FRAME);
    gs.vertices.bind_storage(BINDING_GRID_VERTICES);
    gs.cells.bind_storage(BINDING_GRID_CELLS);
    gs.camera.bind_storage(BINDING_GRID_CAMERA);
    for (const std::string& k : stereo_program_keys()) {
        program(k).use();
        no_attributes_.draw_triangles(0, 3);
    }
    status_panel_.warm_up(program("hud"), s.slots[0].texture, no_attributes_);  // an RGBA8 stand-in for its texture
    gl::scissor(false);
    gl::Framebuffer::bind_default();
    gl::flush();
    gl::check("renderer: warming up the programs");
}

PanoramaRenderer::Impl::~Impl() = default;

void PanoramaRenderer::Impl::for_both_eyes(const std::function<void(int)>& f) {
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

void PanoramaRenderer::Impl::set_hmd(const HmdProfile& hmd) {
    hmd.validate("renderer: hmd profile " + hmd.name);
    hmd_ = hmd;
    if (output_.width() != hmd_.panel_width_px() || output_.height() != hmd_.panel_height_px()) {
        output_ = gl::Texture2D(hmd_.panel_width_px(), hmd_.panel_height_px(), gl::TexFormat::Rgba8);
        output_fb_ = gl::Framebuffer(output_);
    }
    build_lens_grids();
    if (!programs_.empty()) build_programs();  // after construction: the new HMD's variants
}

void PanoramaRenderer::Impl::build_lens_grids() {
    if (cfg_.lens_grid_threads == 2 && !worker_) worker_ = std::make_unique<Worker>();
    grids_.clear();
    for (int e = 0; e < 2; ++e) grids_.emplace_back(hmd_, Eye(e), cfg_.lens_grid_cell_px, cfg_.lens_grid_merge_levels,
                                                      cfg_.lens_grid_quadratic);
    if (cfg_.direct_lens_grid) {
        // Direct mode's view is head-locked: its grid is fixed for the HMD and cameras,
        // classified here at every pixel (0.1 s for both eyes side by side on this
        // project's machines), never in the display loop.
        auto build = [this](int e) {
            const PlacedCamera pc = place_camera(cameras_[e], YprDeg{});
            direct_grids_[e] = make_direct_lens_grid(hmd_, Eye(e), cfg_.lens_grid_cell_px,
                                                     rotation_from_ypr(hmd_.eye_calibration[e]), pc, eyes_[e].r2_limit,
                                                     cfg_.atlas, kDirectGridMaxErrorPx, cfg_.lens_grid_max_error_texels);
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
    }
}

void PanoramaRenderer::Impl::clear() {
    for (auto& s : eyes_) {
        s.atlas_color.clear_zero();
        s.atlas_stamp.clear_zero();
        s.coverage.clear();
        s.full.clear();
        s.newest_slot = -1;
        s.newest_stamp = {};
    }
}

const gl::Program& PanoramaRenderer::Impl::program(const std::string& key) {
    auto it = programs_.find(key);
    if (it != programs_.end()) return it->second;
    gl::Program built = compiler_.build(program_sources(key));
    ++stats_.programs_built;
    return programs_.emplace(key, std::move(built)).first->second;
}

void PanoramaRenderer::Impl::reload_shaders() {
    std::map<std::string, gl::Program> fresh;
    for (const auto& [key, prog] : programs_) fresh.emplace(key, compiler_.build(program_sources(key)));
    stats_.programs_built += std::uint32_t(fresh.size());
    programs_ = std::move(fresh);  // only when every program built
}

void PanoramaRenderer::Impl::enable_hot_reload() {
    if (!watcher_) watcher_ = std::make_unique<gl::FileWatcher>();
    watcher_->watch(shader_files());
    spdlog::info("renderer: shader hot reload on ({} files under {})", shader_files().size(), cfg_.shader_dir.string());
}

PanoramaRenderer::ReloadResult PanoramaRenderer::Impl::poll_hot_reload() {
    if (!watcher_) return ReloadResult::Unchanged;
    const auto changed = watcher_->poll();
    if (changed.empty()) return ReloadResult::Unchanged;
    try {
        reload_shaders();
        watcher_->watch(shader_files());  // an edit may have added an include
        shader_error_.clear();
        spdlog::info("renderer: shaders reloaded ({} changed)", changed.size());
        return ReloadResult::Reloaded;
    } catch (const std::exception& e) {
        shader_error_ = e.what();
        spdlog::error("renderer: shader reload failed, keeping the last good programs: {}", shader_error_);
        return ReloadResult::Failed;
    }
}

std::vector<std::filesystem::path> PanoramaRenderer::Impl::shader_files() const {
    auto s = compiler_.files_read();
    s.merge(compiler_.files_absent());  // a new file there would shadow an include
    return {s.begin(), s.end()};
}

std::optional<FrameStamp> PanoramaRenderer::Impl::newest(Eye e) const {
    const EyeAtlas& s = eyes_[int(e)];
    if (s.newest_slot < 0) return std::nullopt;
    return s.newest_stamp;
}

PanoramaRenderer::SpliceMarks PanoramaRenderer::Impl::splice(const StampedFrame& f) {
    const int e = static_cast<int>(f.stamp.eye);
    const std::string where = std::string("splice: ") + (e == 0 || e == 1 ? eye_name(f.stamp.eye) : "?") +
                              " frame " + std::to_string(f.stamp.sequence);
    auto reject = [&](const std::string& why) {
        ++stats_.frames_rejected;
        throw Error(where, why);
    };
    if (e != 0 && e != 1) reject("eye must be left or right");
    if (!f.image || f.image->empty()) reject("frame has no image");
    if (!f.stamp.head.is_finite()) reject("head orientation contains NaN or inf");
    if (f.stamp.capture_time_ns < 0) reject("capture time is negative");
    const CameraModel& cam = cameras_[e];
    const Image& img = *f.image;
    if (img.width != cam.intrinsics.width || img.height != cam.intrinsics.height)
        reject("image is " + std::to_string(img.width) + "x" + std::to_string(img.height) + " but the " +
               eye_name(f.stamp.eye) + " camera is " + std::to_string(cam.intrinsics.width) + "x" +
               std::to_string(cam.intrinsics.height));
    if (img.pixels.size() != img.row_bytes() * img.height) reject("image buffer size does not match its header");

    EyeAtlas& s = eyes_[e];
    // Upload through a persistent-mapped PBO ring; skip the slot showing the newest frame.
    int slot_index = s.next_slot;
    if (slot_index == s.newest_slot) slot_index = (slot_index + 1) % int(s.slots.size());
    s.next_slot = (slot_index + 1) % int(s.slots.size());
    UploadSlot& slot = s.slots[slot_index];
    if (!slot.fence.signalled()) {
        ++stats_.upload_waits;
        if (!slot.fence.wait(kSlotWaitNs)) reject("GPU did not release an upload buffer within 200 ms");
    }
    std::memcpy(slot.pbo.mapped(), img.pixels.data(), img.pixels.size());
    slot.texture.upload_from(slot.pbo, 0, img.format, img.width, img.height);
    SpliceMarks marks;
    marks.uploaded_ns = monotonic_now_ns();

    const PlacedCamera pc = place_camera(cam, f.stamp.head);
    const Footprint footprint =
        splice_pass_.dispatch(program(splice_program_key()), s, slot, pc, f.stamp.capture_time_ns, cfg_, stats_);
    slot.fence.insert();
    marks.spliced_mark = timeline_.mark();
    // Submit now: the GPU starts on the splice while the CPU prepares the next one, and a
    // driver that batches commands until a flush (llvmpipe) stamps the mark when the
    // splice is done rather than after the next frame's draws.
    gl::flush();
    gl::check("splice");
    // Where the frame writes at full weight (its feather inside), the atlas is fully
    // covered from now on, whatever arrives later. After the flush: the GPU splices
    // meanwhile (0.2 ms of CPU per frame here).
    if (cfg_.skip_covered_blend)
        for (const TexelRect& r : footprint) s.full.mark_inside(pc, cfg_.sphere_radius_m, s.r2_limit, cfg_.feather_px, r);
    ++stats_.frames_spliced;
    if (s.newest_slot < 0 || f.stamp.capture_time_ns >= s.newest_stamp.capture_time_ns) {
        s.newest_slot = slot_index;
        s.newest_stamp = f.stamp;
    }
    return marks;
}

// One eye's lens grid for this frame: vertices, the outline's camera pixels and merge
// regions (when the outline is drawn), the cell lists with the cells that look only at
// unseen atlas at the back of theirs; fills the slot's mapped buffers. Returns how many
// interpolated and direction cells (from the front of their lists) may see content.
// Runs on the render thread or the worker, one eye each: touches only that eye's state.
void PanoramaRenderer::Impl::prepare_eye_grid(int e, EyeGridJob& job) {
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
    const EyeAtlas& s = eyes_[e];
    const CameraModel& cam = cameras_[e];
    LensGridFrame& f = grid_frames_[e];
    if (interpolate) {
        grids_[e].update_vertices(R_world_view, origin, cfg_.sphere_radius_m, f);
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
                const auto px = camera_pixel_for_direction(pc, grids_[e].vertex_direction(int(k)), cfg_.sphere_radius_m,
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
        grids_[e].classify(cfg_.atlas, cfg_.lens_grid_max_error_texels, true, f, regions);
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
    const bool test_unseen = cfg_.skip_unseen_cells && interpolate;
    const bool test_covered = cfg_.skip_covered_blend && interpolate && !s.full.empty();
    std::vector<std::uint8_t>& flags = grid_cell_flags_[e];
    flags.resize(f.vertices.size());
    if (test_unseen || test_covered)
        for (std::uint32_t c : f.interpolated) {
            const LensGridBox b = lens_grid_cell_box(grids_[e], f, c);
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
                                                     return cell_may_see_content(lens_grid_cell_box(grids_[e], f, c), true,
                                                                                 s.coverage);
                                                 }) -
                                  f.direction.begin())
                    : f.direction.size();
    job.seen = {interp_seen, dir_seen};
    // Of the cells that may see content, those that may hold an outline pixel first
    // (none without a newest frame).
    job.outline_cells = outline ? interp_seen : 0;
    if (outline && interpolate && cfg_.outline_only_near_border) {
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
void PanoramaRenderer::Impl::prepare_direct_eye_grid(int e, EyeGridJob& job) {
    const DirectLensGrid& d = direct_grids_[e];
    LensGridFrame& f = grid_frames_[e];
    f.interpolated.clear();
    f.direction.clear();
    f.exact.clear();
    job.seen = {0, 0};
    job.outline_cells = 0;
    job.covered = {0, 0};  // (its inside cells have no unseen grid to skip)
    job.quadratic = {};
    if (eyes_[e].newest_slot < 0) {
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

void PanoramaRenderer::Impl::render(const ViewParams& v) {
    if (!v.hmd.is_finite()) throw Error("render", "HMD orientation contains NaN or inf");
    const bool direct = v.mode == ViewMode::Direct;
    const bool footprint = (v.overlays & kOverlayFootprint) != 0;
    ProgramVariant variant{direct, hmd_.has_aberration(), footprint, (v.overlays & kOverlayAgeTint) != 0};
    const gl::Program& exact_prog = program(stereo_program_key(variant));
    // Not in direct mode: that draws the newest frame, not the atlas, through its own grid.
    const bool interpolate = cfg_.stereo_path == StereoPath::LensGrid && !direct;
    const bool direct_grid = direct && cfg_.direct_lens_grid;
    // Interpolated cells by group, in prepare_eye_grid's order: covered with the outline,
    // with the outline, covered without it, plain (seen cells that cannot hold the
    // outline), unseen; each for linear cells and blocks [0] and quadratic blocks [1]
    // (drawn first in each group).
    enum Group { kCoveredOutline, kOutline, kCoveredPlain, kPlain, kUnseen };
    std::array<std::array<const gl::Program*, 5>, 2> interp_progs{};
    const gl::Program* direction_prog = nullptr;
    const gl::Program* direction_unseen_prog = nullptr;
    if (interpolate) {
        variant.lookup = ProgramVariant::Lookup::Coordinates;
        for (bool quadratic : {false, true}) {
            if (quadratic && !cfg_.lens_grid_quadratic) break;
            auto& progs = interp_progs[quadratic ? 1 : 0];
            // This view's variant as one group draws it.
            auto group = [&](bool outline, bool covered, bool unseen) {
                ProgramVariant g = variant;
                g.quadratic = quadratic;
                g.footprint = variant.footprint && outline;
                g.covered = covered;
                g.unseen = unseen;
                return &program(stereo_program_key(g));
            };
            progs[kOutline] = group(true, false, false);
            progs[kPlain] = group(false, false, false);
            if (cfg_.skip_covered_blend) {
                progs[kCoveredOutline] = group(true, true, false);
                progs[kCoveredPlain] = group(false, true, false);
            }
            if (cfg_.skip_unseen_cells) progs[kUnseen] = group(true, false, true);
        }
        variant.lookup = ProgramVariant::Lookup::Directions;
        direction_prog = &program(stereo_program_key(variant));
        if (cfg_.skip_unseen_cells) {
            variant.unseen = true;
            direction_unseen_prog = &program(stereo_program_key(variant));
        }
    } else if (direct_grid) {
        // Inside cells (with and without the outline), outside cells (the unseen grid alone)
        // and border cells in the slots of the panoramic pass's interpolated, unseen and
        // direction cells (prepare_direct_eye_grid).
        ProgramVariant cells = variant;
        cells.lookup = ProgramVariant::Lookup::Coordinates;
        interp_progs[0][kOutline] = &program(stereo_program_key(cells));
        cells.border = true;
        direction_prog = &program(stereo_program_key(cells));
        cells.border = false;
        cells.footprint = false;
        interp_progs[0][kPlain] = &program(stereo_program_key(cells));
        cells.unseen = true;
        interp_progs[0][kUnseen] = &program(stereo_program_key(cells));
    }
    const Mat3 R_world_hmd = rotation_from_ypr(v.hmd);

    // A lens-grid buffer set the GPU has finished with (three in turn: never waits in a
    // display loop that runs at most two frames ahead).
    GridSlot& gs = grid_slots_[grid_next_];
    grid_next_ = (grid_next_ + 1) % int(grid_slots_.size());
    if (!gs.fence.signalled()) {
        ++stats_.grid_waits;
        gs.fence.wait(std::int64_t(1'000'000'000));
    }
    const std::size_t eye_vertices = std::size_t(grids_[0].stride()) * (grids_[0].rows() + 1);
    // Per eye: interpolated coordinates, interpolated directions, per pixel.
    struct Batch {
        const gl::Program* prog = nullptr;
        int first = 0, count = 0;
    };
    constexpr int kBatchesPerEye = 13;
    std::array<std::array<Batch, kBatchesPerEye>, 2> batches{};
    std::uint32_t* cells = reinterpret_cast<std::uint32_t*>(gs.cells.mapped());
    std::size_t n_cells = 0;
    stats_.grid_cells_interpolated = stats_.grid_cells_direction = stats_.grid_cells_exact = 0;
    stats_.grid_cells_drawn = stats_.grid_cells_unseen = stats_.grid_cells_outline = stats_.grid_cells_covered = 0;

    std::vector<std::uint8_t>& ubo = eye_ubo_staging_;
    for (int e = 0; e < 2; ++e) {
        const EyeAtlas& s = eyes_[e];
        const CameraModel& cam = cameras_[e];
        const Mat3 R_calib = rotation_from_ypr(hmd_.eye_calibration[e]);
        EyePassBlock b{};
        // Direct mode: the view is head-locked (no HMD rotation) and the newest frame is
        // placed as if the head were at rest, so it is drawn straight in front of the eye.
        const Mat3 R_world_view = direct ? R_calib : Mat3(R_world_hmd * R_calib);
        store_mat3(R_world_view, b.R_world_view);
        const Vec3 origin = direct ? Vec3::Zero()
                                   : Vec3(R_world_hmd * cam.extrinsics.t_head_eye_m - cam.extrinsics.t_head_eye_m);
        b.eye_origin[0] = float(origin.x());
        b.eye_origin[1] = float(origin.y());
        b.eye_origin[2] = float(origin.z());
        b.eye_origin[3] = float(direct ? 0.0 : cfg_.sphere_radius_m);
        b.atlas_flags[0] = cfg_.atlas.width;
        b.atlas_flags[1] = cfg_.atlas.height;
        store_stamp(v.display_time_ns, b.now);
        b.age[0] = float(v.age_full_tint_s);
        b.age[1] = float(v.age_tint_strength);
        b.age[2] = float(std::clamp(v.grid_spacing_deg, 1.0, 90.0));
        b.age[3] = float(v.outline_px);
        const bool has = s.newest_slot >= 0;
        const PlacedCamera pc = place_camera(cam, direct || !has ? YprDeg{} : s.newest_stamp.head);
        b.newest = make_camera_block(pc, direct ? 0.0 : cfg_.sphere_radius_m, cfg_.feather_px, s.r2_limit, has);
        b.lens = make_lens_block(hmd_, Eye(e));
        b.viewport[0] = float(e * hmd_.eye_width_px);
        b.viewport[1] = 0;
        b.viewport[2] = float(hmd_.eye_width_px);
        b.viewport[3] = float(hmd_.eye_height_px);
        b.grid[0] = grids_[e].stride();
        b.grid[1] = int(e * eye_vertices);
        std::memcpy(ubo.data() + e * eye_ubo_stride_, &b, sizeof(b));

        eye_jobs_[e] = {R_world_view, origin, pc, footprint && has, interpolate, v.outline_px, &gs, eye_vertices, {0, 0}};
    }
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
        for (int i = 0; i < kBatchesPerEye; ++i) {
            batches[e][i] = {parts[i].prog, int(n_cells), int(parts[i].count)};
            if (parts[i].count > 0)  // (an empty list's data() may be null, which memcpy must not get)
                std::memcpy(cells + n_cells, parts[i].list->data() + parts[i].first, parts[i].count * sizeof(std::uint32_t));
            n_cells += parts[i].count;
        }
        for (std::size_t i = interp_seen; i < f.interpolated.size(); ++i)
            stats_.grid_cells_unseen += std::uint32_t(lens_grid_cell_span(f.interpolated[i]) * lens_grid_cell_span(f.interpolated[i]));
        stats_.grid_cells_unseen += std::uint32_t(f.direction.size() - dir_seen);
        stats_.grid_cells_covered += std::uint32_t(covered_outline + covered_plain);
        std::uint32_t interpolated = 0;
        for (std::uint32_t c : f.interpolated) interpolated += std::uint32_t(lens_grid_cell_span(c) * lens_grid_cell_span(c));
        // (Direct mode's border cells, drawn in the direction cells' slot, interpolate.)
        if (direct_grid) interpolated += std::uint32_t(f.direction.size());
        stats_.grid_cells_interpolated += interpolated;
        stats_.grid_cells_direction += direct_grid ? 0u : std::uint32_t(f.direction.size());
        stats_.grid_cells_exact += std::uint32_t(grids_[e].cell_count()) - interpolated -
                                   (direct_grid ? 0u : std::uint32_t(f.direction.size()));
        const std::size_t drawn = f.interpolated.size() + f.direction.size() + f.exact.size();
        stats_.grid_cells_drawn += std::uint32_t(drawn);
        // Cells drawn with an outline variant: all but the plain ones (and direct mode's
        // outside cells, drawn without it where it cannot reach).
        if (footprint)
            stats_.grid_cells_outline += std::uint32_t(drawn - (interp_seen - interp_outline) -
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
    for (int e = 0; e < 2; ++e) {
        const EyeAtlas& s = eyes_[e];
        gl::viewport(e * hmd_.eye_width_px, 0, hmd_.eye_width_px, hmd_.eye_height_px);
        eye_ubo_.bind_uniform_range(BINDING_EYE_PASS_BLOCK, e * eye_ubo_stride_, sizeof(EyePassBlock));
        s.atlas_color.bind_sampler(BINDING_STEREO_ATLAS_COLOR);
        s.atlas_stamp.bind_sampler(BINDING_STEREO_ATLAS_STAMP);
        s.slots[std::max(s.newest_slot, 0)].texture.bind_sampler(BINDING_STEREO_NEWEST_FRAME);
        for (const Batch& b : batches[e])
            if (b.count > 0) {
                b.prog->use();
                no_attributes_.draw_triangles(6 * b.first, 6 * b.count);
            }
    }
    gs.fence.insert();
    if (status_panel_.on()) status_panel_.draw(program("hud"), hmd_, no_attributes_);
    gl::Framebuffer::bind_default();
    gl::check("render");
}

void PanoramaRenderer::Impl::set_hud(const Image& img) { status_panel_.set(img); }

Image PanoramaRenderer::Impl::read_output() const {
    Image img = target_ == RenderTarget::Output ? output_.read_rgba8()
                                                : gl::read_back_buffer(output_.width(), output_.height());
    flip_rows(img);  // GL's framebuffer rows run bottom-up; images are top row first
    return img;
}

bool PanoramaRenderer::Impl::start_output_readback(std::uint64_t tag) {
    if (!readback_ || readback_->width() != output_.width() || readback_->height() != output_.height()) {
        if (readback_ && readback_->in_flight() > 0) return false;  // the HMD changed: collect the old size first
        readback_ = std::make_unique<gl::AsyncReadback>(output_.width(), output_.height());
    }
    return target_ == RenderTarget::Output ? readback_->start(output_, tag) : readback_->start_from_back_buffer(tag);
}


Image PanoramaRenderer::Impl::read_atlas(Eye eye) const { return eyes_[int(eye)].atlas_color.read_rgba8(); }

std::vector<std::uint32_t> PanoramaRenderer::Impl::read_atlas_stamps(Eye eye) const {
    return eyes_[int(eye)].atlas_stamp.read_rg32ui();
}

ShaderBackend parse_shader_backend(const std::string& s) {
    return gl::parse_backend(s) == gl::ShaderBackend::Glsl ? ShaderBackend::Glsl : ShaderBackend::Spirv;
}

// ---- PanoramaRenderer: the public face, forwarding to its insides -------------------------

PanoramaRenderer::PanoramaRenderer(const RendererConfig& cfg, const std::array<CameraModel, 2>& cameras,
                                   const HmdProfile& hmd)
    : impl_(std::make_unique<Impl>(cfg, cameras, hmd)) {}
PanoramaRenderer::~PanoramaRenderer() = default;

PanoramaRenderer::SpliceMarks PanoramaRenderer::splice(const StampedFrame& frame) { return impl_->splice(frame); }
std::uint64_t PanoramaRenderer::mark_gpu() { return impl_->timeline_.mark(); }
std::optional<TimeNs> PanoramaRenderer::gpu_time(std::uint64_t mark) { return impl_->timeline_.time_ns(mark); }
bool PanoramaRenderer::gpu_mark_pending(std::uint64_t mark) const { return impl_->timeline_.pending(mark); }
void PanoramaRenderer::wait_idle() const { gl::finish(); }
void PanoramaRenderer::render(const ViewParams& view) { impl_->render(view); }
void PanoramaRenderer::clear() { impl_->clear(); }
void PanoramaRenderer::reload_shaders() { impl_->reload_shaders(); }
std::vector<std::filesystem::path> PanoramaRenderer::shader_files() const { return impl_->shader_files(); }
void PanoramaRenderer::enable_hot_reload() { impl_->enable_hot_reload(); }
PanoramaRenderer::ReloadResult PanoramaRenderer::poll_hot_reload() { return impl_->poll_hot_reload(); }
const std::string& PanoramaRenderer::shader_error() const { return impl_->shader_error_; }
void PanoramaRenderer::set_hmd(const HmdProfile& hmd) { impl_->set_hmd(hmd); }
void PanoramaRenderer::set_hud(const Image& rgba) { impl_->set_hud(rgba); }
void PanoramaRenderer::set_render_target(RenderTarget t) { impl_->set_render_target(t); }
RenderTarget PanoramaRenderer::render_target() const { return impl_->target_; }
bool PanoramaRenderer::start_output_readback(std::uint64_t tag) { return impl_->start_output_readback(tag); }
std::optional<OutputPicture> PanoramaRenderer::poll_output_readback() {
    if (!impl_->readback_) return std::nullopt;
    auto done = impl_->readback_->poll();
    if (!done) return std::nullopt;
    return OutputPicture{done->tag, std::move(done->image)};
}
std::vector<OutputPicture> PanoramaRenderer::drain_output_readbacks() {
    std::vector<OutputPicture> out;
    if (!impl_->readback_) return out;
    for (auto& d : impl_->readback_->drain()) out.push_back({d.tag, std::move(d.image)});
    return out;
}
Image PanoramaRenderer::read_output() const { return impl_->read_output(); }
Image PanoramaRenderer::read_atlas(Eye eye) const { return impl_->read_atlas(eye); }
std::vector<std::uint32_t> PanoramaRenderer::read_atlas_stamps(Eye eye) const { return impl_->read_atlas_stamps(eye); }
const RendererConfig& PanoramaRenderer::config() const { return impl_->cfg_; }
const HmdProfile& PanoramaRenderer::hmd() const { return impl_->hmd_; }
const CameraModel& PanoramaRenderer::camera(Eye e) const { return impl_->cameras_[int(e)]; }
const RendererStats& PanoramaRenderer::stats() const { return impl_->stats_; }
std::optional<FrameStamp> PanoramaRenderer::newest(Eye e) const { return impl_->newest(e); }

const gl::Texture2D& GlAccess::output(const PanoramaRenderer& r) { return r.impl_->output_; }

}  // namespace panoview::renderer
