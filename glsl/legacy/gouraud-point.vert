#version 120
// Per-vertex lighting, a point light with attenuation, a local viewer.
#define LIGHTS 1
#define VIEWER(e) normalize(e)
#include "gl21-lighting.glsl"

void main() {
    vec3 n = normalize(gl_NormalMatrix * gl_Normal);
    vec3 e = -vec3(gl_ModelViewMatrix * gl_Vertex);
    gl_FrontColor = glLighting(n, e);
    gl_Position = ftransform();
}
