//! A scene's fixed-function state (`[fixed_function]`): what an OpenGL 2.1
//! application enables with `glEnable`, `glLightModel`, `glShadeModel`,
//! `glFog` and `glAlphaFunc` and draws with no shader. The lights and the
//! material are the scene's own `[[light]]` and `[material]`, as GL's
//! `glLight` and `glMaterial` set them.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FixedFunction {
    /// `GL_LIGHTING`: the scene's lights, each `GL_LIGHTi` enabled.
    #[serde(default = "yes")]
    pub lighting: bool,
    /// `GL_LIGHT_MODEL_LOCAL_VIEWER`.
    #[serde(default)]
    pub local_viewer: bool,
    /// `GL_NORMALIZE`.
    #[serde(default)]
    pub normalize: bool,
    /// `GL_RESCALE_NORMAL`: normals scaled by the model-view's uniform
    /// scale.
    #[serde(default)]
    pub rescale_normal: bool,
    /// `GL_LIGHT_MODEL_TWO_SIDE`: a back face lit with its normal negated.
    #[serde(default)]
    pub two_side: bool,
    /// `GL_LIGHT_MODEL_COLOR_CONTROL` = `GL_SEPARATE_SPECULAR_COLOR`: the
    /// specular term in the secondary colour, added after texturing.
    #[serde(default)]
    pub separate_specular: bool,
    /// `GL_COLOR_MATERIAL`: the mesh's vertex colour (`color`) stands for
    /// these material colours.
    #[serde(default)]
    pub color_material: Option<ColorMaterial>,
    /// `glShadeModel`.
    #[serde(default)]
    pub shade_model: ShadeModel,
    /// The current colour (`glColor4f`): what a vertex gets unlit.
    #[serde(default = "white")]
    pub color: [f64; 4],
    /// `GL_FOG`.
    #[serde(default)]
    pub fog: Option<Fog>,
    /// `GL_ALPHA_TEST`.
    #[serde(default)]
    pub alpha_test: Option<AlphaTest>,
    /// Texture units 0 and 1 (`GL_TEXTURE_2D`), each sampling the scene's
    /// `[[texture]]` of sampler `ffTexture0` or `ffTexture1`.
    #[serde(default, rename = "texture")]
    pub textures: Vec<TextureUnit>,
}

/// One texture unit's state: its environment, matrix and coordinate
/// generation.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TextureUnit {
    pub unit: u32,
    #[serde(default)]
    pub env: TexEnv,
    /// `GL_TEXTURE_ENV_COLOR` (what `blend` blends towards).
    #[serde(default)]
    pub color: [f64; 4],
    /// The texture matrix, column-major (GL's `glLoadMatrix` order).
    #[serde(default)]
    pub matrix: Option<[f64; 16]>,
    /// `glTexGen` for s and t (r and q are the unit's own).
    #[serde(default)]
    pub texgen: Option<TexGen>,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TexEnv {
    #[default]
    Modulate,
    Replace,
    Decal,
    Blend,
    Add,
}

