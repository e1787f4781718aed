//! The übershader a hand port writes instead: every feature of the
//! fixed-function state the generator specialises on (lighting with up to
//! 8 lights of any kind, the local viewer, normalisation, fog and the
//! alpha test) behind uniform switches, one program for every state. The
//! trade-off run draws it beside the generated program on the same frame.

/// Why a state is beyond the übershader (`None`: it draws the state).
pub fn unsupported(key: &super::Key) -> Option<&'static str> {
    let l = key.lighting.as_ref();
    if !key.textures.is_empty() {
        return Some("texturing");
    }
    if key.flat {
        return Some("flat shading");
    }
    if key.normal.is_some_and(|n| n.rescale) {
        return Some("GL_RESCALE_NORMAL");
    }
    if l.is_some_and(|l| l.two_side || l.separate_specular || l.color_material.is_some()) {
        return Some("two-sided lighting, separate specular or colour material");
    }
    None
}

pub const VERTEX: &str = r#"#version 130
// The übershader (shadercheck's fixed-function trade-off): every feature
// behind a uniform switch, as a hand port writes it.
uniform float ffLighting;
uniform float ffLightCount;
uniform float ffLocalViewer;
uniform float ffNormalize;
uniform vec4 ffCurrentColor;
out vec4 ffColor;
out float ffFogDepth;

void main() {
    gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;
    vec4 eye = gl_ModelViewMatrix * gl_Vertex;
    ffFogDepth = abs(eye.z);
    if (ffLighting < 0.5) {
        ffColor = clamp(ffCurrentColor, 0.0, 1.0);
        return;
    }
    vec3 n = gl_NormalMatrix * gl_Normal;
    if (ffNormalize > 0.5) {
        n = normalize(n);
    }
    vec3 v = ffLocalViewer > 0.5 ? normalize(-eye.xyz) : vec3(0.0, 0.0, 1.0);
    vec4 c = gl_FrontLightModelProduct.sceneColor;
    for (int i = 0; i < 8; i++) {
        if (float(i) >= ffLightCount) {
            break;
        }
        vec4 p = gl_LightSource[i].position;
        vec3 l;
        float f = 1.0;
        if (p.w == 0.0) {
            l = normalize(p.xyz);
        } else {
            vec3 d = p.xyz - eye.xyz;
            float dist = length(d);
            l = normalize(d);
            f = 1.0 / (gl_LightSource[i].constantAttenuation
                + gl_LightSource[i].linearAttenuation * dist
                + gl_LightSource[i].quadraticAttenuation * dist * dist);
            if (gl_LightSource[i].spotCutoff != 180.0) {
                float sd = dot(-l, normalize(gl_LightSource[i].spotDirection));
                f *= sd >= gl_LightSource[i].spotCosCutoff
                    ? pow(max(sd, 0.0), gl_LightSource[i].spotExponent) : 0.0;
            }
        }
        float nl = dot(n, l);
        vec4 t = gl_FrontLightProduct[i].ambient + max(nl, 0.0) * gl_FrontLightProduct[i].diffuse;
        if (nl > 0.0) {
            t += pow(max(dot(n, normalize(l + v)), 0.0), gl_FrontMaterial.shininess)
                * gl_FrontLightProduct[i].specular;
        }
        c += f * t;
    }
    c.a = gl_FrontMaterial.diffuse.a;
    ffColor = clamp(c, 0.0, 1.0);
}
"#;

pub const FRAGMENT: &str = r#"#version 130
// The übershader's fragment stage: the alpha test (GL's functions by
// number, 0 for none) and fog (0 none, 1 linear, 2 exp, 3 exp2).
uniform float ffAlphaFunc;
uniform float ffAlphaRef;
uniform float ffFogMode;
uniform float ffFogEnd;
uniform float ffFogScale;
uniform float ffFogDensity;
uniform vec4 ffFogColor;
in vec4 ffColor;
in float ffFogDepth;

void main() {
    vec4 c = ffColor;
    float a = c.a;
    float r = ffAlphaRef;
    int func = int(ffAlphaFunc);
    bool keep = func == 0 || (func == 2 && a < r) || (func == 3 && a == r)
        || (func == 4 && a <= r) || (func == 5 && a > r) || (func == 6 && a != r)
        || (func == 7 && a >= r) || func == 8;
    if (!keep) {
        discard;
    }
    if (ffFogMode > 0.5) {
        float f;
        if (ffFogMode < 1.5) {
            f = (ffFogEnd - ffFogDepth) * ffFogScale;
        } else if (ffFogMode < 2.5) {
            f = exp(-ffFogDensity * ffFogDepth);
        } else {
            f = exp(-(ffFogDensity * ffFogDepth) * (ffFogDensity * ffFogDepth));
        }
        c.rgb = mix(ffFogColor.rgb, c.rgb, clamp(f, 0.0, 1.0));
    }
    gl_FragColor = c;
}
"#;
