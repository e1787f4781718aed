#version 420

// Variant of ../3.3-phong.frag with Phong's reflection vector in place of
// Blinn's half vector, as LearnOpenGL's basic lighting writes its specular
// term: pow(max(dot(e, reflect(-l, n)), 0), s), everywhere the light
// reaches (no n.l gate).

layout (std140) uniform Materials {
    vec4 diffuse;
    vec4 ambient;
    vec4 specular;
    float shininess;
} Material;

in Data {
    vec3 normal;
    vec3 eye;
    vec3 lightDir;
} DataIn;

out vec4 colorOut;

void main() {

    vec3 n = normalize(DataIn.normal);
    vec3 l = normalize(DataIn.lightDir);
    vec3 e = normalize(DataIn.eye);

    float intensity = max(dot(n,l), 0.0);

    vec3 r = reflect(-l, n);
    float intSpec = max(dot(e, r), 0.0);
    vec4 spec = Material.specular * pow(intSpec, Material.shininess);

    colorOut = max(intensity * Material.diffuse + spec,
                    Material.ambient);
}
