#pragma once
// Which parts of a panorama atlas hold content, coarsely: a grid of cells (1 degree by
// default) marked whenever a splice's footprint touches them, so the stereo pass can draw
// lens-grid cells that look only at never-filled atlas (beyond the robot's reach: behind
// it, or high above) without their atlas lookups, which would read nothing but zeros.
// Conservative: a cell is marked if any texel of it may have been written, and queries
// look one cell further each way (bilinear lookups and interpolation reach a little
// beyond a box of corner coordinates). Pure; the renderer keeps one per eye.
#include <cstdint>
#include <utility>
#include <vector>

#include "panoview/core/panorama_geometry.hpp"

namespace panoview::renderer {

class AtlasCoverage {
public:
    /// cells_x x cells_y coarse cells over the atlas (both >= 1).
    explicit AtlasCoverage(const AtlasSize& atlas, int cells_x = 360, int cells_y = 180);
    AtlasCoverage() : AtlasCoverage({1, 1}, 1, 1) {}
    void clear();
    void mark_all();
    /// Marks the coarse cells a rectangle of atlas texels touches.
    void mark(const TexelRect& r);
    /// Marks the coarse cells within `r` whose every texel the placed camera sees at least
    /// inset_px inside its image border (camera_pixel_for_direction with radius_m and
    /// r2_limit): where a splice writes at full weight (inset = its feather width), so the
    /// texels are fully covered from then on. A cell counts when each of its corners lies
    /// inside by inset_px plus the largest distance between the corners' camera pixels
    /// plus a pixel (the distance to the border changes no faster than the camera pixel
    /// moves, and over a cell that moves within about the corners' spread).
    void mark_inside(const PlacedCamera& pc, double radius_m, double r2_limit, double inset_px, const TexelRect& r);
    /// Whether any marked cell lies in (or next to) the normalised box [u0, u1] x [v0, v1];
    /// u may run outside [0, 1] (it wraps), a span of a whole turn or more means every
    /// column; v is clamped to [0, 1].
    bool any(double u0, double u1, double v0, double v1) const;
    /// Whether every cell in (and next to) the box is marked; the box as any().
    bool all(double u0, double u1, double v0, double v1) const;
    bool empty() const { return marked_ == 0; }
    /// Whether cell (x, y) itself is marked (0 <= x < cells_x, 0 <= y < cells_y).
    bool marked(int x, int y) const { return cells_[std::size_t(y) * std::size_t(nx_) + std::size_t(x)] != 0; }

private:
    std::uint32_t count(int x0, int x1, int y0, int y1) const;  ///< marked cells, 0 <= x0 <= x1 < nx
    /// Marked cells in the box grown by one cell each way, and how many cells that is.
    std::pair<std::uint64_t, std::uint64_t> marked_in(double u0, double u1, double v0, double v1) const;
    void set(int x, int y);

    AtlasSize atlas_;
    int nx_, ny_;
    std::vector<std::uint8_t> cells_;
    std::size_t marked_ = 0;
    // A summed-area table of the marks, rebuilt on the first query after a change: a
    // query is four reads, whatever the box (the stereo pass asks thousands per frame).
    mutable std::vector<std::uint32_t> sums_;
    mutable bool dirty_ = true;
};

}  // namespace panoview::renderer
