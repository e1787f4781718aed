#version 120
// Per-pixel lighting, one directional light, GL's infinite viewer.
#define LIGHTS 1
#define VIEWER(e) vec3(0.0, 0.0, 1.0)
#include "gl21-lighting.glsl"

varying vec3 normal;
varying vec3 eye;

void main() {
    gl_FragColor = glLighting(normalize(normal), eye);
}
