#pragma once
// The heart of panoview: stamped eye frames spliced into per-eye spherical panorama
// atlases (compute), and a stereo pass that re-projects both atlases through the HMD's
// lens with the current HMD orientation. Direct mode draws each eye's newest frame
// head-locked through the same lens pass (the paper's baseline).
//
// The renderer is passes over an atlas set (renderer/src): the splice pass writes frames
// into the two eyes' atlases, the stereo pass re-projects them through the lens, the
// status-panel pass draws the HUD over it. This header is API-agnostic: no GL, shaderc or
// file-watcher type appears here (renderer/gl_interop.hpp hands GL-level code the output).
//
// Threading: all calls on the thread whose GL context is current.
#include <array>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "panoview/core/hmd_profile.hpp"
#include "panoview/core/image.hpp"
#include "panoview/core/panorama_geometry.hpp"
#include "panoview/core/stamped_frame.hpp"
#include "panoview/renderer/pass_params.hpp"

namespace panoview::renderer {

enum class ViewMode { Panoramic, Direct };
const char* view_mode_name(ViewMode m);
ViewMode parse_view_mode(const std::string& s);
/// "footprint", "age", "none" -> overlay bits (pass_params.hpp); throws naming a bad one.
std::uint32_t parse_overlays(const std::vector<std::string>& names);

/// How the stereo pass finds each pixel's atlas coordinates. The lens grid
/// (renderer/cpu/lens_grid.hpp) computes them exactly at cell corners on the CPU every frame and
/// the GPU interpolates: cheap pixels, a few milliseconds of CPU (the render thread's
/// 3.3 ms per DK2 frame, 6.1 ms per Quest 3 frame on this project's machines). Per pixel,
/// every pixel computes its three rays: no CPU work, more GPU arithmetic. On a CPU
/// rasteriser the pixels are the cost (llvmpipe: 2.8-3.7x faster with the grid); on a GPU the arithmetic is nearly free and the
/// grid's CPU time would be the whole frame. Auto: the grid on a software rasteriser
/// (gl::ContextInfo::software), per pixel on a GPU.
enum class StereoPath { Auto, LensGrid, PerPixel };
const char* stereo_path_name(StereoPath p);
/// "auto", "grid", "per-pixel"; throws naming a bad one.
StereoPath parse_stereo_path(const std::string& s);
/// What Auto means on this GL (LensGrid or PerPixel); other values stand.
StereoPath resolve_stereo_path(StereoPath p, bool software_rasteriser);

/// How shaders reach the driver (docs/shaders.md): SPIR-V (where the driver lacks
/// ARB_gl_spirv the renderer falls back to GLSL and says so) or GLSL source.
enum class ShaderBackend { Spirv, Glsl };
/// "spirv" or "glsl"; throws naming a bad one.
ShaderBackend parse_shader_backend(const std::string& s);

/// A copied-back output picture (RGBA, top row first) with the tag it was started with.
struct OutputPicture {
    std::uint64_t tag = 0;
    Image image;
};

/// Where render() draws (PanoramaRenderer::set_render_target).
enum class RenderTarget { Output, DefaultFramebuffer };

struct RendererConfig {
    AtlasSize atlas{4096, 2048};
    /// Panorama sphere radius; 0 = infinitely far (eye offsets then give no parallax).
    double sphere_radius_m = 3.0;
    double feather_px = 12.0;
    std::filesystem::path shader_dir;
    ShaderBackend shader_backend = ShaderBackend::Spirv;
    int frame_slots = 4;       ///< upload buffers/textures per eye, so uploads never wait
    /// The stereo pass's path (above). PerPixel is also the reference the lens grid's
    /// interpolation is tested against.
    StereoPath stereo_path = StereoPath::Auto;
    /// The lens grid: cell size in panel pixels, and the largest lookup misplacement
    /// (atlas texels at the equator) a cell may interpolate with; cells beyond it compute
    /// each pixel's ray. Merge levels: interpolated cells merge into blocks of up to
    /// 2^levels cells each way where the larger cell still meets the bound (0: none).
    int lens_grid_cell_px = 24;
    double lens_grid_max_error_texels = 0.25;
    int lens_grid_merge_levels = 2;
    /// Merged blocks interpolate quadratically through their edge midpoints (so the bound
    /// holds over larger blocks: fewer triangles, which is what the grid costs a CPU
    /// rasteriser); off, linearly like single cells.
    bool lens_grid_quadratic = true;
    /// Cells that look only at never-filled atlas (beyond the robot's reach) draw the
    /// unseen grid without their lookups: the same picture, cheaper.
    bool skip_unseen_cells = true;
    /// Interpolated cells whose lookups all read atlas the splices covered fully (coarse
    /// cells marked where a frame wrote at full weight) skip the unseen grid's blend: the
    /// same picture, cheaper (the blend cost 1.5 ms per DK2 frame on llvmpipe).
    bool skip_covered_blend = true;
    /// With the footprint outline: interpolated cells whose corners all lie well inside
    /// the newest frame, or all beyond one of its sides, cannot hold an outline pixel and
    /// draw the variant without it: the same picture, cheaper.
    bool outline_only_near_border = true;
    /// Direct mode through a lens grid too (renderer/cpu/direct_lens_grid.hpp): its view is
    /// head-locked, so the grid is classified once per HMD, at every pixel, and cells
    /// inside the newest frame's image only interpolate and look up, cells outside it draw
    /// the unseen grid alone; off, every pixel computes its rays (the reference).
    bool direct_lens_grid = true;
    /// The two eyes' lens grids (CPU, ~0.5 ms each) on two threads (2) or one (1).
    int lens_grid_threads = 2;
    /// The depth-aware panorama (docs/depth.md): each atlas keeps its texels' inverse range
    /// (at depth_atlas_downscale), frames bring range images (StampedFrame::depth), and
    /// the stereo pass views each texel's surface from where the eye is. Frames without
    /// depth, and texels without a consistent one, keep the sphere. Needs a sphere radius > 0.
    bool depth = false;
    /// Ranges nearer than this are not trusted: the view clamps to it, and the splice's
    /// footprint is padded for this much parallax (core DepthLimits).
    double depth_near_m = DepthLimits{}.near_m;
    /// The depth atlas's texels per colour texel, each way (1, 2 or 4): the range images
    /// are coarser than the atlas (a 640x480 camera's at half resolution: 0.19 deg per
    /// pixel; the 4096 atlas's texel is 0.088 deg), and a smaller depth atlas stays in the
    /// CPU rasteriser's caches (docs/depth.md measures what it buys). A depth texel takes
    /// the surface found at its centre colour texel.
    int depth_atlas_downscale = 4;
    /// Every program is built at start (a driver compiles most of it then); this also
    /// draws each once, hidden, for what a driver compiles only at a program's first draw
    /// with that draw's state (on llvmpipe a first frame takes 3.5 times as long without), so that nothing
    /// compiles in the display loop. Off in tests that build many renderers.
    bool warm_up_programs = true;
};

struct ViewParams {
    YprDeg hmd;                     ///< current HMD orientation
    /// The operator's head position (world frame, metres) from where it was when the view
    /// was centred: the eyes move with it (6-DoF headsets). Finite; small (|p| <= 0.5 m).
    Vec3 head_position_m = Vec3::Zero();
    TimeNs display_time_ns = 0;     ///< for the age tint
    ViewMode mode = ViewMode::Panoramic;
    std::uint32_t overlays = kOverlayNone;
    double age_full_tint_s = 5.0;
    double age_tint_strength = 0.6;
    double grid_spacing_deg = 10.0;
    double outline_px = 2.5;        ///< footprint outline width, camera pixels
};

struct RendererStats {
    std::uint64_t frames_spliced = 0;
    std::uint64_t frames_rejected = 0;
    std::uint64_t texels_dispatched = 0;
    std::uint64_t upload_waits = 0;  ///< times an upload slot was still in use
    std::uint64_t grid_waits = 0;    ///< times a lens-grid buffer was still in use
    /// The last render()'s lens-grid cells, both eyes: interpolated coordinates,
    /// interpolated directions, per pixel (grid cells, merged or not); and the cells
    /// drawn (a merged block is one).
    std::uint32_t grid_cells_interpolated = 0;
    std::uint32_t grid_cells_direction = 0;
    std::uint32_t grid_cells_exact = 0;
    std::uint32_t grid_cells_drawn = 0;
    /// Of the interpolated and direction cells, those drawn without lookups (unseen atlas).
    std::uint32_t grid_cells_unseen = 0;
    /// Cells drawn with the footprint outline's variant (0 without the outline).
    std::uint32_t grid_cells_outline = 0;
    /// Interpolated cells drawn without the unseen grid's blend (all their atlas covered).
    std::uint32_t grid_cells_covered = 0;
    /// With depth: interpolated cells (drawn, merged or not) over an object's edge, which
    /// look each pixel's depth up (the others take it at their vertices).
    std::uint32_t grid_cells_depth_edge = 0;
    /// Programs built so far (all of them at start; more only after set_hmd or a reload).
    std::uint32_t programs_built = 0;
};

class PanoramaRenderer {
public:
    PanoramaRenderer(const RendererConfig& cfg, const std::array<CameraModel, 2>& cameras,
                     const HmdProfile& hmd);
    ~PanoramaRenderer();
    PanoramaRenderer(const PanoramaRenderer&) = delete;
    PanoramaRenderer& operator=(const PanoramaRenderer&) = delete;

