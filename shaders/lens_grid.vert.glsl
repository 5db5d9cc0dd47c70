#version 450
// The stereo pass's vertex stage: cells of the lens grid (renderer/cpu/lens_grid.hpp) pulled from
// storage buffers by gl_VertexID, six vertices per cell. With INTERPOLATED_LOOKUP each
// vertex also hands its exact per-channel atlas coordinates to the fragment stage, which
// then only interpolates them; with INTERPOLATED_DIRECTION it hands on their directions
// (cells near the poles, where coordinates bend too hard to interpolate); with neither,
// the fragment stage computes every pixel's ray. In direct mode the vertices carry the
// newest frame's camera coordinates instead (renderer/cpu/direct_lens_grid.hpp), read the same
// way, and the view's own coordinates come beside the outline's camera pixels.
// QUADRATIC_BLOCKS (panoramic INTERPOLATED_LOOKUP): a block flagged quadratic (bit 30)
// interpolates through its corners and the grid vertices halfway along its triangle's
// edges (renderer/cpu/lens_grid.hpp's lens_grid_interpolate, the CPU reference); the renderer
// draws only those with this variant, the linear ones without its per-pixel bend.
#include "bindings.inc.glsl"
#include "eye_pass_block.inc.glsl"
#include "frames.inc.glsl"

struct GridVertex {
    vec4 px_uv_r;  // panel px (x right, y down), red atlas uv
    vec4 uv_g_b;   // green, blue atlas uv
};
layout(std430, binding = BINDING_GRID_VERTICES) readonly buffer GridVertices { GridVertex grid_vertices[]; };
// Top-left vertex per cell (bits 0-27) and its merge level (bits 28-29: the cell spans
// 2^level grid cells each way, renderer/cpu/lens_grid.hpp); kWholeViewport instead draws the eye's
// whole viewport as one cell (an eye without interpolated cells: fewer, larger triangles
// cost less).
layout(std430, binding = BINDING_GRID_CELLS) readonly buffer GridCells { uint grid_cells[]; };
const uint kWholeViewport = 0x80000000u;

#if defined(OVERLAY_FOOTPRINT) || defined(DIRECT_MODE)
// The outline's camera pixels, computed once per grid vertex on the CPU
// (panorama_renderer.cpp, the same model as camera_pixel): xy the pixel, z 1 where seen.
// Direct mode's grid (renderer/cpu/direct_lens_grid.hpp): xy the pixel, zw the view's own atlas
// coordinates; its interpolated cells are seen at every corner.
layout(std430, binding = BINDING_GRID_CAMERA) readonly buffer GridCamera { vec4 grid_camera[]; };
#endif
#if defined(DEPTH) && defined(INTERPOLATED_LOOKUP)
#include "depth.inc.glsl"
// Per vertex two vec4: the green ray's parallax polynomial (a.xy, b.xy), (c.xy, d.xy).
layout(std430, binding = BINDING_GRID_DEPTH) readonly buffer GridDepth { vec4 grid_depth[]; };
layout(binding = BINDING_STEREO_ATLAS_DEPTH) uniform sampler2D atlas_depth;  // inverse range 1/m, linear
#endif
#define LENS_GRID_VARYING out
#include "lens_grid_varyings.inc.glsl"

// Two triangles per cell, (c00, c10, c11) and (c00, c11, c01), as lens_grid.cpp estimates.
const ivec2 kCorner[6] = ivec2[6](ivec2(0, 0), ivec2(1, 0), ivec2(1, 1), ivec2(0, 0), ivec2(1, 1), ivec2(0, 1));

