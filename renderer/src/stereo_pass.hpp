#pragma once
// The stereo pass: both eyes' atlases re-projected through the HMD's lens for the current
// orientation, into the bound target, one viewport per eye (shaders/lens_grid.vert.glsl
// + stereo.frag.glsl, EyePassBlock). On the lens-grid path each frame's grid is computed
// on the CPU (the second eye's on a worker thread), its cells sorted into the program
// variants that can draw them, and drawn in batches; direct mode draws the newest frame
// head-locked through a grid fixed for the HMD.
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "atlas_set.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/renderer/cpu/direct_lens_grid.hpp"
#include "panoview/renderer/cpu/lens_grid.hpp"
#include "panoview/renderer/panorama_renderer.hpp"

namespace panoview::renderer {

class Worker;

/// What the passes share, owned by the renderer: read at every call, so an HMD set later
/// is the one drawn.
struct PassContext {
    const RendererConfig& cfg;
    const std::array<CameraModel, 2>& cameras;
    const HmdProfile& hmd;
    const AtlasSet& eyes;
    RendererStats& stats;
    std::function<const gl::Program&(const std::string&)> program;  ///< built on first use
};

class StereoPass {
public:
    explicit StereoPass(PassContext ctx);
    ~StereoPass();
    StereoPass(const StereoPass&) = delete;
    StereoPass& operator=(const StereoPass&) = delete;
    /// The lens grids and their buffers for the context's HMD (after every HMD change).
    void set_hmd();
    /// Every stereo program variant this HMD and configuration may draw.
    std::vector<std::string> stereo_program_keys() const;
    /// Both eyes for `v`: the grids first (CPU), then `bind_target`, a clear and the draws.
    void draw(const ViewParams& v, const gl::VertexArray& no_attributes, const std::function<void()>& bind_target);
    /// Each variant drawn once into the bound target (the caller sets an empty scissor).
    void warm_up(bool fresh_buffers, const gl::VertexArray& no_attributes);

private:
    void build_lens_grids();
    /// f(1) on the worker beside f(0) here (one after the other without a worker).
    void for_both_eyes(const std::function<void(int)>& f);
    struct GridSlot {
        gl::Buffer vertices;
        gl::Buffer cells;
        gl::Buffer camera;  ///< per vertex: the newest frame's camera pixel (xy) and seen (z), for the outline
        gl::Buffer depth;   ///< per vertex: the green ray's parallax polynomial (8 floats), with depth
        gl::Fence fence;
    };
    /// One eye's lens-grid work for a frame: what draw() hands prepare_eye_grid(), and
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

    PassContext ctx_;
    gl::Buffer eye_ubo_;
    std::size_t eye_ubo_stride_ = 0;
    std::vector<std::uint8_t> eye_ubo_staging_;  ///< reused: no allocation per frame
    std::vector<LensGrid> grids_;                ///< per eye
    std::array<LensGridFrame, 2> grid_frames_;
    std::array<DirectLensGrid, 2> direct_grids_;  ///< per eye, for the HMD (cfg.direct_lens_grid)
    std::array<std::vector<float>, 2> grid_camera_;             ///< reused, per eye: per-vertex camera pixels (4 floats each)
    std::array<std::vector<std::uint8_t>, 2> grid_regions_;     ///< reused, per eye: inside / outside / on the outline
    std::array<std::vector<std::uint8_t>, 2> grid_outline_;     ///< reused, per eye: kOutline* bits per vertex
    std::array<std::vector<std::uint8_t>, 2> grid_cell_flags_;  ///< reused, per eye: per cell head vertex, may see / covered
    std::array<std::vector<float>, 2> grid_depth_;   ///< reused, per eye: parallax polynomials (8 floats per vertex)
    std::array<std::vector<std::uint32_t>, 2> grid_edge_;  ///< reused, per eye: interpolated cells over a depth edge
    /// A cell's lookups' box grown by its surfaces' moves, and their inverse ranges' span.
    struct DepthBox {
        LensGridBox box;
        float lo = 0, hi = 0;
        double across = 0;  ///< the eye's offset across the cell's rays (m)
    };
    std::array<std::vector<DepthBox>, 2> grid_boxes_;  ///< reused, per eye: per cell head vertex, with depth
    std::array<std::vector<std::uint8_t>, 2> grid_depth_done_;  ///< reused, per eye: polynomial computed
    std::array<EyeGridJob, 2> eye_jobs_;
    std::unique_ptr<Worker> worker_;  ///< the second eye's grid beside the first's (lens_grid_threads = 2)
    std::array<GridSlot, 3> grid_slots_;  ///< persistent-mapped, fenced: never written while drawn
    int grid_next_ = 0;
};

}  // namespace panoview::renderer
