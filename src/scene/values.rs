//! The values of a scene's quantities, in f64: what the packer writes into
//! uniform bytes and what the CPU reference starts from (cast to f32 both).

use glam::{DMat3, DMat4, DVec3, DVec4};

use super::quantity::{LightField, MaterialField, Quantity};
use super::{Material, Matrices, WorldLight};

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
    pub fn of(scene: &super::Scene) -> Self {
        Self {
            matrices: scene.matrices(),
            lights: scene.world_lights(),
            material: scene.material.clone(),
        }
    }

    /// The value of a quantity (see [`Quantity`]). Light vectors are kept in
    /// world space; a quantity read `@camera` is moved by the scene's one
    /// change-of-space table ([`Matrices::from_world`]).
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
