#version 330

// Flat variant of ../3.2-blinn-phong-gouraud-fixed.vert for `shadercheck
// tradeoff`: the same lighting per vertex, not interpolated.

layout (std140) uniform Matrices {
    mat4 pvm;
    mat4 viewModel;
    mat4 view; // the listing says mat3: fixed as in every other listing
    mat3 normal;
} Matrix;

layout (std140) uniform Materials {
    vec4 diffuse;
    vec4 ambient;
    vec4 specular;
    float shininess;
} Material;

layout (std140) uniform Lights {
    vec4 dir; // world space
} Light;

in vec4 position; // local space
in vec3 normal; // local space

// Flat shading: one colour per triangle, the provoking vertex's (GL's
// glShadeModel(GL_FLAT); Vulkan and WebGPU provoke with the first vertex).
flat out vec4 color;

void main () {

    vec4 spec = vec4(0.0);
    vec3 n = normalize(Matrix.normal * normal);
    vec3 l = normalize(vec3(Matrix.view * Light.dir));
    float intensity = max(dot(n, l), 0.0);

    if (intensity > 0.0) {
        vec3 pos = vec3(Matrix.viewModel * position);
        vec3 eye = normalize(-pos);
        vec3 h = normalize(l + eye);

        float intSpec = max(dot(h,n), 0.0);
        spec = Material.specular * pow(intSpec, Material.shininess);
    }

    color = max(intensity * Material.diffuse + spec,
        Material.ambient);

    gl_Position = Matrix.pvm * position;
}
