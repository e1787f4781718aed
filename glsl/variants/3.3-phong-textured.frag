#version 330

// The notes' per-pixel Blinn-Phong (3.3), its colour modulated by a
// texture as fixed-function GL_MODULATE does.
layout (std140) uniform Materials {
    vec4 diffuse;
    vec4 ambient;
    vec4 specular;
    float shininess;
} Material;

uniform sampler2D texUnit;

in Data {
    vec3 normal;
    vec3 eye;
    vec3 lightDir;
    vec2 texCoord;
} DataIn;

out vec4 colorOut;

void main() {

    vec4 spec = vec4(0.0);

    vec3 n = normalize(DataIn.normal);
    vec3 l = normalize(DataIn.lightDir);
    vec3 e = normalize(DataIn.eye);

    float intensity = max(dot(n,l), 0.0);

    if (intensity > 0.0) {
        vec3 h = normalize(l + e);
        float intSpec = max(dot(h,n), 0.0);
        spec = Material.specular * pow(intSpec,Material.shininess);
    }
    colorOut = max(intensity * Material.diffuse + spec,
                    Material.ambient) * texture(texUnit, DataIn.texCoord);
}