void main() {
    const uint cell = grid_cells[gl_VertexID / 6];
    const ivec2 c = kCorner[gl_VertexID % 6];
#if !defined(INTERPOLATED_LOOKUP) && !defined(INTERPOLATED_DIRECTION)
    if (cell == kWholeViewport) {
        gl_Position = vec4(vec2(c.x, -c.y) * 2.0 - vec2(1.0, -1.0), 0.0, 1.0);
        return;
    }
#endif
    const uint k00 = uint(pass.grid.y) + (cell & 0x0fffffffu);  // (bit 30: a quadratic block)
    const int span = 1 << int((cell >> 28) & 3u);
    const uint k = k00 + uint((c.x + c.y * pass.grid.x) * span);
    const GridVertex v = grid_vertices[k];
    const vec2 px = v.px_uv_r.xy;
    gl_Position = vec4(px.x / pass.viewport.z * 2.0 - 1.0, 1.0 - px.y / pass.viewport.w * 2.0, 0.0, 1.0);
#ifdef INTERPOLATED_LOOKUP
    // u wraps: unwrap every corner relative to the cell's first, so a cell across the
    // +-180 degree seam interpolates the short way (the sampler repeats in u).
    const float u0 = grid_vertices[k00].uv_g_b.x;
    v_uv_r = vec2(u0 + (v.px_uv_r.z - u0) - round(v.px_uv_r.z - u0), v.px_uv_r.w);
    v_uv_g = vec2(u0 + (v.uv_g_b.x - u0) - round(v.uv_g_b.x - u0), v.uv_g_b.y);
    v_uv_b = vec2(u0 + (v.uv_g_b.z - u0) - round(v.uv_g_b.z - u0), v.uv_g_b.w);
#ifdef QUADRATIC_BLOCKS
    // On the triangle (A, B, C) with weights (a, b, c), the quadratic is the linear
    // interpolation plus ab D_AB + bc D_BC + ac D_AC, D_XY four times green's bend at the
    // edge's midpoint (its value less the mean of its ends). With a = 1 - b - c that is
    // linear in (b, c), folded into B's and C's values here, plus b P + c Q with
    // P = -D_AB b + (D_BC - D_AB - D_AC) c and Q = -D_AC c: three interpolated inputs
    // and two multiply-adds per pixel, fewer than the six bends as flat inputs.
    const int corner = gl_VertexID % 3;
    v_bary = corner == 1 ? vec2(1.0, 0.0) : corner == 2 ? vec2(0.0, 1.0) : vec2(0.0);
    v_bend_p = vec2(0.0);
    v_bend_q = vec2(0.0);
    if ((cell & 0x40000000u) != 0u) {  // a quadratic block (renderer/cpu/lens_grid.hpp)
        // The triangle's corners and its edges AB, BC, AC as (first, second) corner.
        const bool upper = (gl_VertexID % 6) < 3;
        const ivec2 tri[3] = ivec2[3](ivec2(0), upper ? ivec2(span, 0) : ivec2(span), upper ? ivec2(span) : ivec2(0, span));
        const ivec2 edges[3] = ivec2[3](ivec2(0, 1), ivec2(1, 2), ivec2(0, 2));
        vec2 D[3];
        for (int e = 0; e < 3; ++e) {
            const ivec2 p = tri[edges[e].x], q = tri[edges[e].y], m = (p + q) / 2;
            vec2 gp = grid_vertices[k00 + uint(p.x + p.y * pass.grid.x)].uv_g_b.xy;
            vec2 gq = grid_vertices[k00 + uint(q.x + q.y * pass.grid.x)].uv_g_b.xy;
            vec2 gm = grid_vertices[k00 + uint(m.x + m.y * pass.grid.x)].uv_g_b.xy;
            gp.x -= round(gp.x - u0);
            gq.x -= round(gq.x - u0);
            gm.x -= round(gm.x - u0);
            D[e] = 4.0 * (gm - 0.5 * (gp + gq));
        }
        const vec2 fold = corner == 1 ? D[0] : corner == 2 ? D[2] : vec2(0.0);
        v_uv_r += fold;
        v_uv_g += fold;
        v_uv_b += fold;
        v_bend_p = corner == 1 ? -D[0] : corner == 2 ? D[1] - D[0] - D[2] : vec2(0.0);
        v_bend_q = corner == 2 ? -D[2] : vec2(0.0);
    }
#endif
#ifdef DEPTH
    {
#ifdef DEPTH_EDGE
        v_depth_a = grid_depth[2u * k].xy;
        v_depth_b = grid_depth[2u * k].zw;
        v_depth_c = grid_depth[2u * k + 1u].xy;
        v_depth_d = grid_depth[2u * k + 1u].zw;
#else
        // The fixed point at the vertex, exactly (core/depth.cpp's view_direction_with_depth):
        // the eye's ray through the sphere point the vertex looks up, to its surface.
        const vec2 uv = v.uv_g_b.xy;
        const vec3 eye = pass.eye_origin.xyz;
        const vec3 ray = normalize(pass.eye_origin.w * atlas_direction(uv, vec2(1.0)) - eye);
        vec3 dir = atlas_direction(uv, vec2(1.0));
        float wa = 0.0;
        for (int i = 0; i < 2; ++i) {
            wa = trusted_inverse_range(textureLod(atlas_depth, atlas_uv(dir), 0.0).r, pass.depth.y);
            dir = sphere_direction(eye, ray, wa > 0.0 ? 1.0 / wa : 0.0);
        }
        // From the nearest trusted surface too (stereo.frag.glsl's surface_inverse_range).
        vec3 db = sphere_direction(eye, ray, 1.0 / pass.depth.y);
        const float wb = trusted_inverse_range(textureLod(atlas_depth, atlas_uv(db), 0.0).r, pass.depth.y);
        db = sphere_direction(eye, ray, wb > 0.0 ? 1.0 / wb : 0.0);
        const float wb2 = trusted_inverse_range(textureLod(atlas_depth, atlas_uv(db), 0.0).r, pass.depth.y);
        if (wb > wa * 1.05 && abs(wb2 - wb) <= 0.03 * wb) dir = db;
        vec2 s = atlas_uv(dir) - uv;
        s.x -= round(s.x);  // (uv's u is unwrapped across the cell)
        v_depth_shift = s;
#endif
    }
#endif
#ifdef OVERLAY_FOOTPRINT
    v_cam_px = grid_camera[k].xy;
#ifdef DIRECT_MODE
    v_cam_seen = 1.0;
#else
    v_cam_seen = grid_camera[k].z;
#endif
#endif
#if defined(DIRECT_MODE) && (defined(DIRECT_BORDER) || defined(UNSEEN_ONLY))
    v_view_uv = grid_camera[k].zw;
#endif
#endif
#ifdef INTERPOLATED_DIRECTION
    v_dir_r = atlas_direction(v.px_uv_r.zw, vec2(1.0));
    v_dir_g = atlas_direction(v.uv_g_b.xy, vec2(1.0));
    v_dir_b = atlas_direction(v.uv_g_b.zw, vec2(1.0));
#endif
}
