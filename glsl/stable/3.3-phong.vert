#version 330

// Stable variant of ../3.3-phong.vert (shadercheck stability): the same
// lighting model, with the hard cases of the precision notes guarded (safe
// normalize). Every fix is marked `Fix`; ordinary pixels are unchanged within
// the bound.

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

out Data { // all computed in camera space
    vec3 normal;
    vec3 eye;
    vec3 lightDir;
} DataOut;

// Fix (safe normalize): scaled by its largest component first, so that
// dot() stays finite for a light 1e20 away or the normal matrix of a
// near-singular model (1e20), and above f32's smallest normal for a short
// normal; a zero vector gives 0 (unlit) where normalize(0) is undefined
// (NaN on lavapipe).
vec3 safeNormalize(vec3 x) {
    float m = max(max(abs(x.x), abs(x.y)), max(abs(x.z), 1e-30));
    vec3 y = x / m;
    return y * inversesqrt(max(dot(y, y), 1e-20));
}

void main () {

    DataOut.normal = safeNormalize(Matrix.normal * normal);
    DataOut.lightDir = vec3(Matrix.view * Light.dir);
    DataOut.eye = -vec3(Matrix.viewModel * position);

    gl_Position = Matrix.pvm * position;
}
