//! Scenes: a TOML file names the program to run and describes the image,
//! camera, model transform, mesh, lights and material. All matrices are
//! computed in f64 and cast to f32 only when packed.
//!
//! Unknown fields, wrong types and out-of-range values are errors with the
//! file, line and field path.

pub mod attributes;
pub mod effects;
pub mod fixed;
pub mod mesh;
pub mod overrides;
pub use crate::model::quantity;
pub mod texture;
pub mod values;

use std::collections::BTreeMap;
use std::path::Path;

use glam::{DMat3, DMat4, DQuat, DVec3, DVec4};
use serde::{Deserialize, Serialize};
use toml::Spanned;

use crate::corpus::{parse_toml, UniformSource};
use crate::diag::{Diagnostic, Location};
use crate::source::SourceFile;
pub use mesh::{Mesh, MeshSpec};

/// The largest image side a scene may ask for (the device may allow less:
/// the GPU runner checks its own limits).
pub const MAX_SIDE: u32 = 8192;

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The program's name in `glsl/programs.toml` (empty for a scene
    /// drawn by its `fixed_function` state).
    #[serde(default = "no_program")]
    pub program: Spanned<String>,
    /// OpenGL 2.1's fixed-function state, drawn with no shader of the
    /// user's: the program is generated for it (`crate::ff`).
    #[serde(default)]
    pub fixed_function: Option<fixed::FixedFunction>,
    pub image: ImageSpec,
    pub camera: Camera,
    #[serde(default)]
    pub model: Transform,
    pub mesh: MeshSpec,
    #[serde(default, rename = "light")]
    pub lights: Vec<Light>,
    /// GL's default material where the scene gives none.
    #[serde(default)]
    pub material: Material,
    #[serde(default)]
    pub light_model: LightModel,
    /// Textures bound to the program's samplers, by sampler name.
    #[serde(default, rename = "texture")]
    pub textures: Vec<texture::TextureSpec>,
    /// Overrides of the manifest's uniform sources (`"Block.member" = source`).
    #[serde(default)]
    pub uniforms: BTreeMap<String, UniformSource>,
    /// The manifest to read the program from (default: `glsl/programs.toml`).
    #[serde(default)]
    pub manifest: Option<String>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ImageSpec {
    pub width: Spanned<u32>,
    pub height: Spanned<u32>,
    #[serde(default = "black")]
    pub background: [f64; 4],
}

fn no_program() -> Spanned<String> {
    Spanned::new(0..0, String::new())
}

fn black() -> [f64; 4] {
    [0.0, 0.0, 0.0, 1.0]
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Projection {
    /// `fov_y` in degrees.
    Perspective { fov_y: f64, near: f64, far: f64 },
    /// `height` of the view volume in world units.
    Orthographic { height: f64, near: f64, far: f64 },
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    pub eye: [f64; 3],
    pub target: [f64; 3],
    #[serde(default = "y_up")]
    pub up: [f64; 3],
    pub projection: Spanned<Projection>,
}

fn y_up() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Transform {
    #[serde(default)]
    pub translation: [f64; 3],
    /// Rotation about `axis` by `degrees`.
    #[serde(default)]
    pub rotation: Option<Rotation>,
    #[serde(default = "ones")]
    pub scale: [f64; 3],
}

impl Default for Transform {
    fn default() -> Self {
        Self {
            translation: [0.0; 3],
            rotation: None,
            scale: ones(),
        }
    }
}

fn ones() -> [f64; 3] {
    [1.0; 3]
}

#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Rotation {
    pub axis: [f64; 3],
    pub degrees: f64,
}

/// Where a light's position and direction are given (section 2.2 of the
/// notes): attached to the model (a desk lamp), fixed in the world, or
/// attached to the camera (a miner's helmet).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Space {
    Model,
    #[default]
    World,
    Camera,
}

