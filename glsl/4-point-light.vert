#version 330

layout (std140) uniform Matrices {
    mat4 pvm;
    mat4 viewModel;
    mat4 view;
    mat3 normal;
} Matrix;

layout (std140) uniform Lights {
    vec4 pos;
} Light;

in vec4 position;
in vec3 normal;

out Data {
    vec3 normal;
    vec3 eye;
    vec3 lightDir;
} DataOut;

void main () {

    vec4 pos = Matrix.viewModel * position;
    vec4 lpos = Matrix.view * Light.pos;

    DataOut.normal = normalize(Matrix.normal * normal);
    DataOut.lightDir = vec3(lpos-pos);
    DataOut.eye = vec3(-pos);

    gl_Position = Matrix.pvm * position;
}
