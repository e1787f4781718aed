#version 120
// Per-pixel lighting, a point and a spot light, a local viewer.
#define LIGHTS 2
#define VIEWER(e) normalize(e)
#include "gl21-lighting.glsl"

varying vec3 normal;
varying vec3 eye;

void main() {
    gl_FragColor = glLighting(normalize(normal), eye);
}
