#version 330

layout (std140) uniform Matrices {
    mat4 pvm;
    mat4 viewModel;
    mat4 view;
    mat3 normal;
} Matrix;

layout (std140) uniform Materials {
    vec4 diffuse;
    vec4 ambient;
} Material;

layout (std140) uniform Lights {
    vec4 dir; // world space
} Light;

in vec4 position; // local space
in vec3 normal; // local space

out Data {
    vec4 color;
} DataOut;

void main () {
    // transform both vectors to camera space
    // and normalize them
    vec3 n = normalize(Matrix.normal * normal);
    vec3 l = normalize(vec3(Matrix.view * Light.dir));

    // compute the intensity as the dot product
    // the max prevents negative intensity values
    float intensity = max(dot(n, l), 0.0);

    DataOut.color = intensity * Material.diffuse + Material.ambient;

    gl_Position = Matrix.pvm * position;
}
