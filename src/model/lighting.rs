//! The lighting model a program declares in its manifest entry: what the
//! CPU reference evaluates, and the effects a scene calls for.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LightKind {
    Directional,
    Point,
    Spot,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shading {
    /// Lighting per vertex, one colour per triangle: the provoking (first)
    /// vertex's, through a `flat` varying (GL's `glShadeModel(GL_FLAT)`).
    Flat,
    /// Lighting per vertex, colours interpolated.
    Gouraud,
    /// Lighting per fragment from interpolated vectors.
    Phong,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Term {
    Emissive,
    Diffuse,
    Ambient,
    Specular,
}

/// How the ambient term enters the colour (section 3.1 of the notes).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(tag = "form", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Ambient {
    None,
    /// `I * Kd + Ka`
    Additive,
    /// `max(I * Kd, Ka)`
    Floor,
    /// `(I + k) * Kd`
    ScaledAdditive {
        factor: f64,
    },
    /// `max(I * Kd, k * Kd)`
    ScaledFloor {
        factor: f64,
    },
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LightingModel {
    pub light: LightKind,
    pub shading: Shading,
    pub terms: Vec<Term>,
    pub ambient: Ambient,
    /// Shininess written in the shader itself (the spotlight's `pow(x, 100)`).
    #[serde(default)]
    pub fixed_shininess: Option<f64>,
    /// Whether the specular term is computed only where `n.l > 0` (the
    /// notes' `if (intensity > 0.0)`), or everywhere (the spotlight).
    #[serde(default)]
    pub specular_gate: SpecularGate,
    /// What the specular term's power is taken of.
    #[serde(default)]
    pub specular: SpecularForm,
    /// How a spot light's cone test is written.
    #[serde(default)]
    pub cutoff: CutoffTest,
    /// What the program writes to alpha.
    #[serde(default)]
    pub alpha: AlphaOut,
    /// The guarded forms the shader uses where the plain function is
    /// undefined on some inputs (the stable variants of `glsl/stable/`).
    #[serde(default)]
    pub guards: Vec<Guard>,
    /// A texture the fragment stage applies to the lit colour, sampled at
    /// the mesh's texture coordinates.
    #[serde(default)]
    pub texture: Option<TextureModel>,
    /// OpenGL 2.1's lighting equation over the fixed-function state (the
    /// legacy programs of `glsl/legacy/`); `light`, `terms` and `ambient`
    /// then describe light 0 for the other commands.
    #[serde(default)]
    pub gl: Option<GlModel>,
}

/// A GL 2.1 model: how many lights the shader sums, and whether it lights
/// with a local viewer (`e = normalize(-p)`) or an infinite one (`(0, 0, 1)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GlModel {
    pub lights: u32,
    #[serde(default)]
    pub local_viewer: bool,
}

/// How a program applies a texture (fixed-function GL's texture
/// environment).
#[derive(Debug, Clone, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TextureModel {
    /// The sampler uniform, as the shader names it.
    pub sampler: String,
    #[serde(default)]
    pub mode: TextureMode,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TextureMode {
    /// `GL_MODULATE`: the colour times the texel, every channel.
    #[default]
    Modulate,
}

/// A guarded form of a function, as engines write it (docs/precision.md,
/// hard cases). The reference evaluates exactly this form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Guard {
    /// `y = x / max(max(|x.x|, |x.y|), max(|x.z|, 1e-30)); y * inversesqrt(max(dot(y, y), 1e-20))`:
    /// no overflow, no underflow, 0 for a zero vector.
    SafeNormalize,
    /// `pow(max(x, 1e-6), max(s, 1e-4))`: never `pow(0, 0)`.
    SafePow,
    /// `acos(clamp(d, -1.0, 1.0))`: never outside the domain.
    ClampAcos,
}

/// The specular term's base.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpecularForm {
    /// Blinn-Phong, the notes': `pow(max(dot(n, normalize(l + e)), 0), s)`.
    #[default]
    BlinnPhong,
    /// Phong's reflection vector, LearnOpenGL's basic lighting:
    /// `pow(max(dot(e, reflect(-l, n)), 0), s)`.
    PhongReflect,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpecularGate {
    /// `if (n.l > 0) spec = ...`
    #[default]
    Diffuse,
    /// Specular wherever the light reaches.
    None,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CutoffTest {
    /// `acos(dot(sd, ld)) < cutoff` (the notes, cutoff in radians).
    #[default]
    Angle,
    /// `dot(sd, ld) > cos_cutoff`.
    Cosine,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum AlphaOut {
    /// Alpha follows the same equation as the colour channels.
    #[default]
    Equation,
    /// The program computes RGB only; alpha is 1 (a widened vec3 output).
    One,
}
