#pragma once
// Where the depth-aware atlas's surfaces vary, coarsely (docs/depth.md): a grid of cells
// (1 degree by default), each with the smallest and largest inverse range spliced into it
// (1/m). The stereo pass lets a lens-grid cell take its depth at its vertices where the
// span under it moves a lookup by less than a bound, and looks each pixel's depth up only
// where it does not (an object's edge): what keeps the depth-aware DK2 frame near the
// sphere's cost on a CPU rasteriser. Conservative: a block's corners and centre mark the
// cells they land in, queries look one cell further each way, and frames without depth
// mark the sphere where nothing was. Pure; the renderer keeps one per eye.
#include <utility>
#include <vector>

#include "panoview/core/depth.hpp"

namespace panoview::renderer {

class DepthSpanMap {
public:
    DepthSpanMap(const AtlasSize& atlas, double sphere_w, int cells_x = 360, int cells_y = 180);
    DepthSpanMap() : DepthSpanMap({1, 1}, 0, 1, 1) {}
    /// Every cell back to the sphere's inverse range alone.
    void clear();
    /// A frame's range image spliced from `pc`: each 8 x 8 block of it marks the cells its
    /// surfaces land in with the block's span of known ranges. Spans
    /// only grow (until clear): the atlas may still hold an older frame's surface beside
    /// a newer one's, and unknown pixels keep what was there.
    void mark_frame(const PlacedCamera& pc, const DepthImage& d, double near_m);
    /// A frame without depth spliced over `r`: cells that held nothing now hold colour at the
    /// sphere's inverse range (the others keep their surfaces, as the splice does).
    void mark_sphere(const TexelRect& r);
    /// Smallest and largest inverse range in (and next to) the normalised box, u wrapping;
    /// lo > hi where nothing was spliced (no colour there: its depth does not matter).
    std::pair<float, float> span(double u0, double u1, double v0, double v1) const;

private:
    AtlasSize atlas_;
    /// The camera rays of each block's corners and centre (camera axes), for the range
    /// image size last marked: pose-independent, so unprojected once.
    std::vector<Vec3> rays_;
    int rays_w_ = 0, rays_h_ = 0, rays_f_ = 0;
    const CameraIntrinsics* rays_k_ = nullptr;
    int nx_, ny_;
    float sphere_w_;
    std::vector<float> lo_, hi_;
};

}  // namespace panoview::renderer