/// The kind of a light: one type for a scene's lights and a program's model.
pub use crate::model::LightKind;

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Light {
    pub kind: LightKind,
    #[serde(default)]
    pub space: Space,
    /// Directional: the vector towards the light. Spot: the cone's axis,
    /// pointing away from the light.
    #[serde(default)]
    pub direction: Option<[f64; 3]>,
    /// Point and spot lights.
    #[serde(default)]
    pub position: Option<[f64; 3]>,
    /// Spot: the angle from the axis to the cone's border, degrees in [0, 90].
    #[serde(default)]
    pub cutoff: Option<Spanned<f64>>,
    #[serde(default = "white")]
    pub color: [f64; 3],
    /// GL's per-light ambient colour (`gl_LightSource[i].ambient`).
    #[serde(default)]
    pub ambient: [f64; 3],
    /// A spot's exponent (`spotExponent`: the cone's falloff, GL's 0..=128).
    #[serde(default)]
    pub exponent: f64,
    /// Constant, linear and quadratic attenuation (GL's `(1, 0, 0)`: none).
    #[serde(default = "no_attenuation")]
    pub attenuation: [f64; 3],
    /// Whether the host hands the shader `direction` normalised (moved to
    /// world space either way). `false` passes its length as written, so
    /// that a shader which forgets to normalise it is seen.
    #[serde(default = "yes")]
    pub normalize: bool,
}

fn yes() -> bool {
    true
}

fn white() -> [f64; 3] {
    [1.0; 3]
}

fn no_attenuation() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}

/// `[light_model]`: GL's scene-wide light state.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LightModel {
    /// `gl_LightModel.ambient` (GL's default: 0.2 grey).
    #[serde(default = "gl_scene_ambient")]
    pub ambient: [f64; 4],
}

impl Default for LightModel {
    fn default() -> Self {
        Self {
            ambient: gl_scene_ambient(),
        }
    }
}

fn gl_scene_ambient() -> [f64; 4] {
    [0.2, 0.2, 0.2, 1.0]
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub diffuse: [f64; 4],
    #[serde(default = "zero4")]
    pub ambient: [f64; 4],
    #[serde(default = "zero4")]
    pub specular: [f64; 4],
    #[serde(default = "zero4")]
    pub emissive: [f64; 4],
    #[serde(default = "default_shininess")]
    pub shininess: Spanned<f64>,
}

impl Default for Material {
    /// GL's default material (OpenGL 2.1, table 6.11: diffuse 0.8, ambient
    /// 0.2, no specular or emission), with the shininess of a scene's
    /// material that gives none (1: GL's 0 makes `pow(0, 0)`, undefined).
    fn default() -> Self {
        Material {
            diffuse: [0.8, 0.8, 0.8, 1.0],
            ambient: [0.2, 0.2, 0.2, 1.0],
            specular: zero4(),
            emissive: zero4(),
            shininess: default_shininess(),
        }
    }
}

fn zero4() -> [f64; 4] {
    [0.0, 0.0, 0.0, 1.0]
}

fn default_shininess() -> Spanned<f64> {
    Spanned::new(0..0, 1.0)
}

/// The line of a scene's `[name]` table (or the `nth` `[[name]]`), for
/// errors about its values; the file when it is written another way.
/// The largest far / near a perspective camera may have (see `check`).
const DEPTH_RANGE: f64 = 16_777_216.0;

fn table_location(src: &SourceFile, name: &str, nth: usize) -> Location {
    let mut offset = 0;
    let mut seen = 0;
    for line in src.text.split_inclusive('\n') {
        let header: String = line.trim().chars().filter(|c| !c.is_whitespace()).collect();
        if header == format!("[{name}]") || header == format!("[[{name}]]") {
            if seen == nth {
                let start = offset + (line.len() - line.trim_start().len());
                return Location::new(src, start..start + line.trim().len());
            }
            seen += 1;
        }
        offset += line.len();
    }
    Location::file(src.name())
}

/// The most `[[light]]`s a scene may have: far above GL's 8 and any
/// light array a shader of the corpora declares, and a bound on what the
/// reference evaluates per vertex and pixel.
pub const MAX_LIGHTS: usize = 64;

