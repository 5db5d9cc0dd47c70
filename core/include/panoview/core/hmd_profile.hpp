#pragma once
// A head-mounted display as data: panel, refresh, lens geometry and the lens distortion
// model OpenHMD calls "universal" (a PanoTools-style radial polynomial with per-channel
// scales for chromatic aberration). lens_tangent() is the CPU reference of
// shaders/include/hmd_lens.inc.glsl, which evaluates the same polynomial per pixel.
//
// Per-eye panel coordinates: pixels of one eye's viewport, x right, y down, (0,0) the
// top-left corner of the top-left pixel (so that pixel (i,j) has its centre at i+0.5, j+0.5).
// Eye-space tangents: (tan right, tan up) of the ray through the lens.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "panoview/core/orientation.hpp"

namespace panoview {

enum class Eye : int { Left = 0, Right = 1 };
constexpr const char* eye_name(Eye e) { return e == Eye::Left ? "left" : "right"; }

struct LensGeometry {
    Vec2 centre_m;  ///< lens axis on the eye's viewport, metres from its top-left corner
};

struct HmdProfile {
    std::string name;
    std::string source;  ///< where the numbers come from
    int eye_width_px = 0;
    int eye_height_px = 0;
    double refresh_hz = 60.0;
    double viewport_width_m = 0;   ///< one eye's share of the panel
    double viewport_height_m = 0;
    double eye_to_screen_m = 0;    ///< distance at which panel metres become tangents
    double warp_scale_m = 0;       ///< normalises lens radius for the polynomial
    std::array<LensGeometry, 2> lens;
    /// Universal distortion: scale(r) = k[3] + k[2] r + k[1] r^2 + k[0] r^3 (OpenHMD order).
    std::array<double, 4> distortion_k{0, 0, 0, 1};
    /// Per colour channel (r, g, b) radial scale applied after distortion.
    std::array<double, 3> aberration{1, 1, 1};
    /// Per-eye calibration rotation (P_Pcalib in the paper), head frame.
    std::array<YprDeg, 2> eye_calibration{};

    int panel_width_px() const { return 2 * eye_width_px; }
    int panel_height_px() const { return eye_height_px; }
    bool has_distortion() const;
    bool has_aberration() const;
    void validate(const std::string& where) const;

    /// A distortion-free profile whose every eye is the pinhole camera fx = fy, (cx, cy):
    /// used to view the atlas through a robot camera's own intrinsics.
    static HmdProfile pinhole(int width, int height, double f_px, double cx, double cy,
                              double refresh_hz = 60.0);
};

/// A headset's display as its maker or its driver describes it: the numbers a profile file
/// holds and OpenHMD reports (whole panel, lens axes, distortion). make_hmd_profile() turns
/// it into the per-eye HmdProfile the renderer uses; one function for every source, so a
/// device's own description and a file with the same numbers give the same profile.
struct HmdDescription {
    std::string name;
    std::string source;
    int eye_width_px = 0;   ///< the panel is 2 * eye_width_px wide
    int eye_height_px = 0;
    double refresh_hz = 60.0;
    double screen_width_m = 0;   ///< the whole panel
    double screen_height_m = 0;
    double lens_separation_m = 0;
    std::optional<double> lens_vertical_position_m;  ///< above the panel's bottom edge; default centred
    double eye_to_screen_m = 0;
    std::optional<double> warp_scale_m;  ///< default: the larger lens-centre x offset (OpenHMD's examples)
    std::array<double, 4> distortion_k{0, 0, 0, 1};
    std::array<double, 3> aberration{1, 1, 1};
    std::array<YprDeg, 2> eye_calibration{};
};

/// The profile of a description, validated (errors prefixed by `where`).
HmdProfile make_hmd_profile(const HmdDescription& d, const std::string& where);

/// Panel pixel -> eye-space tangent for one colour channel (0 r, 1 g, 2 b).
Vec2 lens_tangent(const HmdProfile& hmd, Eye eye, const Vec2& panel_px, int channel);

/// Inverse of lens_tangent (Newton on the radial polynomial); nullopt where no panel
/// point maps to that tangent (beyond the polynomial's monotonic range).
std::optional<Vec2> lens_panel_from_tangent(const HmdProfile& hmd, Eye eye, const Vec2& tangent,
                                            int channel);

/// Unit ray in the eye's REP-103 frame (x fwd, y left, z up) for a tangent.
Vec3 eye_ray_from_tangent(const Vec2& tangent);

}  // namespace panoview
