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

constexpr std::int64_t kSlotWaitNs = 200'000'000;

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
    : cfg_(cfg), cameras_(cameras), hmd_(hmd), compiler_(cfg.shader_dir, usable_backend(cfg.shader_backend == ShaderBackend::Glsl ? gl::ShaderBackend::Glsl : gl::ShaderBackend::Spirv)),
      stereo_({cfg_, cameras_, hmd_, eyes_, stats_, [this](const std::string& key) -> const gl::Program& { return program(key); }}) {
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
    if (cfg_.depth) {
        if (!(cfg_.sphere_radius_m > 0)) throw Error("renderer", "depth needs a sphere radius > 0 (its texels' fallback)");
        if (!(cfg_.depth_near_m > 0) || !(cfg_.depth_near_m * 2 <= cfg_.sphere_radius_m))
            throw Error("renderer", "depth's nearest trusted range must be in (0, half the sphere radius]");
        const int f = cfg_.depth_atlas_downscale;
        if ((f != 1 && f != 2 && f != 4) || cfg_.atlas.width % f || cfg_.atlas.height % f)
            throw Error("renderer", "the depth atlas's downscale must be 1, 2 or 4 and divide the atlas size");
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
        if (cfg_.depth) {
            // Half floats: 1/m from 1/65 km to 1/0.25 m with 11 bits of precision, linearly
            // filtered by the stereo pass (an edge's blend is a surface between the two).
            const int f = cfg_.depth_atlas_downscale;
            s.atlas_depth = gl::Texture2D(cfg_.atlas.width / f, cfg_.atlas.height / f, gl::TexFormat::R16f);
            s.atlas_depth.set_sampling(gl::Filter::Linear, gl::Wrap::RepeatXClampY);
        }
        s.coverage = AtlasCoverage(cfg_.atlas);
        s.full = AtlasCoverage(cfg_.atlas);
        if (cfg_.depth) s.depth_span = DepthSpanMap(cfg_.atlas, 1.0 / cfg_.sphere_radius_m);
        const std::size_t bytes = static_cast<std::size_t>(K.width) * K.height * 4;
        for (int i = 0; i < cfg_.frame_slots; ++i) {
            UploadSlot slot{gl::Buffer(bytes, gl::Buffer::Usage::PersistentWrite),
                      gl::Texture2D(K.width, K.height, gl::TexFormat::Rgba8), gl::Texture2D(), gl::Fence()};
            slot.texture.set_sampling(gl::Filter::Linear, gl::Wrap::ClampToEdge);
            // A range image's texture is made at its size when one comes; until then an
            // unknown 1x1 one is bound.
            if (cfg_.depth) slot.depth = gl::Texture2D(1, 1, gl::TexFormat::R16ui);
            s.slots.push_back(std::move(slot));
        }
        s.r2_limit = calibrated_r2_limit(K);
    }
    set_hmd(hmd_);
    clear();
    build_programs();
}


void PanoramaRenderer::Impl::build_programs() {
    // Every variant now: a broken shader is reported at start, and no program is built
    // in the display loop when the operator switches an overlay or the mode.
    program(splice_program_key(cfg_.depth));
    for (const std::string& k : stereo_.stereo_program_keys()) program(k);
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
    // state (on llvmpipe a first frame without this takes 3.5 times as long): draw each
    // once as render() will, with an empty scissor, so nothing reaches the target.
    bind_target();
    gl::viewport(0, 0, hmd_.eye_width_px, hmd_.eye_height_px);
    gl::scissor(true, 0, 0, 0, 0);
    stereo_.warm_up(fresh_buffers, no_attributes_);
    status_panel_.warm_up(program("hud"), eyes_[0].slots[0].texture, no_attributes_);  // an RGBA8 stand-in for its texture
    gl::scissor(false);
    gl::Framebuffer::bind_default();
    gl::flush();
    gl::check("renderer: warming up the programs");
}

PanoramaRenderer::Impl::~Impl() = default;


void PanoramaRenderer::Impl::set_hmd(const HmdProfile& hmd) {
    hmd.validate("renderer: hmd profile " + hmd.name);
    hmd_ = hmd;
    if (output_.width() != hmd_.panel_width_px() || output_.height() != hmd_.panel_height_px()) {
        output_ = gl::Texture2D(hmd_.panel_width_px(), hmd_.panel_height_px(), gl::TexFormat::Rgba8);
        output_fb_ = gl::Framebuffer(output_);
    }
    stereo_.set_hmd();
    if (!programs_.empty()) build_programs();  // after construction: the new HMD's variants
}


void PanoramaRenderer::Impl::clear() {
    for (auto& s : eyes_) {
        s.atlas_color.clear_zero();
        s.atlas_stamp.clear_zero();
        if (cfg_.depth) s.atlas_depth.clear_float(float(1.0 / cfg_.sphere_radius_m));  // the sphere everywhere
        s.coverage.clear();
        s.full.clear();
        s.depth_span.clear();
        s.newest_slot = -1;
        s.newest_stamp = {};
        s.changes.assign(1, TexelRect{0, 0, cfg_.atlas.width, cfg_.atlas.height});
    }
}

