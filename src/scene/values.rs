//! The values of a scene's quantities, in f64: what the packer writes into
//! uniform bytes and what the CPU reference starts from (cast to f32 both).

use glam::{DMat3, DMat4, DVec3, DVec4};

use super::quantity::{GlState, LightField, MaterialField, Quantity};
use super::{LightKind, Material, Matrices, WorldLight};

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
    /// `gl_LightModel.ambient`.
    pub light_model_ambient: [f64; 4],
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
            light_model_ambient: scene.light_model.ambient,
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
            Quantity::CameraPosition => {
                vec4(m.view.inverse().transform_point3(DVec3::ZERO).extend(1.0))
            }
            Quantity::Material(f) => match f {
                MaterialField::Diffuse => Value::Vector(mat.diffuse.to_vec()),
                MaterialField::Ambient => Value::Vector(mat.ambient.to_vec()),
                MaterialField::Specular => Value::Vector(mat.specular.to_vec()),
                MaterialField::Emissive => Value::Vector(mat.emissive.to_vec()),
                MaterialField::Shininess => Value::Scalar(*mat.shininess.get_ref()),
            },
            Quantity::Light { .. } => unreachable!("handled above"),
            Quantity::Gl(g) => self.gl_state(*g),
        })
    }
}

/// GL's `gl_MaxLights`.
pub const GL_MAX_LIGHTS: usize = 8;

impl SceneValues {
    /// One field of GL's light state for every light, flat.
    fn gl_state(&self, g: GlState) -> Value {
        let mat = &self.material;
        let mul = |a: [f64; 4], b: [f64; 4]| -> [f64; 4] { std::array::from_fn(|c| a[c] * b[c]) };
        match g {
            GlState::LightModelAmbient => Value::Vector(self.light_model_ambient.to_vec()),
            GlState::SceneColor => {
                let a = mul(self.light_model_ambient, mat.ambient);
                Value::Vector((0..4).map(|c| mat.emissive[c] + a[c]).collect())
            }
            GlState::LightSource(f) => Value::Vector(
                (0..GL_MAX_LIGHTS)
                    .flat_map(|i| self.gl_light(i)[f].clone())
                    .collect(),
            ),
            GlState::Product(f) => {
                let m = [mat.ambient, mat.diffuse, mat.specular][f];
                Value::Vector(
                    (0..GL_MAX_LIGHTS)
                        .flat_map(|i| {
                            let l = &self.gl_light(i)[f];
                            mul([l[0], l[1], l[2], l[3]], m)
                        })
                        .collect(),
                )
            }
        }
    }

    /// Light `i` as GL stores it, in the order of `GL_LIGHT_FIELDS`.
    pub fn gl_light(&self, i: usize) -> [Vec<f64>; 12] {
        let v4 = |v: DVec3, w: f64| vec![v.x, v.y, v.z, w];
        let Some(l) = self.lights.get(i) else {
            // GL's defaults for lights 1-7 (a light the scene lacks).
            return [
                vec![0.0, 0.0, 0.0, 1.0],
                vec![0.0, 0.0, 0.0, 1.0],
                vec![0.0, 0.0, 0.0, 1.0],
                vec![0.0, 0.0, 1.0, 0.0],
                vec![0.0, 0.0, 1.0, 0.0],
                vec![0.0, 0.0, -1.0],
                vec![0.0],
                vec![180.0],
                vec![-1.0],
                vec![1.0],
                vec![0.0],
                vec![0.0],
            ];
        };
        let view = self.matrices.view;
        let (position, w) = match l.kind {
            LightKind::Directional => (view.transform_vector3(l.direction), 0.0),
            _ => (view.transform_point3(l.position), 1.0),
        };
        let spot = l.kind == LightKind::Spot;
        // The half vector of an infinite viewer (Mesa's): normalize(L + (0, 0, 1)).
        let half = (position.normalize_or_zero() + DVec3::Z).normalize_or_zero();
        [
            v4(l.ambient, 1.0),
            v4(l.color, 1.0),
            v4(l.color, 1.0),
            v4(position, w),
            v4(half, 0.0),
            if spot {
                view.transform_vector3(l.spot_direction).to_array().to_vec()
            } else {
                vec![0.0, 0.0, -1.0]
            },
            vec![l.exponent],
            vec![if spot { l.cutoff.to_degrees() } else { 180.0 }],
            vec![if spot { l.cutoff.cos() } else { -1.0 }],
            vec![l.attenuation[0]],
            vec![l.attenuation[1]],
            vec![l.attenuation[2]],
        ]
    }
}
