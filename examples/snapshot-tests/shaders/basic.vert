// A user's own vertex shader (the README's five-minute example): the
// normal in camera space, for lighting per pixel.
#version 330 core
layout (location = 0) in vec3 aPos;
layout (location = 1) in vec3 aNormal;

uniform mat4 model;
uniform mat4 view;
uniform mat4 projection;

out vec3 normal;

void main()
{
    // (mat3 of view * model is the normal matrix for rotations and
    // uniform scales, which this scene has.)
    normal = mat3(view * model) * aNormal;
    gl_Position = projection * view * model * vec4(aPos, 1.0);
}
