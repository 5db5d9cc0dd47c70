#version 450
// Splice one stamped eye frame into that eye's panorama atlas (docs/frames.md).
// Dispatched over the frame's footprint only; each texel looks itself up in the camera.
#include "frames.inc.glsl"
#include "camera_model.inc.glsl"
#include "stamp.inc.glsl"
#include "splice_block.inc.glsl"

layout(local_size_x = 16, local_size_y = 8) in;

layout(binding = 0, rgba8) uniform restrict image2D atlas_color;
layout(binding = 1, rg32ui) uniform restrict uimage2D atlas_stamp;
layout(binding = 0) uniform sampler2D frame;

void main() {
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (g.x >= splice.rect.z || g.y >= splice.rect.w) return;
    ivec2 t = ivec2((splice.rect.x + g.x) % splice.atlas_size.x, splice.rect.y + g.y);

    vec3 dir = atlas_direction(vec2(t) + 0.5, vec2(splice.atlas_size.xy));
    vec2 px;
    if (!camera_pixel(splice.cam, dir, px)) return;
    float edge = image_edge_distance(splice.cam, px);
    if (edge <= 0.0) return;

    // Newest on top: a frame that arrives late goes under newer content, so it fills only
    // what that left uncovered (a newer frame's feathered edge), and nothing where the
    // newer content covers the texel fully.
    const bool newer = !stamp_less(splice.stamp.xy, imageLoad(atlas_stamp, t).xy);
    vec4 old = imageLoad(atlas_color, t);
    if (!newer && old.a >= 1.0) return;

    // Feathered edges: the frame fades in over `feather` pixels from its border.
    float feather = splice.cam.k3_size.w;
    float w = feather > 0.0 ? smoothstep(0.0, feather, edge) : 1.0;
    vec3 c = textureLod(frame, (px + 0.5) / splice.cam.k3_size.yz, 0.0).rgb;

    // "Over" (or "under") compositing in straight alpha: alpha is coverage (0 = never
    // seen). Either gives what splicing in capture order would: the order frames
    // arrive in does not show.
    float a = w + old.a * (1.0 - w);
    vec3 rgb = newer ? c * w + old.rgb * old.a * (1.0 - w) : old.rgb * old.a + c * w * (1.0 - old.a);
    imageStore(atlas_color, t, vec4(rgb / max(a, 1e-6), a));
    if (newer) imageStore(atlas_stamp, t, uvec4(splice.stamp.xy, 0u, 0u));
}
