#version 330

// The notes' per-pixel Blinn-Phong vertex shader (3.3) with a texture
// coordinate passed on, as the notes' `texCount` anticipates.
layout (std140) uniform Matrices {
    mat4 pvm;
    mat4 viewModel;
    mat4 view;
    mat3 normal;
} Matrix;

layout (std140) uniform Lights {
    vec4 dir;
} Light;

in vec4 position;
in vec3 normal;
in vec2 texCoord;

out Data { // all computed in camera space
    vec3 normal;
    vec3 eye;
    vec3 lightDir;
    vec2 texCoord;
} DataOut;

void main () {

    DataOut.normal = normalize(Matrix.normal * normal);
    DataOut.lightDir = vec3(Matrix.view * Light.dir);
    DataOut.eye = -vec3(Matrix.viewModel * position);
    DataOut.texCoord = texCoord;

    gl_Position = Matrix.pvm * position;
}
