#version 450
// One triangle covering the viewport (3 vertices, no attributes): the vertex stage of every
// per-pixel pass (the stereo pass, the simulated cameras' lens distortion).
layout(location = 0) out vec2 v_ndc;

void main() {
    vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    v_ndc = p;
    gl_Position = vec4(p, 0.0, 1.0);
}
