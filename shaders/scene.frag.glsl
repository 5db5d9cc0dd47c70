#version 450
// Textured surfaces (photographs on walls and objects); no lighting: the photographs
// already carry their own shading, and flat shading keeps frames comparable.
#include "bindings.inc.glsl"
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 out_color;
layout(binding = BINDING_SCENE_SURFACE) uniform sampler2D surface;

void main() {
    out_color = vec4(texture(surface, v_uv).rgb, 1.0);
}
