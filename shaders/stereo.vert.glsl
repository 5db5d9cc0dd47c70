#version 450
// Stereo pass vertex stage: one triangle covering the eye's viewport; the fragment stage
// evaluates the lens per pixel.
layout(location = 0) out vec2 v_ndc;

void main() {
    vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    v_ndc = p;
    gl_Position = vec4(p, 0.0, 1.0);
}
