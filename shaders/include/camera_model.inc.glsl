// OpenCV pinhole + Brown-Conrady distortion; mirrors core/camera_model.cpp and
// core/panorama_geometry.cpp (camera_pixel_for_direction).
#ifndef CAMERA_MODEL_INC_GLSL
#define CAMERA_MODEL_INC_GLSL

// std140 layout mirrored by renderer/include/panoview/renderer/pass_params.hpp (CameraBlock).
struct CameraBlock {
    mat4 R_cam_world;   // world (REP-103) -> OpenCV camera axes, upper 3x3
    vec4 centre;        // xyz: camera centre relative to the sphere centre; w: sphere radius
    vec4 focal_centre;  // fx, fy, cx, cy
    vec4 k;             // k1, k2, p1, p2
    vec4 k3_size;       // k3, width, height, feather width in pixels
    vec4 limits;        // x: largest undistorted r^2 of the calibrated field; y: has a frame
};

vec2 distort_normalized(CameraBlock c, vec2 p) {
    float r2 = dot(p, p);
    float radial = 1.0 + r2 * (c.k.x + r2 * (c.k.y + r2 * c.k3_size.x));
    return vec2(p.x * radial + 2.0 * c.k.z * p.x * p.y + c.k.w * (r2 + 2.0 * p.x * p.x),
                p.y * radial + c.k.z * (r2 + 2.0 * p.y * p.y) + 2.0 * c.k.w * p.x * p.y);
}

// Pixel of the camera that sees world vector `p` from its centre; false when it is
// behind the camera or outside the calibrated field (where the polynomial may fold back).
bool camera_pixel_from_centre(CameraBlock c, vec3 p, out vec2 px) {
    vec3 q = mat3(c.R_cam_world) * p;
    px = vec2(-1e9);
    if (q.z <= 1e-6) return false;
    vec2 n = q.xy / q.z;
    if (dot(n, n) > c.limits.x) return false;
    vec2 d = distort_normalized(c, n);
    px = c.focal_centre.xy * d + c.focal_centre.zw;
    return true;
}

// Pixel of the camera that sees sphere direction `dir` (camera_pixel_for_direction).
bool camera_pixel(CameraBlock c, vec3 dir, out vec2 px) {
    return camera_pixel_from_centre(c, c.centre.w > 0.0 ? c.centre.w * dir - c.centre.xyz : dir, px);
}

// Signed distance (pixels) from a pixel position to the image border; > 0 inside.
float image_edge_distance(CameraBlock c, vec2 px) {
    vec2 lo = px + 0.5;
    vec2 hi = c.k3_size.yz - 0.5 - px;
    return min(min(lo.x, lo.y), min(hi.x, hi.y));
}

#endif
