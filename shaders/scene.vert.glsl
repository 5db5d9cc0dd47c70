#version 450
// The simulated robot's scene, seen by a pinhole camera: world (REP-103) -> OpenCV camera
// -> clip space built from the intrinsics (robot/sim/src/scene_renderer.cpp).
#include "bindings.inc.glsl"
layout(location = 0) in vec3 position;  // world, metres
layout(location = 1) in vec2 uv;

layout(std140, binding = BINDING_SCENE_VIEW_BLOCK) uniform SceneViewBlock {
    mat4 clip_from_world;
    vec4 camera_centre;  // world, metres (RANGE)
} view;

layout(location = 0) out vec2 v_uv;
#ifdef RANGE
layout(location = 1) out vec3 v_from_camera;
#endif

void main() {
    v_uv = uv;
#ifdef RANGE
    v_from_camera = position - view.camera_centre.xyz;
#endif
    gl_Position = view.clip_from_world * vec4(position, 1.0);
}
