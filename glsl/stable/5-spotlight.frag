#version 150

// Stable variant of ../5-spotlight.frag (shadercheck stability): the same
// lighting model, with the hard cases of the precision notes guarded (safe
// normalize, acos clamped). Every fix is marked `Fix`; ordinary pixels are
// unchanged within the bound.

uniform vec3 diffuse;
uniform vec3 specular;
uniform vec3 spotDir;
uniform float cutOffAngle;

in vec3 normalV;
in vec3 eyeV;
in vec3 lightDirV;

out vec3 colorOut;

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

    vec3 sd = safeNormalize(-spotDir);
    vec3 ld = safeNormalize(lightDirV);
    vec3 n = safeNormalize(normalV);
    vec3 e = safeNormalize(eyeV);

    // is pixel world position inside the cone
    // Fix (clamp before acos): at the cone's centre rounding can put the
    // dot product above 1, where acos is undefined (NaN on lavapipe).
    if (acos(clamp(dot(sd, ld), -1.0, 1.0)) < cutOffAngle) {

        float intensity = max(dot(n,ld), 0.0);
        vec3 h = safeNormalize(ld + e);
        float intSpec = max(dot(h,n), 0.0);
        colorOut = (intensity + 0.33) * diffuse +
                    specular * pow(intSpec,100);
    }
    else
        colorOut = 0.33 * diffuse;
}
