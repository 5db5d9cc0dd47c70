#version 450
// Stereo pass: each HMD pixel's lens ray, rotated by the current HMD orientation,
// looks up the eye's panorama atlas (panoramic mode) or, with DIRECT_MODE, the eye's
// newest frame held in front of the eye (the paper's baseline).
// Variants (compile-time, because a uniform branch still costs both sides on llvmpipe):
//   CHROMATIC          one lookup per colour channel
//   DIRECT_MODE        the newest frame head-locked instead of the atlas
//   OVERLAY_FOOTPRINT  outline of the newest frame (the paper's orange box)
//   OVERLAY_AGE_TINT   older content turns blue
//   INTERPOLATED_LOOKUP the atlas coordinates come interpolated from the lens grid's
//                      vertices (lens_grid.vert.glsl) instead of from each pixel's ray;
//                      with DIRECT_MODE, the newest frame's camera coordinates (direct
//                      mode's fixed grid, renderer/cpu/direct_lens_grid.hpp)
//   INTERPOLATED_DIRECTION the rays' directions come interpolated from the vertices and
//                      each pixel maps its own to the atlas (near the poles)
//   UNSEEN_ONLY        with either: the cell looks only at never-filled atlas (in direct
//                      mode: outside the newest frame), so it draws the unseen grid
//                      without the lookups (which would read zeros)
//   DIRECT_BORDER      direct mode's interpolated cells across the newest frame's border:
//                      each pixel tests its camera coordinates against it
//   COVERED            with INTERPOLATED_LOOKUP: every lookup of the cell reads fully
//                      covered atlas (renderer/cpu/atlas_coverage.hpp), so no unseen-grid blend
//   QUADRATIC_BLOCKS   with INTERPOLATED_LOOKUP (panoramic): merged blocks bend their
//                      interpolated coordinates quadratically (lens_grid.vert.glsl)
//   DEPTH              panoramic: each lookup moves from the proxy sphere to the surface the
//                      atlas's inverse range names, seen from where the eye is now
//                      (docs/depth.md; core/depth.cpp's view_direction_with_depth); on
//                      interpolated cells the move found at the vertices, interpolated
//   DEPTH_EDGE         with DEPTH and INTERPOLATED_LOOKUP: cells over an object's edge find
//                      each pixel's move from its own depth lookups
#include "bindings.inc.glsl"
#include "frames.inc.glsl"
#include "camera_model.inc.glsl"
#include "stamp.inc.glsl"
#include "hmd_lens.inc.glsl"
#include "eye_pass_block.inc.glsl"
#ifdef DEPTH
#include "depth.inc.glsl"
#endif

layout(location = 0) out vec4 out_color;
#define LENS_GRID_VARYING in
#include "lens_grid_varyings.inc.glsl"

layout(binding = BINDING_STEREO_ATLAS_COLOR) uniform sampler2D atlas_color;   // linear, repeats across the seam
layout(binding = BINDING_STEREO_ATLAS_STAMP) uniform usampler2D atlas_stamp;  // nearest
layout(binding = BINDING_STEREO_NEWEST_FRAME) uniform sampler2D newest_frame;  // linear, clamped
#ifdef DEPTH
layout(binding = BINDING_STEREO_ATLAS_DEPTH) uniform sampler2D atlas_depth;  // inverse range 1/m, linear

float inverse_range_at(vec2 uv) { return trusted_inverse_range(textureLod(atlas_depth, uv, 0.0).r, pass.depth.y); }

// The green ray's inverse range by fixed-point iteration from the sphere's direction:
// look up w where the ray is now, move to where the ray is 1/w from the centre. Two
// lookups (view_direction_with_depth's iterations = 2). Updates dir.
float surface_inverse_range(vec3 ray, inout vec3 dir) {
    const vec3 eye = pass.eye_origin.xyz;
    float wa = 0.0;
    vec3 da = dir;
    for (int i = 0; i < 2; ++i) {
        wa = inverse_range_at(atlas_uv(da));
        da = sphere_direction(eye, ray, wa > 0.0 ? 1.0 / wa : 0.0);
    }
    // From the nearest trusted surface too: a near object the ray meets first is a
    // consistent surface nearer than the one found from the sphere behind it.
    vec3 db = sphere_direction(eye, ray, 1.0 / pass.depth.y);
    const float wb = inverse_range_at(atlas_uv(db));
    db = sphere_direction(eye, ray, wb > 0.0 ? 1.0 / wb : 0.0);
    const float wb2 = inverse_range_at(atlas_uv(db));
    const bool nearer = wb > wa * 1.05 && abs(wb2 - wb) <= 0.03 * wb;
    dir = nearer ? db : da;
    return nearer ? wb : wa;
}
#if defined(DEPTH_EDGE) && !defined(UNSEEN_ONLY)
// The same on interpolated coordinates: the vertices' parallax polynomial stands in for
// the ray (renderer/cpu/depth_parallax.hpp). Returns the move from the sphere's uv.
vec2 surface_shift(vec2 uv) {
    const float w_r = pass.depth.x;
    vec2 sa = parallax_shift(inverse_range_at(uv) - w_r, v_depth_a, v_depth_b, v_depth_c, v_depth_d);
    const float wa = inverse_range_at(uv + sa);
    sa = parallax_shift(wa - w_r, v_depth_a, v_depth_b, v_depth_c, v_depth_d);
    // From the nearest trusted surface too (surface_inverse_range says why).
    vec2 sb = parallax_shift(pass.depth.y - w_r, v_depth_a, v_depth_b, v_depth_c, v_depth_d);
    const float wb = inverse_range_at(uv + sb);
    sb = parallax_shift(wb - w_r, v_depth_a, v_depth_b, v_depth_c, v_depth_d);
    const float wb2 = inverse_range_at(uv + sb);
    return wb > wa * 1.05 && abs(wb2 - wb) <= 0.03 * wb ? sb : sa;
}
#endif
#if !defined(INTERPOLATED_LOOKUP)
// The green ray's inverse range, found by its first lookup, reused by red and blue.
float view_w = -1.0;
#endif
#endif

