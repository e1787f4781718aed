#version 420

// Stable variant of ../3.3-phong.frag (shadercheck stability): the same
// lighting model, with the hard cases of the precision notes guarded (safe
// normalize, safe pow). Every fix is marked `Fix`; ordinary pixels are
// unchanged within the bound.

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

void main() {

    vec4 spec = vec4(0.0);

    vec3 n = safeNormalize(DataIn.normal);
    vec3 l = safeNormalize(DataIn.lightDir);
    vec3 e = safeNormalize(DataIn.eye);

    float intensity = max(dot(n,l), 0.0);

    if (intensity > 0.0) {
        vec3 h = safeNormalize(l + e);
        float intSpec = max(dot(h,n), 0.0);
        // Fix (safe pow): pow(0, 0) is undefined; a base and exponent kept
        // above 0 give a defined, continuous value at shininess 0.
        spec = Material.specular *
            pow(max(intSpec, 1e-6), max(Material.shininess, 1e-4));
    }
    colorOut = max(intensity * Material.diffuse + spec,
                    Material.ambient);
}