impl TexEnv {
    /// GL's enum.
    pub fn gl(self) -> u32 {
        match self {
            TexEnv::Modulate => 0x2100,
            TexEnv::Replace => 0x1E01,
            TexEnv::Decal => 0x2101,
            TexEnv::Blend => 0x0BE2,
            TexEnv::Add => 0x0104,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TexGen {
    pub mode: TexGenMode,
    /// The planes of s and t (`object_linear`: object space; `eye_linear`:
    /// eye space, as given with the identity model-view current).
    #[serde(default = "plane_s")]
    pub s: [f64; 4],
    #[serde(default = "plane_t")]
    pub t: [f64; 4],
}

fn plane_s() -> [f64; 4] {
    [1.0, 0.0, 0.0, 0.0]
}

fn plane_t() -> [f64; 4] {
    [0.0, 1.0, 0.0, 0.0]
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TexGenMode {
    ObjectLinear,
    EyeLinear,
    SphereMap,
}

impl TexGenMode {
    /// GL's enum.
    pub fn gl(self) -> u32 {
        match self {
            TexGenMode::ObjectLinear => 0x2401,
            TexGenMode::EyeLinear => 0x2400,
            TexGenMode::SphereMap => 0x2402,
        }
    }
}

fn yes() -> bool {
    true
}

fn white() -> [f64; 4] {
    [1.0; 4]
}

/// `glColorMaterial(face, mode)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ColorMaterial {
    #[serde(default)]
    pub face: Face,
    #[serde(default)]
    pub mode: ColorMode,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Face {
    Front,
    Back,
    #[default]
    FrontAndBack,
}

impl Face {
    pub fn has_front(self) -> bool {
        self != Face::Back
    }

    pub fn has_back(self) -> bool {
        self != Face::Front
    }

    /// GL's enum.
    pub fn gl(self) -> u32 {
        match self {
            Face::Front => 0x0404,
            Face::Back => 0x0405,
            Face::FrontAndBack => 0x0408,
        }
    }
}

/// Which material colours the vertex colour stands for.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ColorMode {
    Emission,
    Ambient,
    Diffuse,
    Specular,
    #[default]
    AmbientAndDiffuse,
}

impl ColorMode {
    pub fn ambient(self) -> bool {
        matches!(self, ColorMode::Ambient | ColorMode::AmbientAndDiffuse)
    }

    pub fn diffuse(self) -> bool {
        matches!(self, ColorMode::Diffuse | ColorMode::AmbientAndDiffuse)
    }

    /// GL's enum.
    pub fn gl(self) -> u32 {
        match self {
            ColorMode::Emission => 0x1600,
            ColorMode::Ambient => 0x1200,
            ColorMode::Diffuse => 0x1201,
            ColorMode::Specular => 0x1202,
            ColorMode::AmbientAndDiffuse => 0x1602,
        }
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ShadeModel {
    #[default]
    Smooth,
    /// Each triangle the colour of its provoking vertex.
    Flat,
}

/// GL's fog, from the eye-space depth `|z_e|` (GL's fog coordinate source
/// `GL_FRAGMENT_DEPTH`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fog {
    pub mode: FogMode,
    #[serde(default)]
    pub start: f64,
    #[serde(default = "one")]
    pub end: f64,
    #[serde(default = "one")]
    pub density: f64,
    #[serde(default)]
    pub color: [f64; 4],
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FogMode {
    Linear,
    Exp,
    Exp2,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AlphaTest {
    pub func: AlphaFunc,
    /// The reference value, clamped to [0, 1] as GL clamps it.
    #[serde(rename = "ref")]
    pub reference: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AlphaFunc {
    Never,
    Less,
    Equal,
    Lequal,
    Greater,
    Notequal,
    Gequal,
    Always,
}

impl AlphaFunc {
    /// The GLSL comparison that keeps a fragment of alpha `a` against `r`
    /// (`None`: always kept, `Some("false")`: never).
    pub fn glsl(self) -> Option<&'static str> {
        Some(match self {
            AlphaFunc::Never => "false",
            AlphaFunc::Less => "a < r",
            AlphaFunc::Equal => "a == r",
            AlphaFunc::Lequal => "a <= r",
            AlphaFunc::Greater => "a > r",
            AlphaFunc::Notequal => "a != r",
            AlphaFunc::Gequal => "a >= r",
            AlphaFunc::Always => return None,
        })
    }

    /// GL's enum (`GL_NEVER` 0x0200 to `GL_ALWAYS` 0x0207).
    pub fn gl(self) -> u32 {
        0x0200 + self as u32
    }
}

impl FixedFunction {
    /// Why the state cannot be drawn with the scene's `lights`, for the
    /// scene's validation.
    pub fn check(&self, lights: usize) -> Result<(), String> {
        if self.lighting && lights > 8 {
            return Err(format!("{lights} lights: GL has 8"));
        }
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        if !finite(&self.color) {
            return Err("color must be finite".into());
        }
        if let Some(f) = &self.fog {
            if !finite(&[f.start, f.end, f.density]) || !finite(&f.color) {
                return Err("fog: every value must be finite".into());
            }
            if f.mode == FogMode::Linear && f.start == f.end {
                return Err(format!(
                    "fog: linear fog needs start != end (both {})",
                    f.start
                ));
            }
        }
        let mut units = Vec::new();
        for t in &self.textures {
            if t.unit > 1 {
                return Err(format!("texture unit {}: units 0 and 1 are drawn", t.unit));
            }
            if units.contains(&t.unit) {
                return Err(format!("texture unit {} is given twice", t.unit));
            }
            units.push(t.unit);
            let planes = t
                .texgen
                .as_ref()
                .map_or(Vec::new(), |g| [g.s, g.t].concat());
            if !finite(&t.color)
                || !finite(t.matrix.as_ref().map_or(&[][..], |m| &m[..]))
                || !finite(&planes)
            {
                return Err(format!(
                    "texture unit {}: every value must be finite",
                    t.unit
                ));
            }
        }
        if let Some(a) = &self.alpha_test {
            if !a.reference.is_finite() {
                return Err("alpha_test.ref must be finite".into());
            }
        }
        Ok(())
    }
}
