#pragma once
// Direct mode's lens grid. Direct mode holds each eye's newest frame head-locked in front
// of the eye (the paper's baseline), so the camera pixel a panel pixel shows, per colour
// channel, depends only on the HMD eye (lens and calibration) and the camera: it is worked
// out once, at every pixel centre, and the grid's cells are classified for good:
//  - inside: every pixel's camera pixels (all channels) lie inside the image, and
//    interpolating the vertices' camera coordinates misplaces none by more than
//    max_error_px: the pass only interpolates and looks up;
//  - outside: no pixel's ray (any channel) meets the image, and interpolating the
//    vertices' view coordinates (which the unseen grid's lines follow) stays within
//    max_error_texels where LensGrid checks it (the cell's centre and edge midpoints):
//    the unseen grid alone, no lookups;
//  - exact: the rest, along the image's border: each pixel its own rays.
// Pure: the CPU reference and the producer of the shader's vertex data. Cells and
// vertices as core/lens_grid.hpp (no merged cells: the map is classified per pixel once,
// not estimated per frame, and merging would buy little beside the lookups).
#include <cstdint>
#include <vector>

#include "panoview/core/hmd_profile.hpp"
#include "panoview/core/lens_grid.hpp"
#include "panoview/core/panorama_geometry.hpp"

namespace panoview {

struct DirectLensGrid {
    int cell_px = 0, cols = 0, rows = 0;
    int stride() const { return cols + 1; }
    /// Per vertex, LensGrid's layout: panel position; at the vertices of inside cells the
    /// normalised camera coordinates ((px + 0.5) / size, what the pass samples) of the red,
    /// green and blue rays; elsewhere the normalised atlas coordinates of the view rays
    /// (lon/lat of the head-locked view: what the unseen grid is drawn from).
    std::vector<LensGridVertex> vertices;
    /// Per vertex, 4 floats: the green ray's camera pixel (x, y), 1 where the camera sees
    /// it (0 and zeros elsewhere), 0: the footprint outline's input, as the panoramic grid's.
    std::vector<float> camera;
    /// Cells by their top-left vertex (lens_grid_cell_vertex; never merged).
    std::vector<std::uint32_t> inside, outside, exact;
    /// Per entry of `inside`: the least distance (camera px) of a pixel's green camera pixel
    /// inside the image border; per entry of `outside`: the least distance beyond the
    /// border among the pixels whose green ray the camera sees (infinity when none). The
    /// outline is drawn within its width of the border on either side.
    std::vector<float> inside_clearance_px, outside_clearance_px;
    /// Worst misplacement found: inside cells' camera lookups (camera px, any channel, over
    /// every pixel), outside cells' view coordinates (atlas texels at the equator, as
    /// LensGrid's bound, at the check points).
    double max_error_px = 0;
    double max_error_texels = 0;
};

/// Classifies one eye's grid for a camera placed at rest (place_camera with a zero head)
/// seen along R_world_view (the eye's calibration: the view is head-locked). r2_limit as
/// camera_pixel_for_direction; `atlas` sets the texel the view coordinates' bound is in.
/// Throws panoview::Error for an empty viewport or a cell under 4 px.
DirectLensGrid make_direct_lens_grid(const HmdProfile& hmd, Eye eye, int cell_px, const Mat3& R_world_view,
                                     const PlacedCamera& pc, double r2_limit, const AtlasSize& atlas,
                                     double max_error_px, double max_error_texels);

/// The exact camera pixel of one colour channel through a panel pixel in direct mode (what
/// the per-pixel pass computes), nullopt where the camera does not see the ray.
std::optional<Vec2> direct_camera_pixel(const HmdProfile& hmd, Eye eye, const Vec2& panel_px, int channel,
                                        const Mat3& R_world_view, const PlacedCamera& pc, double r2_limit);

}  // namespace panoview
