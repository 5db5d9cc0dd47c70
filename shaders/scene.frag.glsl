#version 450
// Textured surfaces (photographs on walls and objects); no lighting: the photographs
// already carry their own shading, and flat shading keeps frames comparable.
// RANGE: also the surface's distance from the camera centre (metres) into output 1: the
// simulator's true depth (docs/depth.md).
#include "bindings.inc.glsl"
layout(location = 0) in vec2 v_uv;
#ifdef RANGE
layout(location = 1) in vec3 v_from_camera;
layout(location = 1) out float out_range;
#endif
layout(location = 0) out vec4 out_color;
layout(binding = BINDING_SCENE_SURFACE) uniform sampler2D surface;

void main() {
    out_color = vec4(texture(surface, v_uv).rgb, 1.0);
#ifdef RANGE
    out_range = length(v_from_camera);
#endif
}
