#version 110
// Per-vertex lighting, one directional light, GL's infinite viewer.
#define LIGHTS 1
#define VIEWER(e) vec3(0.0, 0.0, 1.0)
#include "gl21-lighting.glsl"

void main() {
    vec3 n = normalize(gl_NormalMatrix * gl_Normal);
    vec3 e = -vec3(gl_ModelViewMatrix * gl_Vertex);
    gl_FrontColor = glLighting(n, e);
    gl_Position = ftransform();
}
