//! The effect set of a scene: which terms of its program's lighting model
//! actually contribute, derived once per scene from the model and the
//! scene's values, so that the reference evaluates only those (Mesa's
//! fixed-function shaders are specialised on a state key the same way).

use serde::Serialize;

use crate::model::{
    AlphaOut, Ambient, CutoffTest, Guard, LightKind, LightingModel, SpecularForm, SpecularGate,
    Term,
};
use crate::scene::Material;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Effects {
    pub light: LightKind,
    pub emissive: bool,
    /// `max(n.l, 0) * Kd` contributes.
    pub diffuse: bool,
    /// The ambient form, `none` where it cannot change a colour.
    pub ambient: Ambient,
    pub specular: bool,
    /// The specular term's base: the half vector or the reflection vector.
    pub form: SpecularForm,
    pub spot: bool,
    pub gate: SpecularGate,
    pub cutoff: CutoffTest,
    pub alpha: AlphaOut,
    pub fixed_shininess: Option<f64>,
    pub guards: Guards,
    /// The lit colour is modulated by a texture.
    pub texture: bool,
    /// OpenGL 2.1's equation instead of the notes' (the legacy programs).
    pub gl: Option<GlEffects>,
}

/// What a GL 2.1 model evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct GlEffects {
    pub lights: usize,
    pub local_viewer: bool,
    /// The specular term contributes (a zero material specular colour
    /// makes every light's specular product zero).
    pub specular: bool,
}

/// The model's guarded forms (see [`Guard`]), as flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Guards {
    pub normalize: bool,
    pub pow: bool,
    pub acos: bool,
}

impl Guards {
    pub fn of(guards: &[Guard]) -> Guards {
        Guards {
            normalize: guards.contains(&Guard::SafeNormalize),
            pow: guards.contains(&Guard::SafePow),
            acos: guards.contains(&Guard::ClampAcos),
        }
    }
}

fn nonzero(c: &[f64; 4]) -> bool {
    c.iter().any(|x| *x != 0.0)
}

impl Effects {
    /// What the model computes, less what the scene's values make a no-op:
    /// a zero specular colour, a zero emissive colour, zero ambient in the
    /// additive form, or in the floor form where every lit value is >= 0.
    pub fn derive(model: &LightingModel, material: &Material) -> Effects {
        let full = Effects::full(model);
        if let Some(g) = full.gl {
            // GL's products carry the scene's values: a zero material
            // specular colour zeroes every light's specular product (its
            // alpha does not count: GL's alpha is the diffuse alpha).
            return Effects {
                gl: Some(GlEffects {
                    specular: material.specular[..3].iter().any(|x| *x != 0.0),
                    ..g
                }),
                ..full
            };
        }
        let non_negative = material
            .diffuse
            .iter()
            .chain(&material.specular)
            .all(|x| *x >= 0.0);
        let ambient = match full.ambient {
            Ambient::Additive if !nonzero(&material.ambient) => Ambient::None,
            Ambient::Floor if non_negative && material.ambient.iter().all(|x| *x <= 0.0) => {
                Ambient::None
            }
            a => a,
        };
        Effects {
            emissive: full.emissive && nonzero(&material.emissive),
            diffuse: full.diffuse && nonzero(&material.diffuse),
            ambient,
            specular: full.specular && nonzero(&material.specular),
            ..full
        }
    }

    /// Every term of the model, whatever the scene's values: what a
    /// reference that does not specialise on the scene evaluates.
    pub fn full(model: &LightingModel) -> Effects {
        let has = |t: Term| model.terms.contains(&t);
        Effects {
            light: model.light,
            emissive: has(Term::Emissive),
            diffuse: has(Term::Diffuse),
            ambient: model.ambient,
            specular: has(Term::Specular),
            form: model.specular,
            spot: model.light == LightKind::Spot,
            gate: model.specular_gate,
            cutoff: model.cutoff,
            alpha: model.alpha,
            fixed_shininess: model.fixed_shininess,
            guards: Guards::of(&model.guards),
            texture: model.texture.is_some(),
            gl: model.gl.map(|g| GlEffects {
                lights: g.lights as usize,
                local_viewer: g.local_viewer,
                specular: true,
            }),
        }
    }

    /// No term of any model: a program without one, whose own stages are
    /// evaluated instead.
    pub fn none() -> Effects {
        Effects {
            light: LightKind::Directional,
            emissive: false,
            diffuse: false,
            ambient: Ambient::None,
            specular: false,
            form: SpecularForm::default(),
            spot: false,
            gate: Default::default(),
            cutoff: Default::default(),
            alpha: Default::default(),
            fixed_shininess: None,
            guards: Guards::default(),
            texture: false,
            gl: None,
        }
    }

    /// Only the diffuse term (the benchmark's cheap end).
    pub fn diffuse_only(&self) -> Effects {
        Effects {
            emissive: false,
            ambient: Ambient::None,
            specular: false,
            spot: false,
            ..self.clone()
        }
    }

    /// The set as names, for every report.
    pub fn names(&self) -> Vec<String> {
        if let Some(g) = self.gl {
            let viewer = if g.local_viewer { "local" } else { "infinite" };
            let mut out = vec![format!("gl2.1:{}-lights:{viewer}-viewer", g.lights)];
            if g.specular {
                out.push("specular".into());
            }
            if self.texture {
                out.push("texture:modulate".into());
            }
            return out;
        }
        let mut out = vec![format!("light:{}", kebab(&self.light))];
        if self.emissive {
            out.push("emissive".into());
        }
        if self.diffuse {
            out.push("diffuse".into());
        }
        match self.ambient {
            Ambient::None => {}
            Ambient::Additive => out.push("ambient:additive".into()),
            Ambient::Floor => out.push("ambient:floor".into()),
            Ambient::ScaledAdditive { factor } => {
                out.push(format!("ambient:scaled-additive({factor})"))
            }
            Ambient::ScaledFloor { factor } => out.push(format!("ambient:scaled-floor({factor})")),
        }
        if self.specular {
            let form = match self.form {
                SpecularForm::BlinnPhong => "",
                SpecularForm::PhongReflect => ":reflect",
            };
            out.push(match self.gate {
                SpecularGate::Diffuse => format!("specular:gated{form}"),
                SpecularGate::None => format!("specular{form}"),
            });
        }
        if self.spot {
            out.push(format!("spot:{}", kebab(&self.cutoff)));
        }
        if self.texture {
            out.push("texture:modulate".into());
        }
        out
    }
}

fn kebab<T: Serialize>(v: &T) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}
