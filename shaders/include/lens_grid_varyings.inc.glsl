#ifndef LENS_GRID_VARYINGS_INC
#define LENS_GRID_VARYINGS_INC
// What lens_grid.vert.glsl hands the stereo pass's fragment stage, declared once for
// both: include with LENS_GRID_VARYING defined as `out` (vertex) or `in` (fragment).
#ifdef INTERPOLATED_LOOKUP
// Exact per-channel atlas coordinates at the vertices, u unwrapped across the cell.
layout(location = 0) noperspective LENS_GRID_VARYING vec2 v_uv_r;
layout(location = 1) noperspective LENS_GRID_VARYING vec2 v_uv_g;
layout(location = 2) noperspective LENS_GRID_VARYING vec2 v_uv_b;
#ifdef QUADRATIC_BLOCKS
// A merged block's bend (lens_grid.vert.glsl): the triangle's weights of its second and
// third corner, and the two terms the fragment stage weights by them.
layout(location = 6) noperspective LENS_GRID_VARYING vec2 v_bary;
layout(location = 7) noperspective LENS_GRID_VARYING vec2 v_bend_p;
layout(location = 8) noperspective LENS_GRID_VARYING vec2 v_bend_q;
#endif
#ifdef DEPTH_EDGE
// The green ray's parallax polynomial (renderer/cpu/depth_parallax.hpp): its coordinates'
// move from the sphere's as the surface's inverse range moves from the sphere's.
layout(location = 9) noperspective LENS_GRID_VARYING vec2 v_depth_a;
layout(location = 10) noperspective LENS_GRID_VARYING vec2 v_depth_b;
layout(location = 11) noperspective LENS_GRID_VARYING vec2 v_depth_c;
layout(location = 12) noperspective LENS_GRID_VARYING vec2 v_depth_d;
#elif defined(DEPTH)
// The move to the surface, found at the vertex (cells whose depth varies too little to
// need each pixel's own).
layout(location = 9) noperspective LENS_GRID_VARYING vec2 v_depth_shift;
#endif
#ifdef OVERLAY_FOOTPRINT
// Where the newest frame's camera sees the green ray, for its outline: smooth across a
// cell, so interpolated like the atlas coordinates. v_cam_seen < 1 where some corner is
// behind the camera or outside its calibrated field (no outline there).
layout(location = 3) noperspective LENS_GRID_VARYING vec2 v_cam_px;
layout(location = 4) noperspective LENS_GRID_VARYING float v_cam_seen;
#endif
#endif
#if defined(DIRECT_MODE) && (defined(DIRECT_BORDER) || defined(UNSEEN_ONLY))
// Direct mode: the head-locked view's own atlas coordinates, for the unseen grid.
layout(location = 5) noperspective LENS_GRID_VARYING vec2 v_view_uv;
#endif
#ifdef INTERPOLATED_DIRECTION
// The rays' directions (cells near the poles, where coordinates bend too hard).
layout(location = 0) noperspective LENS_GRID_VARYING vec3 v_dir_r;
layout(location = 1) noperspective LENS_GRID_VARYING vec3 v_dir_g;
layout(location = 2) noperspective LENS_GRID_VARYING vec3 v_dir_b;
#endif
#endif