    /// Validate, upload and splice one frame. Throws panoview::Error (and counts the
    /// rejection) for a frame that does not fit its camera or has a non-finite pose;
    /// the atlases are untouched then.
    /// Returns when its pixels were staged for upload (CPU clock) and a GPU mark after the
    /// splice (see gpu_time()).
    struct SpliceMarks {
        TimeNs uploaded_ns = -1;
        std::uint64_t spliced_mark = 0;
    };
    SpliceMarks splice(const StampedFrame& frame);

    /// A GPU timestamp after everything submitted so far, and its time (monotonic clock)
    /// once the GPU got there; never waits. For latency accounting.
    std::uint64_t mark_gpu();
    std::optional<TimeNs> gpu_time(std::uint64_t mark);
    bool gpu_mark_pending(std::uint64_t mark) const;
    /// Waits until the GPU finished all submitted work (end of a run; never per frame).
    void wait_idle() const;

    /// Render both eyes into the output texture (panel size, both eyes side by side).
    void render(const ViewParams& view);

    /// Forget all panorama content.
    void clear();
    /// The atlas texel rectangles written since the last call (overlapping, at most 32;
    /// the whole atlas after clear()): what a copy of the atlas elsewhere must refresh.
    std::vector<TexelRect> take_atlas_changes(Eye e);