void PanoramaRenderer::Impl::note_change(EyeAtlas& s, const TexelRect& r) {
    // A reader that lags (or none) must not grow this without bound: past a few dozen
    // rectangles, their union is cheaper to copy than to track.
    constexpr std::size_t kMaxRects = 32;
    s.changes.push_back(r);
    if (s.changes.size() > kMaxRects) s.changes.assign(1, bounding_rect(s.changes));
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
    // A range image that does not fit its frame is a bad frame (the robot side sent
    // nonsense), not a frame to splice without depth.
    int depth_factor = 0;
    if (f.depth) {
        const std::string problem = depth_image_problem(*f.depth, img.width, img.height);
        if (!problem.empty()) reject(problem);
        depth_factor = depth_downscale(*f.depth, img.width, img.height);
    }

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

    double depth_scale = 0;
    if (cfg_.depth && depth_factor > 0) {
        const DepthImage& d = *f.depth;
        if (slot.depth.width() != d.width || slot.depth.height() != d.height)
            slot.depth = gl::Texture2D(d.width, d.height, gl::TexFormat::R16ui);  // (the slot's fence was waited for)
        slot.depth.upload_u16(d.range_mm.data(), d.range_mm.size());
        depth_scale = 1.0 / depth_factor;
    }

    const PlacedCamera pc = place_camera(cam, f.stamp.head);
    const Footprint footprint = splice_pass_.dispatch(program(splice_program_key(cfg_.depth)), s, slot, pc,
                                                      f.stamp.capture_time_ns, cfg_, stats_, depth_scale);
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
    for (const TexelRect& r : footprint) note_change(s, r);
    if (depth_scale > 0)
        s.depth_span.mark_frame(pc, *f.depth, cfg_.depth_near_m);
    else if (cfg_.depth)
        for (const TexelRect& r : footprint) s.depth_span.mark_sphere(r);
    if (cfg_.skip_covered_blend) {
        // With depth a texel takes its colour up to f |c| |w - 1/radius| pixels from where
        // the sphere puts it (c: the camera's offset from the centre, w the inverse range of
        // its surface): only texels that much further inside are surely at full weight. The
        // span map, marked with this frame just above, holds its surfaces and those the
        // atlas kept there.
        double parallax_px = 0;
        if (cfg_.depth) {
            double w_max = 1.0 / cfg_.sphere_radius_m, w_min = w_max;
            for (const TexelRect& r : footprint) {
                const auto [lo, hi] = s.depth_span.span(double(r.x0) / cfg_.atlas.width, double(r.x0 + r.w) / cfg_.atlas.width,
                                                        double(r.y0) / cfg_.atlas.height, double(r.y0 + r.h) / cfg_.atlas.height);
                w_max = std::max(w_max, double(hi));
                w_min = std::min(w_min, double(lo));
            }
            const double dw = std::max(w_max - 1.0 / cfg_.sphere_radius_m, 1.0 / cfg_.sphere_radius_m - std::max(w_min, 0.0));
            parallax_px = std::max(cam.intrinsics.fx, cam.intrinsics.fy) * pc.centre_rel_m.norm() * dw * 1.1;
        }
        for (const TexelRect& r : footprint)
            s.full.mark_inside(pc, cfg_.sphere_radius_m, s.r2_limit, cfg_.feather_px + parallax_px, r);
    }
    ++stats_.frames_spliced;
    if (s.newest_slot < 0 || f.stamp.capture_time_ns >= s.newest_stamp.capture_time_ns) {
        s.newest_slot = slot_index;
        s.newest_stamp = f.stamp;
    }
    return marks;
}



void PanoramaRenderer::Impl::render(const ViewParams& v) {
    if (!v.hmd.is_finite()) throw Error("render", "HMD orientation contains NaN or inf");
    if (!v.head_position_m.allFinite() || v.head_position_m.norm() > 0.5)
        throw Error("render", "head position must be finite and within 0.5 m of the centred one");
    stereo_.draw(v, no_attributes_, [this] { bind_target(); });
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

std::vector<float> PanoramaRenderer::Impl::read_atlas_depth(Eye eye) const {
    if (!cfg_.depth) return {};
    return eyes_[int(eye)].atlas_depth.read_floats();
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
std::vector<TexelRect> PanoramaRenderer::take_atlas_changes(Eye e) {
    std::vector<TexelRect> out;
    out.swap(impl_->eyes_[int(e)].changes);
    return out;
}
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
std::vector<float> PanoramaRenderer::read_atlas_depth(Eye eye) const { return impl_->read_atlas_depth(eye); }
const RendererConfig& PanoramaRenderer::config() const { return impl_->cfg_; }
const HmdProfile& PanoramaRenderer::hmd() const { return impl_->hmd_; }
const CameraModel& PanoramaRenderer::camera(Eye e) const { return impl_->cameras_[int(e)]; }
const RendererStats& PanoramaRenderer::stats() const { return impl_->stats_; }
std::optional<FrameStamp> PanoramaRenderer::newest(Eye e) const { return impl_->newest(e); }

const gl::Texture2D& GlAccess::output(const PanoramaRenderer& r) { return r.impl_->output_; }
const gl::Texture2D& GlAccess::atlas(const PanoramaRenderer& r, Eye e) { return r.impl_->eyes_[int(e)].atlas_color; }

}  // namespace panoview::renderer
