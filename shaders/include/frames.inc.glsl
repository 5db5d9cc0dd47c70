// Panorama frames (docs/frames.md); mirrors core/panorama_geometry.cpp.
// World axes REP-103: x forward, y left, z up. Atlas: lon 0 at the centre column,
// lon +180 at the left edge, lat +90 at the top row; texel (i,j) centre at (i+.5, j+.5).
#ifndef FRAMES_INC_GLSL
#define FRAMES_INC_GLSL

const float PI = 3.14159265358979;

vec3 direction_from_lon_lat(float lon, float lat) {
    float c = cos(lat);
    return vec3(c * cos(lon), c * sin(lon), sin(lat));
}

// Continuous atlas pixel -> unit direction.
vec3 atlas_direction(vec2 px, vec2 atlas_size) {
    float lon = (0.5 - px.x / atlas_size.x) * 2.0 * PI;
    float lat = (0.5 - px.y / atlas_size.y) * PI;
    return direction_from_lon_lat(lon, lat);
}

// Unit direction -> normalised atlas coordinates in [0,1]^2 (u wraps).
vec2 atlas_uv(vec3 d) {
    float lon = atan(d.y, d.x);
    float lat = atan(d.z, length(d.xy));
    return vec2(0.5 - lon / (2.0 * PI), 0.5 - lat / PI);
}

// Where a ray from `origin` (relative to the sphere centre) meets the panorama sphere,
// as a direction from the centre; radius <= 0 means infinitely far.
vec3 sphere_direction(vec3 origin, vec3 ray, float radius) {
    vec3 d = normalize(ray);
    if (radius <= 0.0) return d;
    float b = dot(origin, d);
    float c = dot(origin, origin) - radius * radius;
    float s = -b + sqrt(max(0.0, b * b - c));
    return normalize(origin + s * d);
}

#endif