vec3 world_ray(vec2 tangent) {
    // REP-103 eye ray: x forward, y left (tangent x is to the right), z up.
    return mat3(pass.R_world_view) * vec3(1.0, -tangent.x, tangent.y);
}

vec3 unseen_grid(vec2 ll_deg) {
    // A neutral dark grid of lon/lat lines where no frame has reached yet.
    vec2 cell = ll_deg / pass.age.z;
    vec2 dist = abs(fract(cell + 0.5) - 0.5) / max(fwidth(cell), vec2(1e-4));
    float line = 1.0 - clamp(min(dist.x, dist.y) - 0.5, 0.0, 1.0);
    return mix(vec3(0.055), vec3(0.16), line);
}

// Direct mode: how much of a pixel the newest frame covers, from its camera pixel's distance
// inside the image border; a ramp one camera pixel wide antialiases the border (as
// renderer/cpu/direct_lens_grid.hpp's kDirectEdgeRampPx).
float direct_cover(float edge) { return clamp(edge, 0.0, 1.0); }

// Colour of the view in direction `ray` (world): rgb and coverage.
vec4 view_sample(vec3 ray, out vec3 dir) {
#ifdef DIRECT_MODE
    dir = normalize(ray);
    vec2 px;
    if (pass.newest.limits.y == 0.0 || !camera_pixel(pass.newest, dir, px)) return vec4(0.0);
    float edge = image_edge_distance(pass.newest, px);
    if (edge <= 0.0) return vec4(0.0);
    return vec4(textureLod(newest_frame, (px + 0.5) / pass.newest.k3_size.yz, 0.0).rgb, direct_cover(edge));
#else
    dir = sphere_direction(pass.eye_origin.xyz, ray, pass.eye_origin.w);
#if defined(DEPTH) && !defined(INTERPOLATED_LOOKUP)
    if (view_w < 0.0)
        view_w = surface_inverse_range(ray, dir);
    else
        dir = sphere_direction(pass.eye_origin.xyz, ray, view_w > 0.0 ? 1.0 / view_w : 0.0);
#endif
    return textureLod(atlas_color, atlas_uv(dir), 0.0);
#endif
}

#if defined(DIRECT_MODE) && defined(INTERPOLATED_LOOKUP)
// Direct mode's grid cells: the newest frame at interpolated camera coordinates. Inside
// cells are covered at every pixel; border cells test each pixel against the border.
vec4 direct_sample(vec2 uv) {
    vec3 c = textureLod(newest_frame, uv, 0.0).rgb;
#ifdef DIRECT_BORDER
    return vec4(c, direct_cover(image_edge_distance(pass.newest, uv * pass.newest.k3_size.yz - 0.5)));
#else
    return vec4(c, 1.0);
#endif
}
#endif

