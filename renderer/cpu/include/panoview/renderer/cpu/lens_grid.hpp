#pragma once
// The stereo pass's lookup grid: a coarse grid over one eye's viewport whose vertices
// carry exact atlas coordinates (per colour channel) for the current pose, so most
// pixels interpolate them instead of evaluating lens, rotation, parallax and the
// equirectangular projection (two atan per channel) themselves. Where interpolating
// atlas coordinates would misplace a lookup by more than a bound (toward the poles, where
// the equirectangular map is singular), a cell interpolates the rays' directions instead
// and each pixel maps its direction to the atlas (the two atan, no lens or rotation);
// where even that fails (hard lens bends), the cell is exact and drawn per pixel. Pure: the CPU reference and the producer of
// the shader's vertex data (docs/performance.md says why and what it buys).
//
// Grid vertex (i, j) sits at panel pixel (min(i*cell, w), min(j*cell, h)) of the eye's
// viewport (x right, y down, continuous coordinates: pixel centres at +0.5); each cell is
// drawn as the triangles (c00, c10, c11) and (c00, c11, c01). A grid cell interpolates
// linearly on them, and so does a merged block (2x2 or 4x4 cells) where that meets the
// bound; otherwise a block may interpolate quadratically, through its corners and the grid
// vertices halfway along its edges and diagonal (lens_grid_interpolate): the error then
// grows with the cube of the block's size, not its square, so a 96 px block meets the
// bound over a level view of the DK2 where linear interpolation needs 24 px cells.
#include <cstdint>
#include <vector>

#include "panoview/core/hmd_profile.hpp"
#include "panoview/core/panorama_geometry.hpp"

namespace panoview::renderer {

/// One vertex as the shader reads it (std430: two vec4): panel position, then normalised
/// atlas coordinates (u wraps) of the red, green and blue rays.
struct LensGridVertex {
    float panel_px[2];
    float uv_r[2];
    float uv_g[2];
    float uv_b[2];
};
static_assert(sizeof(LensGridVertex) == 32, "LensGridVertex must match std430");

/// The per-frame result: vertices and three cell lists (each cell named by its top-left
/// vertex index): atlas coordinates interpolated, directions interpolated, per pixel.
/// Interpolated cells may be merged blocks of 2x2 or 4x4 grid cells where the larger cell
/// still meets the bound (near the lens centre): fewer triangles, which is what the grid
/// costs on a CPU rasteriser. Use lens_grid_cell_vertex / lens_grid_cell_span to read an
/// entry.
struct LensGridFrame {
    std::vector<LensGridVertex> vertices;
    std::vector<std::uint32_t> interpolated;
    std::vector<std::uint32_t> direction;
    std::vector<std::uint32_t> exact;
    /// Largest estimated interpolation error among the interpolated and direction cells: the angle a
    /// lookup is misplaced by, in atlas texels at the equator (360 deg / atlas width).
    double max_interpolated_error_texels = 0;
};

/// An entry of a cell list: bits 0-27 the top-left vertex index, bits 28-29 the merge
/// level (the cell spans 2^level grid cells each way; lens_grid.vert.glsl reads the same),
/// bit 30 set for a block that interpolates quadratically.
constexpr std::uint32_t kLensGridLevelShift = 28;
constexpr std::uint32_t kLensGridQuadraticBit = 1u << 30;
constexpr int kLensGridMaxMergeLevel = 2;
constexpr std::uint8_t kLensGridNoMerge = 255;
inline std::uint32_t lens_grid_cell_vertex(std::uint32_t cell) { return cell & ((1u << kLensGridLevelShift) - 1); }
inline int lens_grid_cell_span(std::uint32_t cell) { return 1 << ((cell >> kLensGridLevelShift) & 3u); }
inline bool lens_grid_cell_quadratic(std::uint32_t cell) { return (cell & kLensGridQuadraticBit) != 0; }

class LensGrid {
public:
    /// cell_px >= 4; max_merge_level 0..2 (0: every cell its own size); quadratic_blocks:
    /// a block whose linear interpolation misses the bound may interpolate quadratically
    /// (false: only linear blocks). Bakes every sample ray in the eye's frame
    /// (pose-independent).
    LensGrid(const HmdProfile& hmd, Eye eye, int cell_px, int max_merge_level = kLensGridMaxMergeLevel,
             bool quadratic_blocks = true);

    int cols() const { return cols_; }
    int rows() const { return rows_; }
    int stride() const { return cols_ + 1; }  ///< vertices per row
    int cell_px() const { return cell_; }
    int cell_count() const { return cols_ * rows_; }
    int max_merge_level() const { return max_level_; }
    bool quadratic_blocks() const { return quadratic_; }

