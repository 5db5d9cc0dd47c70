// The depth-aware panorama's shared pieces (docs/depth.md); mirror core/depth.cpp and
// renderer/cpu/depth_parallax.cpp.
#ifndef DEPTH_INC_GLSL
#define DEPTH_INC_GLSL

// An atlas inverse range as the view trusts it: never beyond infinity (0), never nearer
// than the nearest range depth is trusted at.
float trusted_inverse_range(float w, float w_near) { return clamp(w, 0.0, w_near); }

// A lens-grid vertex's parallax polynomial: how far its atlas coordinates move from the
// sphere's as the surface's inverse range moves by x from the sphere's (a quartic without
// constant, renderer/cpu/depth_parallax.hpp's ParallaxFit::shift).
vec2 parallax_shift(float x, vec2 a, vec2 b, vec2 c, vec2 d) { return x * (a + x * (b + x * (c + x * d))); }

#endif