void main() {
#if defined(INTERPOLATED_LOOKUP) || defined(INTERPOLATED_DIRECTION)
#ifdef INTERPOLATED_DIRECTION
    vec3 dir = normalize(v_dir_g);
#if defined(DEPTH) && !defined(UNSEEN_ONLY)
    // The rays from where the eye is, through the sphere points the vertices give.
    const vec3 eye = pass.eye_origin.xyz;
    const float radius = pass.eye_origin.w;
    const float w = surface_inverse_range(normalize(radius * dir - eye), dir);
    const float r_w = w > 0.0 ? 1.0 / w : 0.0;
    vec2 uv_g = atlas_uv(dir);
    vec2 uv_r = atlas_uv(sphere_direction(eye, radius * normalize(v_dir_r) - eye, r_w));
    vec2 uv_b = atlas_uv(sphere_direction(eye, radius * normalize(v_dir_b) - eye, r_w));
#else
    vec2 uv_g = atlas_uv(dir), uv_r = atlas_uv(v_dir_r), uv_b = atlas_uv(v_dir_b);
#endif
#else
#ifdef QUADRATIC_BLOCKS
    // precise: the same arithmetic whatever else the variant computes (an unseen cell's
    // variant without lookups must draw the same grid lines to the bit).
    precise vec2 bend = v_bary.x * v_bend_p + v_bary.y * v_bend_q;
    precise vec2 uv_g = v_uv_g + bend, uv_r = v_uv_r + bend, uv_b = v_uv_b + bend;
#else
    vec2 uv_g = v_uv_g, uv_r = v_uv_r, uv_b = v_uv_b;
#endif
#if defined(DEPTH) && !defined(UNSEEN_ONLY)
    {
#ifdef DEPTH_EDGE
        const vec2 shift = surface_shift(uv_g);
#else
        const vec2 shift = v_depth_shift;
#endif
        uv_g += shift;
        uv_r += shift;
        uv_b += shift;
    }
#endif
#endif
#ifdef UNSEEN_ONLY
    const vec4 g = vec4(0.0), r = g, b = g;  // what the lookups would read there
#elif defined(DIRECT_MODE)
    const vec4 g = direct_sample(uv_g);
#ifdef CHROMATIC
    const vec4 r = direct_sample(uv_r);
    const vec4 b = direct_sample(uv_b);
#endif
#else
    vec4 g = textureLod(atlas_color, uv_g, 0.0);
#ifdef CHROMATIC
    vec4 r = textureLod(atlas_color, uv_r, 0.0);
    vec4 b = textureLod(atlas_color, uv_b, 0.0);
#endif
#endif
#if defined(DIRECT_MODE) && (defined(DIRECT_BORDER) || defined(UNSEEN_ONLY))
    const vec2 ll_uv = v_view_uv;
#else
    const vec2 ll_uv = uv_g;  // (direct mode's inside cells: unused, every pixel is covered)
#endif
    vec2 ll_deg = vec2((0.5 - ll_uv.x) * 360.0, (0.5 - ll_uv.y) * 180.0);
#else
    // Panel pixel of this eye (x right, y down): the viewport origin is bottom-left.
    vec2 panel_px = vec2(gl_FragCoord.x - pass.viewport.x, pass.viewport.w - (gl_FragCoord.y - pass.viewport.y));
    vec3 dir;
    vec4 g = view_sample(world_ray(lens_tangent(pass.lens, panel_px, pass.lens.aberration.y)), dir);
#ifdef CHROMATIC
    vec3 dir_r, dir_b;
    vec4 r = view_sample(world_ray(lens_tangent(pass.lens, panel_px, pass.lens.aberration.x)), dir_r);
    vec4 b = view_sample(world_ray(lens_tangent(pass.lens, panel_px, pass.lens.aberration.z)), dir_b);
#endif
    vec2 ll_deg = vec2(atan(dir.y, dir.x), atan(dir.z, length(dir.xy))) * (180.0 / PI);
#endif
#ifdef CHROMATIC
    vec3 rgb = vec3(r.r, g.g, b.b);
    vec3 cover = vec3(r.a, g.a, b.a);
#else
    vec3 rgb = g.rgb;
    vec3 cover = vec3(g.a);
#endif
    // The grid only where some channel is not fully covered (COVERED: nowhere in the cell;
    // llvmpipe pays for the grid wherever the test is compiled in).
    vec3 color = rgb;
#ifndef COVERED
    if (min(cover.r, min(cover.g, cover.b)) < 1.0) color = mix(unseen_grid(ll_deg), rgb, cover);
#endif

#if defined(OVERLAY_AGE_TINT) && !defined(DIRECT_MODE)
    if (g.a > 0.0) {
        // Older content turns blue: how long ago this texel was captured.
        ivec2 size = pass.atlas_flags.xy;
#if !defined(INTERPOLATED_LOOKUP) && !defined(INTERPOLATED_DIRECTION)
        vec2 uv_g = atlas_uv(dir);
#endif
        ivec2 t = ivec2(mod(uv_g * vec2(size), vec2(size)));
        float age_s = stamp_seconds_between(pass.now.xy, texelFetch(atlas_stamp, t, 0).xy);
        float k = clamp(age_s / max(pass.age.x, 1e-3), 0.0, 1.0) * pass.age.y;
        color = mix(color, vec3(0.15, 0.35, 1.0) * dot(color, vec3(0.333)) * 1.6, k);
    }
#endif
#ifdef OVERLAY_FOOTPRINT
    if (pass.newest.limits.y != 0.0) {
        // The newest frame's outline (the paper's orange box).
#ifdef INTERPOLATED_LOOKUP
        vec2 px = v_cam_px;
        if (v_cam_seen > 0.999) {
#else
        vec2 px;
        if (camera_pixel(pass.newest, dir, px)) {
#endif
            // A band of half-width age.w about the border, its edges antialiased over one
            // camera pixel (a hard edge crawls as the view moves by fractions of a pixel).
            float e = abs(image_edge_distance(pass.newest, px));
            color = mix(color, vec3(1.0, 0.55, 0.0), clamp(pass.age.w - e + 0.5, 0.0, 1.0));
        }
    }
#endif
    out_color = vec4(color, 1.0);
}
