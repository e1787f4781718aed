// OpenGL 2.1's lighting equation (the specification's section 2.14.1) from
// the built-in state, as the shaders of the fixed-function era wrote it.
// The including shader defines LIGHTS (how many to sum) and VIEWER(e) (the
// unit vector to the eye: normalize(e) for a local viewer, (0, 0, 1) for
// GL's default infinite viewer).

vec4 glLight(int i, vec3 n, vec3 e) {
    vec3 p = -e;
    vec4 P = gl_LightSource[i].position;
    vec3 vp;
    float att;
    if (P.w == 0.0) {
        vp = normalize(P.xyz);
        att = 1.0;
    } else {
        vec3 d = P.xyz - p;
        float dist = length(d);
        vp = normalize(d);
        att = 1.0 / (gl_LightSource[i].constantAttenuation
            + gl_LightSource[i].linearAttenuation * dist
            + gl_LightSource[i].quadraticAttenuation * dist * dist);
    }
    float spot = 1.0;
    if (gl_LightSource[i].spotCutoff != 180.0) {
        float sd = -dot(vp, normalize(gl_LightSource[i].spotDirection));
        spot = sd >= gl_LightSource[i].spotCosCutoff
            ? pow(max(sd, 0.0), gl_LightSource[i].spotExponent) : 0.0;
    }
    float nl = dot(n, vp);
    vec3 h = normalize(vp + VIEWER(e));
    float spec = nl > 0.0 ? pow(max(dot(n, h), 0.0), gl_FrontMaterial.shininess) : 0.0;
    return att * spot * (gl_FrontLightProduct[i].ambient
        + max(nl, 0.0) * gl_FrontLightProduct[i].diffuse
        + spec * gl_FrontLightProduct[i].specular);
}

vec4 glLighting(vec3 n, vec3 e) {
    vec4 colour = gl_FrontLightModelProduct.sceneColor;
    for (int i = 0; i < LIGHTS; i++) {
        colour += glLight(i, n, e);
    }
    colour.a = gl_FrontMaterial.diffuse.a;
    return colour;
}