/// The matrices a scene's shaders read, in f64.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Matrices {
    pub model: DMat4,
    pub view: DMat4,
    pub projection: DMat4,
    pub view_model: DMat4,
    pub pvm: DMat4,
    /// Inverse transpose of the upper 3x3 of `view_model`.
    pub normal: DMat3,
}

impl Matrices {
    /// Every change of space of a scene is one of these two.
    /// From where a light is given to world space.
    pub fn to_world(&self, from: Space) -> DMat4 {
        match from {
            Space::Model => self.model,
            Space::World => DMat4::IDENTITY,
            Space::Camera => self.view.inverse(),
        }
    }

    /// From world space to where a shader reads a light vector.
    pub fn from_world(&self, to: quantity::ReadSpace) -> DMat4 {
        match to {
            quantity::ReadSpace::World => DMat4::IDENTITY,
            quantity::ReadSpace::Camera => self.view,
        }
    }
}

/// A light with its vectors in world space (what the notes' shaders take).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldLight {
    pub kind: LightKind,
    /// Towards the light (directional), unit length unless the scene says
    /// otherwise ([`Light::normalize`]).
    pub direction: DVec3,
    pub position: DVec3,
    /// The spot's axis, away from the light, unit length unless the scene
    /// says otherwise.
    pub spot_direction: DVec3,
    /// Radians.
    pub cutoff: f64,
    pub color: DVec3,
    /// GL's per-light ambient colour, spot exponent and the constant,
    /// linear and quadratic attenuation factors.
    pub ambient: DVec3,
    pub exponent: f64,
    pub attenuation: [f64; 3],
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene, Diagnostic> {
        let src = SourceFile::read(path).map_err(|e| {
            Diagnostic::error(
                crate::diag::Code::SceneIo,
                e,
                Location::file(path.display().to_string()),
            )
        })?;
        Self::parse(&src)
    }

    pub fn parse(src: &SourceFile) -> Result<Scene, Diagnostic> {
        let scene: Scene = parse_toml(src, crate::diag::Code::SceneParse)?;
        scene.validate(src)?;
        Ok(scene)
    }

    fn validate(&self, src: &SourceFile) -> Result<(), Diagnostic> {
        let at = |span: std::ops::Range<usize>, path: &str, msg: String| {
            Diagnostic::error(
                crate::diag::Code::SceneRange,
                format!("{path}: {msg}"),
                Location::new(src, span),
            )
        };
        for (v, path) in [
            (&self.image.width, "image.width"),
            (&self.image.height, "image.height"),
        ] {
            if *v.get_ref() == 0 || *v.get_ref() > MAX_SIDE {
                return Err(at(
                    v.span(),
                    path,
                    format!("{} is outside 1..={}", v.get_ref(), MAX_SIDE),
                ));
            }
        }
        match (self.program.get_ref().is_empty(), &self.fixed_function) {
            (true, None) => {
                return Err(Diagnostic::error(
                    crate::diag::Code::SceneParse,
                    "a scene names a `program` or gives a `[fixed_function]` table".to_string(),
                    Location::file(src.name()),
                ))
            }
            (false, Some(_)) => {
                return Err(at(
                    self.program.span(),
                    "program",
                    "a scene with a `[fixed_function]` table draws no program of a manifest"
                        .to_string(),
                ))
            }
            (true, Some(f)) => f.check(self.lights.len()).map_err(|e| {
                Diagnostic::error(
                    crate::diag::Code::SceneRange,
                    format!("fixed_function: {e}"),
                    table_location(src, "fixed_function", 0),
                )
            })?,
            (false, None) => {}
        }
        let s = &self.material.shininess;
        let valid = s.get_ref().is_finite() && *s.get_ref() >= 0.0;
        if !valid {
            return Err(at(
                s.span(),
                "material.shininess",
                format!("{} must be a finite number >= 0", s.get_ref()),
            ));
        }
        let table = |name: &str, nth: usize| table_location(src, name, nth);
        let range = |loc: Location, path: &str, msg: String| {
            Diagnostic::error(crate::diag::Code::SceneRange, format!("{path}: {msg}"), loc)
        };
        for (i, t) in self.textures.iter().enumerate() {
            t.check()
                .map_err(|e| range(table("texture", i), &format!("texture[{i}]"), e))?;
        }
        let cam = || table("camera", 0);
        let (near, far) = match *self.camera.projection.get_ref() {
            Projection::Perspective { fov_y, near, far } => {
                // Below 0.01 degrees 1 / tan(fov / 2) leaves f32's range of
                // useful precision: every vertex would project to the centre.
                if !(0.01..180.0).contains(&fov_y) {
                    return Err(at(
                        self.camera.projection.span(),
                        "camera.projection.fov_y",
                        format!("{fov_y} is outside [0.01, 180) degrees"),
                    ));
                }
                (near, far)
            }
            Projection::Orthographic { height, near, far } => {
                if !(height > 0.0 && height.is_finite()) {
                    return Err(at(
                        self.camera.projection.span(),
                        "camera.projection.height",
                        format!("{height} must be a finite number > 0"),
                    ));
                }
                (near, far)
            }
        };
        let perspective = matches!(
            self.camera.projection.get_ref(),
            Projection::Perspective { .. }
        );
        if !(near.is_finite() && far.is_finite() && near < far && (!perspective || near > 0.0)) {
            return Err(at(
                self.camera.projection.span(),
                "camera.projection",
                format!(
                    "near = {near}, far = {far}: needs finite {}near < far",
                    if perspective { "0 < " } else { "" }
                ),
            ));
        }
        // Depth32Float holds far/(far-near)·(1 - near/w), whose spacing below
        // 1 is 2^-24: past w = near·2^24 a surface rounds to 1.0, the cleared
        // depth, and fails the depth test where the reference draws it.
        if perspective && far / near > DEPTH_RANGE {
            return Err(at(
                self.camera.projection.span(),
                "camera.projection",
                format!(
                    "far / near = {:e} exceeds 2^24: a 32-bit depth buffer cannot tell \
                     surfaces beyond near·2^24 from the far plane",
                    far / near
                ),
            ));
        }
        let eye = DVec3::from(self.camera.eye);
        let dir = DVec3::from(self.camera.target) - eye;
        if dir.length() == 0.0 || dir.cross(DVec3::from(self.camera.up)).length() == 0.0 {
            return Err(range(
                cam(),
                "camera",
                "eye, target and up must span a view (target != eye, up not along the view)".into(),
            ));
        }
        let model = || table("model", 0);
        if self.model.scale.contains(&0.0) {
            return Err(range(
                model(),
                "model.scale",
                "a zero scale flattens the mesh (and has no normal matrix)".into(),
            ));
        }
        if let Some(r) = &self.model.rotation {
            if DVec3::from(r.axis).length() == 0.0 {
                return Err(range(
                    model(),
                    "model.rotation.axis",
                    "must not be zero (even at 0 degrees)".into(),
                ));
            }
        }
        if self.lights.len() > MAX_LIGHTS {
            return Err(range(
                table("light", MAX_LIGHTS),
                "light",
                format!(
                    "{} lights: a scene has at most {MAX_LIGHTS} (GL 2.1 has 8)",
                    self.lights.len()
                ),
            ));
        }
        if self.lights.is_empty() {
            return Err(Diagnostic::error(
                crate::diag::Code::SceneRange,
                "the scene has no `[[light]]`: every program of the notes is lit by one",
                Location::file(src.name()),
            ));
        }
        for (i, l) in self.lights.iter().enumerate() {
            let path = format!("light[{i}]");
            let here = || table("light", i);
            let need = |what: &str, ok: bool| -> Result<(), Diagnostic> {
                if ok {
                    Ok(())
                } else {
                    Err(range(
                        here(),
                        &path,
                        format!("a {:?} light needs `{what}`", l.kind).to_lowercase(),
                    ))
                }
            };
            match l.kind {
                LightKind::Directional => need("direction", l.direction.is_some())?,
                LightKind::Point => need("position", l.position.is_some())?,
                LightKind::Spot => {
                    need("position", l.position.is_some())?;
                    need("direction", l.direction.is_some())?;
                    need("cutoff", l.cutoff.is_some())?;
                }
            }
            if let Some(c) = &l.cutoff {
                if !(0.0..=90.0).contains(c.get_ref()) {
                    return Err(at(
                        c.span(),
                        &format!("{path}.cutoff"),
                        format!("{} degrees is outside [0, 90]", c.get_ref()),
                    ));
                }
            }
            if l.direction.is_some_and(|d| DVec3::from(d).length() == 0.0) {
                return Err(range(
                    here(),
                    &format!("{path}.direction"),
                    "must not be zero".into(),
                ));
            }
        }
        self.mesh.validate(src, table("mesh", 0))
    }

    pub fn width(&self) -> u32 {
        *self.image.width.get_ref()
    }

    pub fn height(&self) -> u32 {
        *self.image.height.get_ref()
    }

    pub fn matrices(&self) -> Matrices {
        let t = &self.model;
        let rotation = t
            .rotation
            .map(|r| {
                DQuat::from_axis_angle(DVec3::from(r.axis).normalize(), r.degrees.to_radians())
            })
            .unwrap_or(DQuat::IDENTITY);
        let model = DMat4::from_scale_rotation_translation(
            DVec3::from(t.scale),
            rotation,
            DVec3::from(t.translation),
        );
        let view = DMat4::look_at_rh(
            DVec3::from(self.camera.eye),
            DVec3::from(self.camera.target),
            DVec3::from(self.camera.up),
        );
        let aspect = f64::from(self.width()) / f64::from(self.height());
        // WebGPU clip space: depth in [0, 1].
        let projection = match *self.camera.projection.get_ref() {
            Projection::Perspective { fov_y, near, far } => {
                DMat4::perspective_rh(fov_y.to_radians(), aspect, near, far)
            }
            Projection::Orthographic { height, near, far } => {
                let (h, w) = (height / 2.0, height * aspect / 2.0);
                DMat4::orthographic_rh(-w, w, -h, h, near, far)
            }
        };
        let view_model = view * model;
        Matrices {
            model,
            view,
            projection,
            view_model,
            pvm: projection * view_model,
            normal: DMat3::from_mat4(view_model).inverse().transpose(),
        }
    }

    /// The lights with their vectors moved to world space.
    pub fn world_lights(&self) -> Vec<WorldLight> {
        let m = self.matrices();
        self.lights
            .iter()
            .map(|l| {
                let to_world = m.to_world(l.space);
                let vector = |v: [f64; 3]| {
                    let w = (to_world * DVec4::from((DVec3::from(v), 0.0))).truncate();
                    if l.normalize {
                        w.normalize()
                    } else {
                        w
                    }
                };
                let point =
                    |p: [f64; 3]| (to_world * DVec4::from((DVec3::from(p), 1.0))).truncate();
                let dir = l.direction.map(vector).unwrap_or(DVec3::ZERO);
                WorldLight {
                    kind: l.kind,
                    direction: if l.kind == LightKind::Directional {
                        dir
                    } else {
                        DVec3::ZERO
                    },
                    position: l.position.map(point).unwrap_or(DVec3::ZERO),
                    spot_direction: if l.kind == LightKind::Spot {
                        dir
                    } else {
                        DVec3::ZERO
                    },
                    cutoff: l
                        .cutoff
                        .as_ref()
                        .map_or(std::f64::consts::PI, |c| c.get_ref().to_radians()),
                    color: DVec3::from(l.color),
                    ambient: DVec3::from(l.ambient),
                    exponent: l.exponent,
                    attenuation: l.attenuation,
                }
            })
            .collect()
    }
}
