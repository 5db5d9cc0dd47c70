// The stereo pass's per-eye uniform block; std140, mirrored by
// renderer/include/panoview/renderer/pass_params.hpp (EyePassBlock).
#ifndef EYE_PASS_BLOCK_INC_GLSL
#define EYE_PASS_BLOCK_INC_GLSL
#include "camera_model.inc.glsl"

// Overlay flags (atlas_flags.z)
const int OVERLAY_FOOTPRINT = 1;
const int OVERLAY_AGE_TINT = 2;

layout(std140, binding = 1) uniform EyePassBlock {
    mat4 R_world_view;   // eye ray (REP-103) -> world, upper 3x3
    vec4 eye_origin;     // xyz: viewer position relative to the sphere centre; w: radius
    ivec4 atlas_flags;   // atlas w, h, overlay flags
    uvec4 now;           // display time ns: lo, hi
    vec4 age;            // seconds for full tint, tint strength, grid spacing deg, outline px
    CameraBlock newest;  // this eye's newest frame: footprint outline and direct mode
} pass;

#endif
