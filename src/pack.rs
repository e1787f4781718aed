//! Uniform bytes for each block, filled by member name at the reflected
//! offsets. Which scene quantity goes into which member is declared (the
//! manifest's `uniforms`, then the program's, then the scene's), never
//! hard-coded per shader; a member with no source is an error naming it.

use std::collections::BTreeMap;

use glam::{DMat3, DMat4, DVec3, DVec4};

use crate::scene::quantity::{LightField, MaterialField, Quantity};

use crate::corpus::UniformSource;
use crate::diag::Diagnostic;
use crate::reflect::BlockReflection;
use crate::rules::{layout_of, Rules};
use crate::scene::{Material, Matrices, WorldLight};
use crate::types::{GlslType, Scalar};

/// A value before it is cast to the member's type (f64 until packed).
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Scalar(f64),
    Vector(Vec<f64>),
    /// Columns.
    Matrix(Vec<Vec<f64>>),
}

/// The scene quantities a uniform can be fed from.
#[derive(Debug, Clone)]
pub struct SceneValues {
    pub matrices: Matrices,
    pub lights: Vec<WorldLight>,
    pub material: Material,
}

fn mat4(m: DMat4) -> Value {
    Value::Matrix(m.to_cols_array_2d().iter().map(|c| c.to_vec()).collect())
}

fn mat3(m: DMat3) -> Value {
    Value::Matrix(m.to_cols_array_2d().iter().map(|c| c.to_vec()).collect())
}

fn vec3(v: DVec3) -> Value {
    Value::Vector(v.to_array().to_vec())
}

fn vec4(v: DVec4) -> Value {
    Value::Vector(v.to_array().to_vec())
}

impl SceneValues {
    /// The quantities of a scene: its f64 matrices, world-space lights, material.
    pub fn of(scene: &crate::scene::Scene) -> Self {
        Self {
            matrices: scene.matrices(),
            lights: scene.world_lights(),
            material: scene.material.clone(),
        }
    }

    /// The value of a quantity (see [`Quantity`]). Light vectors are kept in
    /// world space; a quantity read `@camera` is moved by the scene's one
    /// change-of-space table ([`crate::scene::Matrices::from_world`]).
    pub fn quantity(&self, q: &Quantity) -> Result<Value, String> {
        let m = &self.matrices;
        if let Quantity::Light {
            index,
            field,
            space,
        } = *q
        {
            let l = self
                .lights
                .get(index)
                .ok_or_else(|| format!("`{q}`: the scene has {} light(s)", self.lights.len()))?;
            let to = m.from_world(space);
            return Ok(match field {
                LightField::Direction => {
                    vec4(DVec4::from((to.transform_vector3(l.direction), 0.0)))
                }
                LightField::Position => vec4(DVec4::from((to.transform_point3(l.position), 1.0))),
                LightField::SpotDirection => vec3(to.transform_vector3(l.spot_direction)),
                LightField::Cutoff => Value::Scalar(l.cutoff),
                LightField::CosCutoff => Value::Scalar(l.cutoff.cos()),
                LightField::Color => vec3(l.color),
            });
        }
        let mat = &self.material;
        Ok(match q {
            Quantity::Pvm => mat4(m.pvm),
            Quantity::ViewModel => mat4(m.view_model),
            Quantity::View => mat4(m.view),
            Quantity::Model => mat4(m.model),
            Quantity::Projection => mat4(m.projection),
            Quantity::NormalMatrix => mat3(m.normal),
            Quantity::Material(f) => match f {
                MaterialField::Diffuse => Value::Vector(mat.diffuse.to_vec()),
                MaterialField::Ambient => Value::Vector(mat.ambient.to_vec()),
                MaterialField::Specular => Value::Vector(mat.specular.to_vec()),
                MaterialField::Emissive => Value::Vector(mat.emissive.to_vec()),
                MaterialField::Shininess => Value::Scalar(*mat.shininess.get_ref()),
            },
            Quantity::Light { .. } => unreachable!("handled above"),
        })
    }
}

fn resolve(source: &UniformSource, values: Option<&SceneValues>) -> Result<Value, String> {
    match source {
        UniformSource::Number(x) => Ok(Value::Scalar(*x)),
        UniformSource::Vector(v) => Ok(Value::Vector(v.clone())),
        UniformSource::Quantity(q) => values
            .ok_or_else(|| format!("`{q}` needs a scene"))?
            .quantity(q),
    }
}

