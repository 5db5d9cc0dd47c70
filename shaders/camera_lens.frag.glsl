#version 450
// The simulated camera's lens: each output (distorted) pixel looks up where its ray lands
// in the oversized pinhole render. The lookup table is baked on the CPU by core's
// unproject_pixel (OpenCV's model), so shader and reference cannot disagree.
// RANGE: the pinhole render's range instead, from its nearest texel (a blend of two
// surfaces' ranges would be a surface that is not there).
#include "bindings.inc.glsl"
layout(location = 0) out vec4 out_color;
layout(binding = BINDING_CAMERA_LENS_PINHOLE) uniform sampler2D pinhole;    // linear (RANGE: nearest)
layout(binding = BINDING_CAMERA_LENS_LUT) uniform sampler2D lens_lut;  // rg32f: pinhole texture coordinates

void main() {
    vec2 st = texelFetch(lens_lut, ivec2(gl_FragCoord.xy), 0).xy;
#ifdef RANGE
    out_color = vec4(textureLod(pinhole, st, 0.0).r, 0.0, 0.0, 1.0);
#else
    out_color = vec4(textureLod(pinhole, st, 0.0).rgb, 1.0);
#endif
}
