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
    Light {
        index: usize,
        field: LightField,
        space: ReadSpace,
    },
    Material(MaterialField),
}

const MATRICES: [(&str, Quantity); 6] = [
    ("pvm", Quantity::Pvm),
    ("view_model", Quantity::ViewModel),
    ("view", Quantity::View),
    ("model", Quantity::Model),
    ("projection", Quantity::Projection),
    ("normal_matrix", Quantity::NormalMatrix),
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
            "light[0].direction",
            "light[2].spot_direction@camera",
            "material.shininess",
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