    /// Rebuild every shader program from the files. On failure the previous programs stay
    /// in use and the error is rethrown, so a typo never blanks the display.
    void reload_shaders();
    /// Files whose change should trigger reload_shaders(): those the programs read, and
    /// include candidates searched ahead of them (creating one changes what is read).
    std::vector<std::filesystem::path> shader_files() const;

    /// Hot reload for tuning: watch every shader file; poll_hot_reload(), called between
    /// frames, reloads when they changed. It never throws: a failed build keeps the last
    /// good programs and its message (file and line) is returned and kept in
    /// shader_error() until a build succeeds.
    void enable_hot_reload();
    enum class ReloadResult { Unchanged, Reloaded, Failed };
    ReloadResult poll_hot_reload();
    const std::string& shader_error() const;

    void set_hmd(const HmdProfile& hmd);

    /// A status panel (RGBA, straight alpha) drawn over each eye below its lens centre by
    /// render(); an empty image removes it. Uploads only when called.
    void set_hud(const Image& rgba);

    /// Where render() draws: its own output texture (the default: read back, recorded, or
    /// copied into a window by gl::Window::draw), or the current context's default
    /// framebuffer, a window's back buffer of the panel's size: a compositor's present
    /// without a copy (the copy of a DK2 frame into an X window cost llvmpipe 7.4 ms). The
    /// read-backs below then read that back buffer, before its swap; output() keeps what it
    /// last held. Changing it draws the programs once into the new target (warm_up_programs).
    void set_render_target(RenderTarget t);
    RenderTarget render_target() const;

    // The output as a GL texture (a window draws it): renderer/gl_interop.hpp.
    /// Recording from the display loop without a stall: copy the output as it is now;
    /// collect the copies (top row first, with their tags) a refresh or two later. False
    /// when every copy slot is busy (skip this picture).
    bool start_output_readback(std::uint64_t tag);
    std::optional<OutputPicture> poll_output_readback();
    std::vector<OutputPicture> drain_output_readbacks();

    /// Read-backs (stall the GPU: tests, export, the render command; never the display loop).
    Image read_output() const;  ///< top row first, RGBA
    Image read_atlas(Eye eye) const;
    std::vector<std::uint32_t> read_atlas_stamps(Eye eye) const;
    /// The depth atlas's inverse range per texel (1/m, top row first; its size the atlas's
    /// over depth_atlas_downscale); empty without depth.
    std::vector<float> read_atlas_depth(Eye eye) const;

    const RendererConfig& config() const;
    const HmdProfile& hmd() const;
    const CameraModel& camera(Eye e) const;
    const RendererStats& stats() const;
    /// Newest frame stamp spliced per eye (by capture time), if any.
    std::optional<FrameStamp> newest(Eye e) const;

    struct Impl;  // renderer/src/renderer_impl.hpp: the atlases and the passes over them

private:
    friend class GlAccess;  // renderer/gl_interop.hpp
    std::unique_ptr<Impl> impl_;
};

}  // namespace panoview::renderer
