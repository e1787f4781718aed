//! The scene quantities a uniform member can be fed from, parsed when the
//! manifest or scene is read (a typo is reported at its file and line, not
//! when a scene is rendered).

use std::fmt;
use std::str::FromStr;

/// A light vector's space as a shader reads it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadSpace {
    World,
    Camera,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LightField {
    /// vec4, w = 0: towards a directional light.
    Direction,
    /// vec4, w = 1.
    Position,
    /// vec3: a spot's axis, away from the light.
    SpotDirection,
    /// Radians.
    Cutoff,
    CosCutoff,
    Color,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MaterialField {
    Diffuse,
    Ambient,
    Specular,
    Emissive,
    Shininess,
}

/// A named scene quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    Pvm,
    ViewModel,
    View,
    Model,
    Projection,
    NormalMatrix,
    /// vec4, w = 1: the camera's position (`viewPos`), world space.
    CameraPosition,
    Light {
        index: usize,
        field: LightField,
        space: ReadSpace,
    },
    Material(MaterialField),
    /// Fixed-function GL state ([`GlState`]).
    Gl(GlState),
}

/// Fixed-function GL state as GLSL 1.20's built-ins read it (section
/// 7.5): each field of every one of `gl_MaxLights` (8) lights, in eye
/// space as GL stores it, as one flat list (a light the scene does not
/// have holds GL's defaults for lights 1-7: black, no attenuation, no
/// spot), the light and material products, and the light model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GlState {
    /// `gl.light_source.FIELD`, an index into [`GL_LIGHT_FIELDS`].
    LightSource(usize),
    /// `gl.front_light_product.FIELD`, an index into [`GL_PRODUCT_FIELDS`].
    Product(usize),
    /// `gl.light_model.ambient`.
    LightModelAmbient,
    /// `gl.front_light_model_product.scene_color`.
    SceneColor,
}

pub const GL_LIGHT_FIELDS: [&str; 12] = [
    "ambient",
    "diffuse",
    "specular",
    "position",
    "half_vector",
    "spot_direction",
    "spot_exponent",
    "spot_cutoff",
    "spot_cos_cutoff",
    "constant_attenuation",
    "linear_attenuation",
    "quadratic_attenuation",
];

pub const GL_PRODUCT_FIELDS: [&str; 3] = ["ambient", "diffuse", "specular"];

fn gl_state(base: &str) -> Option<GlState> {
    let find = |t: &[&str], f: &str| t.iter().position(|n| *n == f);
    if let Some(f) = base.strip_prefix("gl.light_source.") {
        return find(&GL_LIGHT_FIELDS, f).map(GlState::LightSource);
    }
    if let Some(f) = base.strip_prefix("gl.front_light_product.") {
        return find(&GL_PRODUCT_FIELDS, f).map(GlState::Product);
    }
    match base {
        "gl.light_model.ambient" => Some(GlState::LightModelAmbient),
        "gl.front_light_model_product.scene_color" => Some(GlState::SceneColor),
        _ => None,
    }
}

impl fmt::Display for GlState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GlState::LightSource(i) => write!(f, "gl.light_source.{}", GL_LIGHT_FIELDS[*i]),
            GlState::Product(i) => write!(f, "gl.front_light_product.{}", GL_PRODUCT_FIELDS[*i]),
            GlState::LightModelAmbient => f.write_str("gl.light_model.ambient"),
            GlState::SceneColor => f.write_str("gl.front_light_model_product.scene_color"),
        }
    }
}

const MATRICES: [(&str, Quantity); 7] = [
    ("pvm", Quantity::Pvm),
    ("view_model", Quantity::ViewModel),
    ("view", Quantity::View),
    ("model", Quantity::Model),
    ("projection", Quantity::Projection),
    ("normal_matrix", Quantity::NormalMatrix),
    ("camera.position", Quantity::CameraPosition),
];

const LIGHT_FIELDS: [(&str, LightField); 6] = [
    ("direction", LightField::Direction),
    ("position", LightField::Position),
    ("spot_direction", LightField::SpotDirection),
    ("cutoff", LightField::Cutoff),
    ("cos_cutoff", LightField::CosCutoff),
    ("color", LightField::Color),
];

const MATERIAL_FIELDS: [(&str, MaterialField); 5] = [
    ("diffuse", MaterialField::Diffuse),
    ("ambient", MaterialField::Ambient),
    ("specular", MaterialField::Specular),
    ("emissive", MaterialField::Emissive),
    ("shininess", MaterialField::Shininess),
];

fn names<T>(table: &[(&str, T)]) -> String {
    table.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
}

impl FromStr for Quantity {
    type Err = String;