/// Writes `value` as `ty` at `offset` (matrix columns `matrix_stride` apart).
fn write(
    buf: &mut [u8],
    offset: usize,
    ty: &GlslType,
    matrix_stride: u32,
    value: &Value,
) -> Result<(), String> {
    let end = offset + layout_of(ty, Rules::Std140).size as usize;
    if end > buf.len() {
        return Err(format!(
            "bytes {offset}..{end} lie outside the {}-byte block",
            buf.len()
        ));
    }
    let put = |buf: &mut [u8], at: usize, bytes: [u8; 4]| buf[at..at + 4].copy_from_slice(&bytes);
    let scalar_bytes = |s: Scalar, x: f64| -> Result<[u8; 4], String> {
        Ok(match s {
            Scalar::Float => (x as f32).to_le_bytes(),
            Scalar::Int if x.fract() == 0.0 && x.abs() <= f64::from(i32::MAX) => {
                (x as i32).to_le_bytes()
            }
            Scalar::Uint | Scalar::Bool
                if x.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&x) =>
            {
                (x as u32).to_le_bytes()
            }
            _ => return Err(format!("{x} is not a valid {s:?}")),
        })
    };
    match (ty, value) {
        (GlslType::Scalar { scalar }, Value::Scalar(x)) => {
            put(buf, offset, scalar_bytes(*scalar, *x)?)
        }
        (GlslType::Scalar { scalar }, Value::Vector(v)) if v.len() == 1 => {
            put(buf, offset, scalar_bytes(*scalar, v[0])?)
        }
        // A longer vector is truncated (a vec4 colour into a vec3 member).
        (GlslType::Vector { scalar, size }, Value::Vector(v)) if v.len() >= *size as usize => {
            for (k, x) in v.iter().take(*size as usize).enumerate() {
                put(buf, offset + 4 * k, scalar_bytes(*scalar, *x)?);
            }
        }
        (GlslType::Matrix { columns, rows, .. }, Value::Matrix(cols))
            if cols.len() >= *columns as usize
                && cols.iter().all(|c| c.len() >= *rows as usize) =>
        {
            for (c, col) in cols.iter().take(*columns as usize).enumerate() {
                for (r, x) in col.iter().take(*rows as usize).enumerate() {
                    put(
                        buf,
                        offset + c * matrix_stride as usize + 4 * r,
                        (*x as f32).to_le_bytes(),
                    );
                }
            }
        }
        (t, v) => return Err(format!("cannot write {} into a `{t}`", describe(v))),
    }
    Ok(())
}

fn describe(v: &Value) -> String {
    match v {
        Value::Scalar(_) => "a scalar".into(),
        Value::Vector(v) => format!("a {}-component vector", v.len()),
        Value::Matrix(c) => format!("a {}x{} matrix", c.len(), c.first().map_or(0, Vec::len)),
    }
}

/// The bytes of one block: every member from its declared source, at the
/// offsets naga's IR gives (the layout check proves them equal to std140),
/// sized to WGSL's minimum binding size.
pub fn pack_block(
    block: &BlockReflection,
    sources: &BTreeMap<String, UniformSource>,
    values: Option<&SceneValues>,
) -> Result<Vec<u8>, Vec<Diagnostic>> {
    let size = block.wgsl_size.unwrap_or(0) as usize;
    let mut buf = vec![0u8; size];
    let mut errors = Vec::new();
    for m in &block.members {
        let key = format!("{}.{}", block.id.name, m.name);
        let Some(ir) = m.naga else {
            errors.push(Diagnostic::error(
                crate::diag::Code::PackLayout,
                format!("`{key}` has no offset in naga's IR"),
                m.location.clone(),
            ));
            continue;
        };
        let Some(source) = sources.get(&key) else {
            errors.push(
                Diagnostic::error(
                    crate::diag::Code::PackNoSource,
                    format!(
                        "uniform `{key}` \
                    has no source"
                    ),
                    m.location.clone(),
                )
                .with_note(format!(
                    "declare one in the manifest's or the scene's \
                        `uniforms`, e.g. \"{key}\" = \"material.diffuse\""
                )),
            );
            continue;
        };
        let result = resolve(source, values).and_then(|v| {
            write(
                &mut buf,
                ir.offset as usize,
                &m.ty,
                ir.matrix_stride.unwrap_or(16),
                &v,
            )
        });
        if let Err(e) = result {
            errors.push(Diagnostic::error(
                crate::diag::Code::PackValue,
                format!("uniform `{key}`: {e}"),
                m.location.clone(),
            ));
        }
    }
    if errors.is_empty() {
        Ok(buf)
    } else {
        Err(errors)
    }
}
