// The stereo pass's per-eye uniform block; std140, mirrored by
// renderer/include/panoview/renderer/pass_params.hpp (EyePassBlock).
#ifndef EYE_PASS_BLOCK_INC_GLSL
#define EYE_PASS_BLOCK_INC_GLSL
#include "bindings.inc.glsl"
#include "camera_model.inc.glsl"
#include "hmd_lens.inc.glsl"

layout(std140, binding = BINDING_EYE_PASS_BLOCK) uniform EyePassBlock {
    mat4 R_world_view;   // eye ray (REP-103) -> world, upper 3x3
    vec4 eye_origin;     // xyz: viewer position relative to the sphere centre; w: radius
    ivec4 atlas_flags;   // atlas w, h; overlays are compile-time variants
    uvec4 now;           // display time ns: lo, hi
    vec4 age;            // seconds for full tint, tint strength, grid spacing deg, outline px
    CameraBlock newest;  // this eye's newest frame: footprint outline and direct mode
    LensBlock lens;      // this eye's lens
    vec4 viewport;       // x, y, w, h of the eye's viewport in the panel (pixels)
    ivec4 grid;          // lens grid (renderer/cpu/lens_grid.hpp): vertices per row, this eye's first vertex
    vec4 depth;          // DEPTH: x 1/sphere radius (the sphere's inverse range), y 1/nearest range (w's upper clamp)
} pass;

#endif