    /// Vertex data and cell classification for a view: eye rays (REP-103) are rotated by
    /// R_world_view and meet the panorama sphere (radius_m, 0 = infinitely far) from
    /// `origin` (relative to its centre). A cell is interpolated when the linear
    /// interpolation of its green-channel coordinates, checked at its centre and edge
    /// midpoints, stays within max_error_texels (angle, in texels at the equator), a
    /// direction cell when interpolating its green ray's direction does; `interpolate` = false marks every cell
    /// exact (passes that need each pixel's own ray). A merged cell is checked at every
    /// check point of the grid cells it covers (their vertices, centres and edge
    /// midpoints; a quadratic block also at its grid vertices in every channel).
    /// Reuses `out`'s storage. The same as update_vertices, then classify.
    void update(const Mat3& R_world_view, const Vec3& origin, double radius_m, const AtlasSize& atlas,
                double max_error_texels, bool interpolate, LensGridFrame& out) const;
    /// The first half of update(): `out.vertices` for the view.
    void update_vertices(const Mat3& R_world_view, const Vec3& origin, double radius_m, LensGridFrame& out) const;
    /// Vertex k's green ray as a unit direction from the panorama sphere's centre, for the
    /// view update_vertices() last computed (what its atlas coordinates map).
    Vec3 vertex_direction(int k) const {
        const float* d = &vertex_dirs_[3 * std::size_t(k)];
        return {d[0], d[1], d[2]};
    }
    /// The second half: the cell lists for the view update_vertices() last computed.
    /// `region` (optional, one entry per vertex) names each vertex's region for something
    /// else the pass interpolates across a cell (the footprint outline's camera pixels):
    /// cells merge only over vertices of one region, never over kLensGridNoMerge.
    void classify(const AtlasSize& atlas, double max_error_texels, bool interpolate, LensGridFrame& out,
                  const std::uint8_t* region = nullptr) const;

    /// Exact normalised atlas coordinates of one colour channel's ray through a panel
    /// pixel (what the per-pixel path computes), for tests and the error bound.
    static Vec2 exact_uv(const HmdProfile& hmd, Eye eye, const Vec2& panel_px, int channel,
                         const Mat3& R_world_view, const Vec3& origin, double radius_m);

private:
    float merged_error(const LensGridFrame& f, int i, int j, int span, float W, float H, bool quadratic,
                       float bound) const;

    int cols_ = 0, rows_ = 0, cell_ = 0, max_level_ = 0;
    bool quadratic_ = true;
    bool chromatic_ = false;
    std::vector<float> vertex_pos_;   ///< panel px, 2 per vertex
    std::vector<float> vertex_rays_;  ///< 3 channels x 3 floats per vertex
    std::vector<float> centre_rays_;  ///< green ray at each cell centre, 3 per cell
    std::vector<float> hmid_rays_;    ///< green ray at each horizontal edge's midpoint: cols x (rows+1)
    std::vector<float> vmid_rays_;    ///< ... each vertical edge's midpoint: (cols+1) x rows
    mutable std::vector<float> scratch_;      ///< per-edge errors, reused
    mutable std::vector<float> centre_uv_, hmid_uv_, vmid_uv_;  ///< exact check-point coordinates this frame
    mutable std::vector<std::uint8_t> kind_;   ///< per cell: 0 interpolated, 1 direction, 2 exact
    mutable std::vector<float> cell_err_;      ///< per cell (or block head): its estimated error
    mutable std::vector<std::int8_t> level_;   ///< per cell: merge level of the block it heads, -1 covered
    mutable std::vector<std::uint8_t> bent_;   ///< per cell: the block it heads is quadratic
    mutable Mat3 view_R_ = Mat3::Identity();   ///< the view update_vertices() last computed
    mutable Vec3 view_origin_ = Vec3::Zero();
    mutable double view_radius_ = 0;
    mutable std::vector<float> vertex_dirs_;  ///< green directions this frame, reused
};

/// What the stereo pass looks up for one colour channel (0 r, 1 g, 2 b) at (s, t) in
/// [0, 1]^2 across an interpolated list entry (s right, t down), u unwrapped from the
/// entry's first corner: the CPU reference of lens_grid.vert.glsl and stereo.frag.glsl.
/// A grid cell or a linear block is linear on its two triangles; a quadratic block
/// (lens_grid_cell_quadratic) is the quadratic through its triangle's corners and
/// edge midpoints for green, and for red and blue their own linear interpolation bent by
/// green's quadratic part (the channels' maps differ by a per-channel lens scale of about
/// 1.5 %, so their bends barely differ: one bend keeps the shader's inputs few).
Vec2 lens_grid_interpolate(const LensGrid& grid, const LensGridFrame& frame, std::uint32_t cell, double s, double t,
                           int channel);

/// Normalised atlas coordinates, u unwrapped as lens_grid_interpolate's.
struct LensGridBox {
    double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
};
/// A box holding every lookup of an interpolated list entry in every channel (what the
/// renderer tests against the coverage maps): its corners' coordinates and, for a
/// quadratic block, each triangle's Bezier control points, whose hull holds the patch.
LensGridBox lens_grid_cell_box(const LensGrid& grid, const LensGridFrame& frame, std::uint32_t cell);

}  // namespace panoview::renderer
