#pragma once
// Geometry of the per-eye spherical panorama (the atlas), as pure functions: the CPU
// reference of shaders/splice.comp.glsl and shaders/stereo.frag.glsl.
//
// Atlas layout (docs/frames.md): equirectangular, forward (lon 0) at the centre column,
// lon +180 (behind, reached by turning left) at the left edge, lon -180 at the right edge,
// lat +90 (up) at the top row. Continuous pixel coordinates put texel (i, j)'s centre at
// (i + 0.5, j + 0.5). This is the layout ordinary 360-degree viewers expect.
//
// The panorama is a sphere of radius `radius_m` centred on the eye's rest position
// (its position with the head at yaw = pitch = roll = 0). A radius of 0 means infinitely
// far: eye offsets then cause no parallax.
#include <array>
#include <limits>
#include <optional>
#include <vector>

#include "panoview/core/camera_model.hpp"

namespace panoview {

struct AtlasSize {
    int width = 4096;
    int height = 2048;
};

Vec2 atlas_pixel_from_direction(const AtlasSize& a, const Vec3& dir);
Vec3 atlas_direction_from_pixel(const AtlasSize& a, const Vec2& px);

/// Where a ray from `origin` (relative to the sphere centre) meets the panorama sphere,
/// as a unit direction from the centre. radius_m <= 0: the ray's own direction.
Vec3 sphere_direction(const Vec3& origin, const Vec3& ray, double radius_m);

/// A camera placed by the head orientation at capture time.
struct PlacedCamera {
    const CameraModel* camera = nullptr;
    Mat3 R_world_cam;    ///< OpenCV camera axes -> world (REP-103)
    Vec3 centre_rel_m;   ///< camera centre relative to the panorama sphere centre
};
PlacedCamera place_camera(const CameraModel& cam, const YprDeg& head);
/// The placed camera points at its model: a temporary one would dangle.
PlacedCamera place_camera(CameraModel&&, const YprDeg&) = delete;

/// Pixel of the placed camera that sees atlas direction `dir` (nullopt if behind it, or,
/// with r2_limit, if its normalised image point lies beyond sqrt(r2_limit) from the axis,
/// where the distortion model stops being calibrated: what the shaders' camera_pixel does).
std::optional<Vec2> camera_pixel_for_direction(const PlacedCamera& pc, const Vec3& dir, double radius_m,
                                               double r2_limit = std::numeric_limits<double>::infinity());

/// Atlas direction seen through a camera pixel.
Vec3 direction_for_camera_pixel(const PlacedCamera& pc, const Vec2& px, double radius_m);

/// An axis-aligned texel rectangle [x0, x0+w) x [y0, y0+h) inside the atlas.
struct TexelRect {
    int x0 = 0, y0 = 0, w = 0, h = 0;
    long long area() const { return static_cast<long long>(w) * h; }
};

/// The smallest rectangle holding every one of `rects` (all zero for none): where many
/// small changes are cheaper to copy as one.
TexelRect bounding_rect(const std::vector<TexelRect>& rects);

/// At most two rectangles; fixed size so the per-frame path allocates nothing.
struct Footprint {
    std::array<TexelRect, 2> rects{};
    int count = 0;
    const TexelRect* begin() const { return rects.data(); }
    const TexelRect* end() const { return rects.data() + count; }
    size_t size() const { return size_t(count); }
    bool empty() const { return count == 0; }
    const TexelRect& operator[](size_t i) const { return rects[i]; }
};

/// Texels a frame can touch, padded by `pad` texels: one rectangle, two where it
/// straddles the +-180 degree seam, full-width rows where it covers a pole. With
/// near_radius_m > 0 (a depth-aware splice) also every texel a surface between that
/// distance and infinitely far can land on.
Footprint atlas_footprint(const AtlasSize& a, const PlacedCamera& pc, double radius_m, int pad = 2,
                          double near_radius_m = 0);

}  // namespace panoview
