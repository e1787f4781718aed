#version 150

// Variant of ../5-spotlight.frag for `shadercheck tradeoff`: the cone test
// compares cosines (the host passes cos(cutoff)) instead of calling acos.

uniform vec3 diffuse;
uniform vec3 specular;
uniform vec3 spotDir;
uniform float cosCutOff;

in vec3 normalV;
in vec3 eyeV;
in vec3 lightDirV;

out vec3 colorOut;

void main() {

    vec3 sd = normalize(-spotDir);
    vec3 ld = normalize(lightDirV);
    vec3 n = normalize(normalV);
    vec3 e = normalize(eyeV);

    // is pixel world position inside the cone: cosines compared, no acos
    if (dot(sd, ld) > cosCutOff) {

        float intensity = max(dot(n,ld), 0.0);
        vec3 h = normalize(ld + e);
        float intSpec = max(dot(h,n), 0.0);
        colorOut = (intensity + 0.33) * diffuse +
                    specular * pow(intSpec,100);
    }
    else
        colorOut = 0.33 * diffuse;
}