    /// `pvm`, `view_model`, `view`, `model`, `projection`, `normal_matrix`,
    /// `light[i].field` (`light.field` is light 0) with an optional
    /// `@camera` (light vectors in camera space; default world), and
    /// `material.field`.
    fn from_str(name: &str) -> Result<Quantity, String> {
        let (base, space) = match name.split_once('@') {
            Some((b, "world")) => (b, ReadSpace::World),
            Some((b, "camera")) => (b, ReadSpace::Camera),
            Some((_, s)) => {
                return Err(format!(
                    "unknown space `@{s}` in `{name}` (world or camera)"
                ))
            }
            None => (name, ReadSpace::World),
        };
        if let Some(rest) = base.strip_prefix("light") {
            let (index, field) = light_field(rest)
                .ok_or_else(|| format!("`{name}`: expected light.field or light[i].field"))?;
            let field = LIGHT_FIELDS
                .iter()
                .find(|(n, _)| *n == field)
                .map(|(_, f)| *f)
                .ok_or_else(|| {
                    format!(
                        "unknown light quantity `{field}` in `{name}` ({})",
                        names(&LIGHT_FIELDS)
                    )
                })?;
            return Ok(Quantity::Light {
                index,
                field,
                space,
            });
        }
        if space == ReadSpace::Camera {
            return Err(format!("`{name}`: only light vectors take a space"));
        }
        if base.starts_with("gl.") {
            return gl_state(base).map(Quantity::Gl).ok_or_else(|| {
                format!(
                    "unknown GL state `{name}` (gl.light_source.{{{}}}, \
                     gl.front_light_product.{{{}}}, gl.light_model.ambient, \
                     gl.front_light_model_product.scene_color)",
                    GL_LIGHT_FIELDS.join(","),
                    GL_PRODUCT_FIELDS.join(",")
                )
            });
        }
        if let Some(field) = base.strip_prefix("material.") {
            return MATERIAL_FIELDS
                .iter()
                .find(|(n, _)| *n == field)
                .map(|(_, f)| Quantity::Material(*f))
                .ok_or_else(|| {
                    format!(
                        "unknown material quantity `{field}` ({})",
                        names(&MATERIAL_FIELDS)
                    )
                });
        }
        MATRICES
            .iter()
            .find(|(n, _)| *n == base)
            .map(|(_, q)| *q)
            .ok_or_else(|| {
                format!(
                    "unknown quantity `{name}` ({}, light[i].{{{}}}, material.{{{}}})",
                    names(&MATRICES),
                    names(&LIGHT_FIELDS),
                    names(&MATERIAL_FIELDS)
                )
            })
    }
}

fn light_field(rest: &str) -> Option<(usize, &str)> {
    if let Some(f) = rest.strip_prefix('.') {
        return Some((0, f));
    }
    let rest = rest.strip_prefix('[')?;
    let (i, f) = rest.split_once("].")?;
    Some((i.parse().ok()?, f))
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let find = |q: &Quantity| MATRICES.iter().find(|(_, m)| m == q).map(|(n, _)| *n);
        match self {
            Quantity::Light {
                index,
                field,
                space,
            } => {
                let name = LIGHT_FIELDS
                    .iter()
                    .find(|(_, x)| x == field)
                    .map_or("?", |(n, _)| *n);
                write!(f, "light[{index}].{name}")?;
                if *space == ReadSpace::Camera {
                    f.write_str("@camera")?;
                }
                Ok(())
            }
            Quantity::Material(m) => {
                let name = MATERIAL_FIELDS
                    .iter()
                    .find(|(_, x)| x == m)
                    .map_or("?", |(n, _)| *n);
                write!(f, "material.{name}")
            }
            Quantity::Gl(g) => write!(f, "{g}"),
            q => f.write_str(find(q).unwrap_or("?")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_parses_and_prints_back() {
        for s in [
            "pvm",
            "normal_matrix",
            "camera.position",
            "light[0].direction",
            "light[2].spot_direction@camera",
            "material.shininess",
            "gl.light_source.spot_cos_cutoff",
            "gl.front_light_product.diffuse",
            "gl.front_light_model_product.scene_color",
        ] {
            let q: Quantity = s.parse().unwrap();
            assert_eq!(q.to_string(), s);
        }
        assert_eq!(
            "light.cutoff".parse::<Quantity>().unwrap().to_string(),
            "light[0].cutoff"
        );
    }

    #[test]
    fn typos_say_what_exists() {
        let e = "material.difuse".parse::<Quantity>().unwrap_err();
        assert!(e.contains("diffuse"), "{e}");
        assert!("pvm@camera".parse::<Quantity>().is_err());
        assert!("light[x].color".parse::<Quantity>().is_err());
        assert!("light.direction@eye".parse::<Quantity>().is_err());
    }
}
