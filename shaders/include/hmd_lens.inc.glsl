// HMD lens model (OpenHMD's "universal" radial polynomial with per-channel aberration
// scales); mirrors core/hmd_profile.cpp lens_tangent(). Evaluated per pixel: on
// llvmpipe this costs less than interpolating a baked mesh fine enough to be exact
// (docs/performance.md).
#ifndef HMD_LENS_INC_GLSL
#define HMD_LENS_INC_GLSL

// std140, mirrored by renderer/include/panoview/renderer/pass_params.hpp (LensBlock).
struct LensBlock {
    vec4 centre_scale;  // lens centre (m, from the viewport's top-left, y down); metres per pixel x, y
    vec4 k;             // universal distortion k0..k3: scale(r) = k3 + k2 r + k1 r^2 + k0 r^3
    vec4 aberration;    // r, g, b scales; w: warp scale (m)
    vec4 screen;        // x: eye-to-screen distance (m)
};

// Panel pixel position (x right, y down, pixel centres at +0.5) -> tangent (right, up)
// for a colour channel's aberration scale.
vec2 lens_tangent(LensBlock l, vec2 panel_px, float aberration) {
    vec2 m = vec2(panel_px.x * l.centre_scale.z - l.centre_scale.x,
                  l.centre_scale.y - panel_px.y * l.centre_scale.w);
    vec2 r = m / l.aberration.w;
    float rm = length(r);
    float scale = l.k.w + rm * (l.k.z + rm * (l.k.y + rm * l.k.x));
    return r * (scale * aberration) * (l.aberration.w / l.screen.x);
}

#endif
