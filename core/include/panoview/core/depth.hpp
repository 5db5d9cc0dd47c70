#pragma once
// Depth for the depth-aware panorama (docs/depth.md), as plain types and pure functions:
// the CPU reference of the splice pass's and the stereo pass's DEPTH variants
// (shaders/splice.comp.glsl, shaders/include/depth.inc.glsl).
//
// Each eye's atlas keeps, beside its colour, the inverse distance w = 1/r (1/m) from the
// sphere centre (the eye's rest position) to the surface seen in each texel's direction.
// Where no depth is known w is the proxy sphere's 1/radius_m, so a texel without depth is
// exactly today's sphere: depth can only move a texel from the sphere, never lose it.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "panoview/core/panorama_geometry.hpp"

namespace panoview {

/// Where depth comes from (--depth): none (the proxy sphere), stereo matching of each
/// stereo pair on the robot side, or the simulator's true depth (the reference).
enum class DepthMode { Off, Stereo, True };
const char* depth_mode_name(DepthMode m);
/// "off", "stereo", "true"; throws naming a bad one.
DepthMode parse_depth_mode(const std::string& s);

/// A range image aligned with an eye image: per pixel the distance from the camera centre
/// to the surface along that pixel's ray (not the optical-axis z: the splice needs no
/// undistortion to use it), in millimetres, 0 where unknown. Its size divides the image's
/// by a whole factor (1, 2 or 4): pixel (x, y) covers image pixels [f x, f x + f).
struct DepthImage {
    static constexpr std::uint16_t kUnknown = 0;
    static constexpr int kMaxSide = 4096;
    int width = 0;
    int height = 0;
    std::vector<std::uint16_t> range_mm;  ///< rows top first

    DepthImage() = default;
    DepthImage(int w, int h) : width(w), height(h), range_mm(std::size_t(w) * h, kUnknown) {}
    bool empty() const { return width == 0 || height == 0; }
    std::uint16_t at(int x, int y) const { return range_mm[std::size_t(y) * width + x]; }
    /// Pixels with a range.
    std::size_t known() const;
};

/// The factor between an image of (image_w, image_h) and its depth image, or 0 where the
/// depth image is not a whole 1/1, 1/2 or 1/4 of it (or the depth's sizes disagree).
int depth_downscale(const DepthImage& d, int image_w, int image_h);
/// "" when `d` fits an image of that size, else what is wrong (for error messages).
std::string depth_image_problem(const DepthImage& d, int image_w, int image_h);

/// Metres to the stored millimetres: 0 (unknown) for a range that is not finite or lies
/// outside [near_m, 65.535 m].
std::uint16_t range_to_mm(double range_m, double near_m);

/// Depth's limits: ranges nearer than near_m are not trusted (stereo cannot match them,
/// and the atlas footprint is padded for this much parallax).
struct DepthLimits {
    double near_m = 0.25;
};

/// The splice's answer for one atlas direction.
struct DepthSplice {
    bool seen = false;       ///< the camera sees the direction (inside its calibrated field)
    bool from_depth = false; ///< the range came from the frame's depth (else the sphere)
    Vec2 px{0, 0};           ///< camera pixel the texel takes its colour from
    double radius_m = 0;     ///< distance from the sphere centre of the surface in `dir`
};

/// The splice pass's DEPTH variant for atlas direction `dir`: the surface point r * dir is
/// found by fixed-point iteration from the texel's prior surface (`prior_radius_m`: what
/// the atlas holds there, the sphere's radius where nothing is known): project it into the
/// placed camera, read the range there (`range_at`, metres, <= 0 unknown), put the point
/// that far along that pixel's ray, take its distance from the centre as the next r. It
/// converges where depth is smooth (the camera sits centimetres from the centre, the
/// surface decimetres or more away). Where it does not within `iterations` (an occlusion
/// edge), the range is unknown, or the frame has no depth (`range_at` empty), the texel
/// keeps its prior surface: the sphere where nothing better was ever known, and no
/// flicker when depth comes with only some frames. prior_radius_m must be > 0.
DepthSplice splice_with_depth(const PlacedCamera& pc, const Vec3& dir, double prior_radius_m, double r2_limit,
                              const std::function<double(const Vec2& px)>& range_at, double near_m,
                              int iterations = 3);

/// The stereo pass's DEPTH variant: the atlas direction where the ray from `eye` (relative
/// to the sphere centre) in direction `ray` meets the depth-aware panorama, whose inverse
/// range at an atlas direction is `inverse_range_at` (1/m). Fixed-point iteration from the
/// sphere: look up w at the current direction, move to where the ray is 1/w from the
/// centre (`iterations` lookups); and from the nearest trusted range (two lookups and a
/// check): where the ray meets a near object before the surface found from the sphere,
/// the nearer consistent one. w is clamped to [0, 1/near_m] (0: infinitely far).
Vec3 view_direction_with_depth(const Vec3& eye, const Vec3& ray, double sphere_radius_m,
                               const std::function<double(const Vec3& dir)>& inverse_range_at, double near_m,
                               int iterations = 2);

/// A seated operator's head sway (world frame, metres): +-amplitude sideways (period
/// 4.3 s), 0.3 of it forward (3.1 s) and 0.2 of it up (5.7 s), incommensurate with each
/// other and with the scripted turns: the translation the evaluation and the scripted
/// motions assume (docs/depth.md).
Vec3 seated_sway_m(double t_s, double amplitude_m);

/// Where the ray from `eye` in direction `ray` is `r_m` from the sphere centre, as a unit
/// direction from the centre (sphere_direction with radius r_m; r_m <= 0: infinitely far).
inline Vec3 direction_at_range(const Vec3& eye, const Vec3& ray, double r_m) { return sphere_direction(eye, ray, r_m); }

}  // namespace panoview
