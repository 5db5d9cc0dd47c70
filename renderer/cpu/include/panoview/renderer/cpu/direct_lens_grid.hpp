#pragma once
// Direct mode's lens grid. Direct mode holds each eye's newest frame head-locked in front
// of the eye (the paper's baseline), so the camera pixel a panel pixel shows, per colour
// channel, depends only on the HMD eye (lens and calibration) and the camera: it is worked
// out once, at every pixel centre, and the grid's cells are classified for good:
//  - inside: every pixel's camera pixels (all channels) lie inside the image (beyond its
//    antialiased border), and
//    interpolating the vertices' camera coordinates misplaces none by more than
//    max_error_px: the pass only interpolates and looks up;
//  - outside: no pixel's ray (any channel) meets the image, and interpolating the
//    vertices' view coordinates (which the unseen grid's lines follow) stays within
//    max_error_texels where LensGrid checks it (the cell's centre and edge midpoints):
//    the unseen grid alone, no lookups;
//  - border: the image's border crosses the cell, and both interpolations meet their
//    bounds: each pixel tests its interpolated camera pixels against the border (so the
//    border moves by at most max_error_px) and blends the unseen grid outside it;
//  - exact: the rest (cells the camera does not see at every corner, or where the lens
//    bends too hard): each pixel its own rays.
// Pure: the CPU reference and the producer of the shader's vertex data. Cells and
// vertices as renderer/cpu/lens_grid.hpp (no merged cells: the map is classified per pixel once,
// not estimated per frame, and merging would buy little beside the lookups).
#include <cstdint>
#include <vector>

#include "panoview/core/hmd_profile.hpp"
#include "panoview/renderer/cpu/lens_grid.hpp"
#include "panoview/core/panorama_geometry.hpp"

namespace panoview::renderer {

/// Direct mode antialiases the frame's border: a pixel whose camera pixel lies e camera
/// pixels inside it is covered min(e / ramp, 1) (the stereo pass's direct_cover). Inside
/// cells are those covered fully at every pixel.
constexpr double kDirectEdgeRampPx = 1.0;

struct DirectLensGrid {
    int cell_px = 0, cols = 0, rows = 0;
    int stride() const { return cols + 1; }
    /// Per vertex, LensGrid's layout: panel position and the normalised camera coordinates
    /// ((px + 0.5) / size, what the pass samples) of the red, green and blue rays (zeros
    /// where the camera does not see a ray).
    std::vector<LensGridVertex> vertices;
    /// Per vertex, 4 floats: the green ray's camera pixel (x, y; zeros where unseen), the
    /// outline's input as in the panoramic grid, then the normalised atlas coordinates of
    /// the green view ray (lon/lat of the head-locked view: the unseen grid's input).
    std::vector<float> camera;
    /// Cells by their top-left vertex (lens_grid_cell_vertex; never merged).
    std::vector<std::uint32_t> inside, outside, border, exact;
    /// Per entry of `inside`: the least distance (camera px) of a pixel's green camera pixel
    /// inside the image border; per entry of `outside`: the least distance beyond the
    /// border among the pixels whose green ray the camera sees (infinity when none). The
    /// outline is drawn within its width of the border on either side.
    std::vector<float> inside_clearance_px, outside_clearance_px;
    /// Per entry of `outside`: whether its camera coordinates also interpolate within the
    /// bound, so that it may be drawn as a border cell where the outline reaches it.
    std::vector<std::uint8_t> outside_interpolates;
    /// Worst misplacement found: camera coordinates in inside and border cells (camera px,
    /// any channel, over every pixel; outside cells drawn as border cells keep within the
    /// bound too), view coordinates in outside and border cells (atlas texels at the
    /// equator, as LensGrid's bound, at the check points).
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

}  // namespace panoview::renderer
