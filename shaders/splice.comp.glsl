#version 450
// Splice one stamped eye frame into that eye's panorama atlas (docs/frames.md).
// Dispatched over the frame's footprint only; each texel looks itself up in the camera.
// DEPTH (docs/depth.md): each texel finds its surface in the frame's range image
// (core/depth.cpp's splice_with_depth) from the one the atlas holds there, and the atlas
// keeps its inverse range; a frame without depth, or a texel without a consistent one,
// keeps the atlas's (the sphere's where nothing better was ever known).
#include "bindings.inc.glsl"
#include "frames.inc.glsl"
#include "camera_model.inc.glsl"
#include "stamp.inc.glsl"
#include "splice_block.inc.glsl"

// Rows of 32 texels: a group's texels span 4 atlas rows, not 8 (fewer line fills the
// prefetcher cannot see coming; 16x8 measured 1 ms slower per splice, docs/performance.md).
layout(local_size_x = 32, local_size_y = 4) in;

layout(binding = BINDING_SPLICE_ATLAS_COLOR, rgba8) uniform restrict image2D atlas_color;
layout(binding = BINDING_SPLICE_ATLAS_STAMP, rg32ui) uniform restrict uimage2D atlas_stamp;
layout(binding = BINDING_SPLICE_FRAME) uniform sampler2D frame;
#ifdef DEPTH
#include "depth.inc.glsl"
layout(binding = BINDING_SPLICE_ATLAS_DEPTH, r16f) uniform restrict image2D atlas_depth;  // read and written
layout(binding = BINDING_SPLICE_FRAME_DEPTH) uniform usampler2D frame_depth;  // range mm, 0 unknown

// The fixed point from radius r (core/depth.cpp's splice_with_depth): the converged
// surface's distance from the sphere centre along `dir`, or 0.
float surface_search(CameraBlock cam, vec3 dir, float r, ivec2 dsize) {
    const vec4 depth = splice.depth;
    for (int i = 0; i < 3; ++i) {
        vec2 q_px;
        if (!camera_pixel_from_centre(cam, r * dir - cam.centre.xyz, q_px)) return 0.0;
        const ivec2 d = clamp(ivec2(floor((q_px + 0.5) * depth.x)), ivec2(0), dsize - 1);
        const float range = float(texelFetch(frame_depth, d, 0).r) * 0.001;
        if (range < depth.y) return 0.0;  // unknown (0) or nearer than trusted
        const float r_next = length(cam.centre.xyz + range * normalize(r * dir - cam.centre.xyz));
        const bool done = abs(r_next - r) <= 0.01 * r_next;
        r = r_next;
        if (done) return r;
    }
    return 0.0;  // no consistent surface from there (an occlusion edge)
}

// The surface along `dir` from the frame's range image: of the fixed points from the
// texel's prior surface and from the nearest trusted range, the nearer (where the camera
// sees past a near object's edge, the centre sees the object); the prior where neither
// converges. px: the camera pixel that sees it (where the prior is seen otherwise).
float surface_radius(CameraBlock cam, vec3 dir, float prior, inout vec2 px) {
    if (splice.depth.z <= 0.0) return prior;
    const ivec2 dsize = textureSize(frame_depth, 0);
    const float a = surface_search(cam, dir, prior, dsize), b = surface_search(cam, dir, splice.depth.y * 1.02, dsize);
    const float r = a > 0.0 && b > 0.0 ? min(a, b) : max(a, b);
    vec2 q_px;
    if (r <= 0.0 || !camera_pixel_from_centre(cam, r * dir - cam.centre.xyz, q_px)) return prior;
    px = q_px;
    return r;
}
#endif

void main() {
    // The block is read here, before any invocation returns: llvmpipe loads a uniform
    // block's member after control flow has diverged with a bounds-checked load per
    // invocation (~20 instructions per float), before it with one load (docs/performance.md).
    const CameraBlock cam = splice.cam;
    const ivec4 rect = splice.rect;
    const int atlas_w = splice.atlas_size.x, atlas_h = splice.atlas_size.y;
    const uvec2 stamp = splice.stamp.xy;

    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (g.x >= rect.z || g.y >= rect.w) return;
    // Footprint rectangles lie inside the atlas (one each side of the seam: TexelRect), so
    // no wrap is needed here; a `%` was one integer division per invocation on llvmpipe.
    ivec2 t = rect.xy + g;

    vec3 dir = atlas_direction(vec2(t) + 0.5, vec2(atlas_w, atlas_h));
    vec2 px;
#ifdef DEPTH
    // The texel's prior surface (the sphere's where nothing better is known).
    const int depth_scale = int(splice.depth.w);
    const ivec2 td = t / depth_scale;
    const float prior = 1.0 / max(imageLoad(atlas_depth, td).r, 1e-4);
    if (!camera_pixel_from_centre(cam, prior * dir - cam.centre.xyz, px)) return;
    const float radius = surface_radius(cam, dir, prior, px);
#else
    if (!camera_pixel(cam, dir, px)) return;
#endif
    float edge = image_edge_distance(cam, px);
    if (edge <= 0.0) return;

    // Newest on top: a frame that arrives late goes under newer content, so it fills only
    // what that left uncovered (a newer frame's feathered edge), and nothing where the
    // newer content covers the texel fully.
    const bool newer = !stamp_less(stamp, imageLoad(atlas_stamp, t).xy);
    vec4 old = imageLoad(atlas_color, t);
    if (!newer && old.a >= 1.0) return;

    // Feathered edges: the frame fades in over `feather` pixels from its border.
    float feather = cam.k3_size.w;
    float w = feather > 0.0 ? smoothstep(0.0, feather, edge) : 1.0;
    vec3 c = textureLod(frame, (px + 0.5) / cam.k3_size.yz, 0.0).rgb;

    // "Over" (or "under") compositing in straight alpha: alpha is coverage (0 = never
    // seen). Either gives what splicing in capture order would: the order frames
    // arrive in does not show.
    float a = w + old.a * (1.0 - w);
    vec3 rgb = newer ? c * w + old.rgb * old.a * (1.0 - w) : old.rgb * old.a + c * w * (1.0 - old.a);
    imageStore(atlas_color, t, vec4(rgb / max(a, 1e-6), a));
    if (newer) imageStore(atlas_stamp, t, uvec4(stamp, 0u, 0u));
#ifdef DEPTH
    // The texel's depth is the frame's that gives most of its colour: a newer frame's
    // feathered edge leaves the depth under it.
    // (A depth texel is written by its centre colour texel alone: one answer, not a race.)
    const bool depth_centre = all(equal(t - td * depth_scale, ivec2(depth_scale / 2)));
    if (newer && depth_centre && radius != prior && (w >= 0.5 || old.a < 0.5))
        imageStore(atlas_depth, td, vec4(1.0 / radius, 0.0, 0.0, 0.0));
#endif
}
