#version 450
// A status panel (text rasterised on the CPU) over each eye's view, alpha-blended by the
// fixed-function blend; drawn in a viewport the size of the panel.
#include "bindings.inc.glsl"
layout(location = 0) out vec4 out_color;
layout(binding = BINDING_HUD_TEXTURE) uniform sampler2D hud;

layout(std140, binding = BINDING_HUD_BLOCK) uniform HudBlock {
    vec4 rect;  // x, y, w, h of the panel in framebuffer pixels (GL origin: bottom-left)
} hud_block;

void main() {
    vec2 uv = (gl_FragCoord.xy - hud_block.rect.xy) / hud_block.rect.zw;
    out_color = texture(hud, vec2(uv.x, 1.0 - uv.y));  // the image's top row at the top
}
