#version 330

// Stable variant of ../3-directional-diffuse.vert (shadercheck stability):
// the same lighting model, with the hard cases of the precision notes guarded
// (safe normalize). Every fix is marked `Fix`; ordinary pixels are unchanged
// within the bound.

layout (std140) uniform Matrices {
    mat4 pvm;
    mat4 viewModel;
    mat4 view;
    mat3 normal;
} Matrix;

layout (std140) uniform Materials {
    vec4 diffuse;
    vec4 ambient;
    vec4 specular;
    vec4 emissive;
    float shininess;
    int texCount;
} Material;

layout (std140) uniform Lights {
    vec4 dir; // world space
} Light;

in vec4 position; // local space
in vec3 normal; // local space

out Data {
    vec4 color;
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
    // transform both vectors to camera space
    // and normalize them
    vec3 n = safeNormalize(Matrix.normal * normal);
    vec3 l = safeNormalize(vec3(Matrix.view * Light.dir));

    // compute the intensity as the dot product
    // the max prevents negative intensity values
    float intensity = max(dot(n, l), 0.0);

    DataOut.color = intensity * Material.diffuse;

    gl_Position = Matrix.pvm * position;
}
