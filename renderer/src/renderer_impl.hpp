#pragma once
// PanoramaRenderer's insides: the passes over the atlas set (atlas_set.hpp): the splice
// pass (splice_pass.hpp), the stereo pass (render() and the lens grids, here), the
// status-panel pass (status_panel_pass.hpp), and what they share: the program variants,
// the shader compiler, the GPU timeline, read-backs, hot reload. The public header shows
// none of it.
#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "panoview/gl/file_watcher.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/gl/shader_compiler.hpp"
#include "panoview/renderer/cpu/atlas_coverage.hpp"
#include "panoview/renderer/cpu/direct_lens_grid.hpp"
#include "panoview/renderer/cpu/lens_grid.hpp"
#include "panoview/renderer/panorama_renderer.hpp"

#include "atlas_set.hpp"
#include "splice_pass.hpp"
#include "status_panel_pass.hpp"

namespace panoview::renderer {

class Worker;

struct PanoramaRenderer::Impl {
    Impl(const RendererConfig& cfg, const std::array<CameraModel, 2>& cameras, const HmdProfile& hmd);
    ~Impl();

    // What PanoramaRenderer's methods do (they forward here).
    SpliceMarks splice(const StampedFrame& frame);
    void render(const ViewParams& view);
    void clear();
    void reload_shaders();
    std::vector<std::filesystem::path> shader_files() const;
    void enable_hot_reload();
    ReloadResult poll_hot_reload();
    void set_hmd(const HmdProfile& hmd);
    void set_hud(const Image& rgba);
    void set_render_target(RenderTarget t);
    bool start_output_readback(std::uint64_t tag);
    Image read_output() const;
    Image read_atlas(Eye eye) const;
    std::vector<std::uint32_t> read_atlas_stamps(Eye eye) const;
    std::optional<FrameStamp> newest(Eye e) const;

    struct GridSlot {
        gl::Buffer vertices;
        gl::Buffer cells;
        gl::Buffer camera;  ///< per vertex: the newest frame's camera pixel (xy) and seen (z), for the outline
        gl::Fence fence;
    };
    const gl::Program& program(const std::string& key);
    void build_lens_grids();
    /// f(1) on the worker beside f(0) here (one after the other without a worker).
    void for_both_eyes(const std::function<void(int)>& f);
    /// One eye's lens-grid work for a frame: what render() hands prepare_eye_grid(), and
    /// what it returns (how many interpolated and direction cells may see content).
    struct EyeGridJob {
        Mat3 R_world_view = Mat3::Identity();
        Vec3 origin = Vec3::Zero();
        PlacedCamera pc;
        bool outline = false, interpolate = false;
        double outline_px = 0;
        GridSlot* slot = nullptr;
        std::size_t eye_vertices = 0;
        /// Filled in: interpolated and direction cells (from the front of their lists)
        /// that may see content, and of the former those that may hold the outline.
        std::pair<std::size_t, std::size_t> seen{0, 0};
        std::size_t outline_cells = 0;
        /// Of the outline cells and of the other seen interpolated cells, those (from the
        /// front of each group) whose lookups all read fully covered atlas.
        std::pair<std::size_t, std::size_t> covered{0, 0};
        /// Of the interpolated cells' five groups so formed (covered with the outline, with
        /// the outline, covered, plain, unseen), how many at the front of each are
        /// quadratic blocks (drawn with the variant that bends them).
        std::array<std::size_t, 5> quadratic{};
    };
    void prepare_eye_grid(int e, EyeGridJob& job);
    /// The same for direct mode: the eye's fixed grid, its cell lists for the outline.
    void prepare_direct_eye_grid(int e, EyeGridJob& job);
    /// Every program this renderer may draw with the current HMD, built (and drawn once,
    /// hidden, with cfg.warm_up_programs).
    void build_programs();
    std::vector<std::string> stereo_program_keys() const;
    void warm_up_draws(bool fresh_buffers);  ///< each program drawn once, hidden, into the render target
    void bind_target() const;

    RendererConfig cfg_;
    std::array<CameraModel, 2> cameras_;
    HmdProfile hmd_;
    gl::ShaderCompiler compiler_;
    std::map<std::string, gl::Program> programs_;
    AtlasSet eyes_;
    SplicePass splice_pass_;
    gl::Buffer eye_ubo_;
    std::size_t eye_ubo_stride_ = 0;
    std::vector<std::uint8_t> eye_ubo_staging_;  ///< reused: no allocation per frame
    gl::Texture2D output_;
    gl::Framebuffer output_fb_;
    RenderTarget target_ = RenderTarget::Output;
    gl::VertexArray no_attributes_;
    std::vector<LensGrid> grids_;           ///< per eye
    std::array<LensGridFrame, 2> grid_frames_;
    std::array<DirectLensGrid, 2> direct_grids_;  ///< per eye, for the HMD (cfg.direct_lens_grid)
    std::array<std::vector<float>, 2> grid_camera_;          ///< reused, per eye: per-vertex camera pixels (4 floats each)
    std::array<std::vector<std::uint8_t>, 2> grid_regions_;  ///< reused, per eye: inside / outside / on the outline
    std::array<std::vector<std::uint8_t>, 2> grid_outline_;  ///< reused, per eye: kOutline* bits per vertex
    std::array<std::vector<std::uint8_t>, 2> grid_cell_flags_;  ///< reused, per eye: per cell head vertex, may see / covered
    std::array<EyeGridJob, 2> eye_jobs_;
    std::unique_ptr<Worker> worker_;  ///< the second eye's grid beside the first's (lens_grid_threads = 2)
    std::array<GridSlot, 3> grid_slots_;    ///< persistent-mapped, fenced: never written while drawn
    int grid_next_ = 0;
    StatusPanelPass status_panel_;
    RendererStats stats_;
    gl::GpuTimeline timeline_;
    std::unique_ptr<gl::AsyncReadback> readback_;
    std::unique_ptr<gl::FileWatcher> watcher_;
    std::string shader_error_;
};

}  // namespace panoview::renderer
