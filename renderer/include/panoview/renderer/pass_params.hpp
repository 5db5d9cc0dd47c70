#pragma once
// Pass descriptions: plain std140 mirrors of the shaders' uniform blocks
// (shaders/include/*_block.inc.glsl, shaders/hud.frag.glsl), filled from core types; their
// binding points are named in shaders/include/bindings.inc.glsl. No GL here. A test builds
// each program and checks every block's size and binding against these
// (tests/renderer/test_shaders.cpp).
#include <cstdint>

#include "panoview/core/clock.hpp"
#include "panoview/core/hmd_profile.hpp"
#include "panoview/core/panorama_geometry.hpp"

namespace panoview::renderer {

struct CameraBlock {
    float R_cam_world[16];  // column-major mat4, upper 3x3 used
    float centre[4];
    float focal_centre[4];
    float k[4];
    float k3_size[4];
    float limits[4];
};
static_assert(sizeof(CameraBlock) == 144, "CameraBlock must match std140");

struct SpliceBlock {
    CameraBlock cam;
    std::int32_t rect[4];
    std::int32_t atlas_size[4];
    std::uint32_t stamp[4];
    float depth[4];  ///< DEPTH: depth pixels per image pixel, nearest trusted range (m), 1 if the frame has depth,
                     ///< colour texels per depth-atlas texel
};
static_assert(sizeof(SpliceBlock) == 208, "SpliceBlock must match std140");

enum Overlay : std::uint32_t {
    kOverlayNone = 0,
    kOverlayFootprint = 1,  // selects the OVERLAY_FOOTPRINT shader variant
    kOverlayAgeTint = 2,    // selects the OVERLAY_AGE_TINT shader variant
};

struct LensBlock {
    float centre_scale[4];
    float k[4];
    float aberration[4];
    float screen[4];
};
static_assert(sizeof(LensBlock) == 64, "LensBlock must match std140");

struct EyePassBlock {
    float R_world_view[16];
    float eye_origin[4];
    std::int32_t atlas_flags[4];
    std::uint32_t now[4];
    float age[4];
    CameraBlock newest;
    LensBlock lens;
    float viewport[4];
    std::int32_t grid[4];  ///< lens grid: vertices per row, this eye's first vertex
    float depth[4];        ///< DEPTH: 1/sphere radius, 1/nearest trusted range
};
static_assert(sizeof(EyePassBlock) == 384, "EyePassBlock must match std140");

/// The status panel's block (shaders/hud.frag.glsl).
struct HudBlock {
    float rect[4];  ///< x, y, w, h of the panel in framebuffer pixels (GL origin: bottom-left)
};
static_assert(sizeof(HudBlock) == 16, "HudBlock must match std140");

/// Largest undistorted r^2 (normalised coordinates) over the image border, with margin:
/// beyond it the distortion polynomial is outside its calibrated field.
double calibrated_r2_limit(const CameraIntrinsics& K);

/// Fill a CameraBlock from a placed camera. `has_frame` = false marks "no frame yet".
CameraBlock make_camera_block(const PlacedCamera& pc, double radius_m, double feather_px,
                              double r2_limit, bool has_frame);

/// One eye's lens for shaders/include/hmd_lens.inc.glsl.
LensBlock make_lens_block(const HmdProfile& hmd, Eye eye);

void store_mat3(const Mat3& m, float out[16]);
void store_stamp(TimeNs t, std::uint32_t out[4]);

}  // namespace panoview::renderer
