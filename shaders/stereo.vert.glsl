#version 450
// Stereo pass vertex stage: one eye's distortion mesh (baked on the CPU by
// core bake_lens_mesh). Tangents per colour channel are interpolated to the fragment.
layout(location = 0) in vec2 ndc;
layout(location = 1) in vec2 tan_r;
layout(location = 2) in vec2 tan_g;
layout(location = 3) in vec2 tan_b;

layout(location = 0) out vec2 v_tan_r;
layout(location = 1) out vec2 v_tan_g;
layout(location = 2) out vec2 v_tan_b;

void main() {
    v_tan_r = tan_r;
    v_tan_g = tan_g;
    v_tan_b = tan_b;
    gl_Position = vec4(ndc, 0.0, 1.0);
}
