// A user's own fragment shader (the README's five-minute example):
// Lambert's diffuse term per pixel, a directional light in camera space.
#version 330 core
in vec3 normal;
out vec4 fragColor;

uniform vec4 lightDir;
uniform vec4 diffuse;

void main()
{
    float i = max(dot(normalize(normal), normalize(lightDir.xyz)), 0.0);
    fragColor = i * diffuse;
}
