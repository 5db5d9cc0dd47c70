#pragma once
// Which parts of a panorama atlas hold content, coarsely: a grid of cells (1 degree by
// default) marked whenever a splice's footprint touches them, so the stereo pass can draw
// lens-grid cells that look only at never-filled atlas (beyond the robot's reach: behind
// it, or high above) without their atlas lookups, which would read nothing but zeros.
// Conservative: a cell is marked if any texel of it may have been written, and queries
// look one cell further each way (bilinear lookups and interpolation reach a little
// beyond a box of corner coordinates). Pure; the renderer keeps one per eye.
#include <cstdint>
#include <vector>

#include "panoview/core/panorama_geometry.hpp"

namespace panoview {

class AtlasCoverage {
public:
    /// cells_x x cells_y coarse cells over the atlas (both >= 1).
    explicit AtlasCoverage(const AtlasSize& atlas, int cells_x = 360, int cells_y = 180);
    AtlasCoverage() : AtlasCoverage({1, 1}, 1, 1) {}
    void clear();
    void mark_all();
    /// Marks the coarse cells a rectangle of atlas texels touches.
    void mark(const TexelRect& r);
    /// Whether any marked cell lies in (or next to) the normalised box [u0, u1] x [v0, v1];
    /// u may run outside [0, 1] (it wraps), a span of a whole turn or more means every
    /// column; v is clamped to [0, 1].
    bool any(double u0, double u1, double v0, double v1) const;
    bool empty() const { return marked_ == 0; }

private:
    std::uint32_t count(int x0, int x1, int y0, int y1) const;  ///< marked cells, 0 <= x0 <= x1 < nx

    AtlasSize atlas_;
    int nx_, ny_;
    std::vector<std::uint8_t> cells_;
    std::size_t marked_ = 0;
    // A summed-area table of the marks, rebuilt on the first query after a change: a
    // query is four reads, whatever the box (the stereo pass asks thousands per frame).
    mutable std::vector<std::uint32_t> sums_;
    mutable bool dirty_ = true;
};

}  // namespace panoview
