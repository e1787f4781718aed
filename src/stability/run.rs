//! Runs a program's hard cases: each point probed on the GPU (the stage
//! alone, exact inputs) and evaluated by the reference, then classified.

use std::collections::BTreeMap;

use glam::{DMat4, DVec3, DVec4};
use serde::Serialize;

use super::catalogue::{catalogue, HardCase, Point, SPOT_AXIS, SPOT_CUTOFF};
use crate::diag::{Code, Diagnostic, Location};
use crate::gpu::{Gpu, UniformBuffer};
use crate::model::{LightKind, Shading};
use crate::port::PortedVar;
use crate::probe::{self, Case};
use crate::program::{ReadyProgram, ReadyStage};
use crate::reference::shade::{hard, open};
use crate::reference::{
    evaluate_point, Bounded, PointInputs, PointOutput, PointRef, Profile, Uniforms,
};
use crate::scene::effects::Effects;
use crate::scene::values::SceneValues;
use crate::scene::{Material, Matrices, WorldLight};
use crate::Stage;

/// How a hard case came out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Class {
    /// Finite and within the derived bound.
    Stable,
    /// The result depends on a rule the specification leaves open: finite
    /// on this device, possibly not on another.
    Undefined,
    /// NaN or infinity, or an error beyond the bound.
    Unstable,
}

/// One (program, stage, case): its worst point.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub program: String,
    pub stage: Stage,
    /// The shader file the stage runs.
    pub shader: String,
    pub case: String,
    pub what: String,
    pub class: Class,
    pub reason: String,
    /// The spec rules the evaluation met (`normalize(0)`, `pow(0, y <= 0)`,
    /// `acos(|x| > 1)`).
    pub rules: Vec<String>,
    /// The stage outputs the values below are of, each with its number of
    /// components, in order (`colorOut` 4, or a Phong vertex stage's normal,
    /// eye and light vectors, 3 each).
    pub outputs: Vec<(String, usize)>,
    /// The worst point's GPU output, reference value and bound (JSON `null`
    /// for a value that is not finite).
    pub gpu: Vec<f32>,
    pub reference: Vec<f64>,
    pub bound: Vec<f64>,
    /// Largest error over bound of the worst point (`null`: no finite bound).
    pub ratio: Option<f64>,
    pub points: usize,
    pub worst_point: usize,
}

/// The roles of a stage's inputs, in the order of its reflected inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Normal,
    Eye,
    Light,
    Position,
    Colour,
    /// A texture coordinate: any value (a probe binds white textures).
    TexCoord,
}

/// The role of a variable by its name (`DataIn.lightDir`, `normalV`), or
/// for a vertex input by the manifest's attribute map.
fn role(v: &PortedVar, attributes: &BTreeMap<String, String>) -> Option<Role> {
    let attr = attributes.get(&v.name).map(String::as_str);
    let name = v.name.rsplit('.').next().unwrap_or(&v.name).to_lowercase();
    match attr {
        Some("position") => return Some(Role::Position),
        Some("normal") => return Some(Role::Normal),
        Some("texcoord") => return Some(Role::TexCoord),
        _ => {}
    }
    if name.contains("normal") {
        Some(Role::Normal)
    } else if name.contains("eye") {
        Some(Role::Eye)
    } else if name.contains("light") {
        Some(Role::Light)
    } else if name.contains("colo") {
        Some(Role::Colour)
    } else if name.contains("texcoord") || name == "uv" {
        Some(Role::TexCoord)
    } else {
        None
    }
}

fn roles(
    vars: &[PortedVar],
    attributes: &BTreeMap<String, String>,
    what: &str,
    file: &str,
) -> Result<Vec<Role>, Diagnostic> {
    vars.iter()
        .map(|v| {
            role(v, attributes).ok_or_else(|| {
                Diagnostic::error(
                    Code::StabilityRole,
                    format!(
                        "cannot tell what {what} `{}` holds (a normal, eye, light, position \
                            or colour): the hard cases cannot feed it",
                        v.name
                    ),
                    v.source.clone(),
                )
                .with_note(format!("in {file}"))
            })
        })
        .collect()
}

/// The base values of a case: camera = world (identity view), the model
/// of the case, a projection that puts every vertex at the centre of its
/// probe viewport, a light placed so the stage sees the point's `l`.
fn values(kind: LightKind, case: &HardCase, p: &Point) -> (SceneValues, [f32; 3]) {
    let model = case.setup.model.unwrap_or(DMat4::IDENTITY);
    let collapse = DMat4::from_cols(
        DVec4::ZERO,
        DVec4::ZERO,
        DVec4::ZERO,
        DVec4::new(0.0, 0.0, 0.5, 1.0),
    );
    let view_model = model;
    let normal = glam::DMat3::from_mat4(view_model).inverse().transpose();
    let eye = DVec3::from(p.e.map(f64::from));
    let light = DVec3::from(p.l.map(f64::from));
    // The camera-space position is -e; the attribute is in model space.
    let position = model.inverse().transform_point3(-eye);
    let matrices = Matrices {
        model,
        view: DMat4::IDENTITY,
        projection: collapse,
        view_model,
        pvm: collapse * view_model,
        normal,
    };
    let light = WorldLight {
        kind,
        direction: light,
        position: -eye + light,
        spot_direction: DVec3::from(SPOT_AXIS),
        cutoff: SPOT_CUTOFF,
        color: DVec3::ONE,
        ambient: DVec3::ZERO,
        exponent: 0.0,
        attenuation: [1.0, 0.0, 0.0],
    };
    let material = Material {
        diffuse: [0.8, 0.6, 0.4, 1.0],
        ambient: [0.1, 0.1, 0.1, 1.0],
        specular: [1.0, 1.0, 1.0, 1.0],
        emissive: [0.0, 0.0, 0.0, 1.0],
        shininess: toml::Spanned::new(0..0, case.setup.shininess.unwrap_or(20.0)),
    };
    let v = SceneValues {
        matrices,
        lights: vec![light],
        material,
        light_model_ambient: [0.2, 0.2, 0.2, 1.0],
    };
    (v, position.to_array().map(|c| c as f32))
}

/// A probe input value for a role.
fn input(role: Role, p: &Point, position: [f32; 3], ty_components: usize) -> Vec<f32> {
    let v = match role {
        Role::Normal => p.n,
        Role::Eye => p.e,
        Role::Light => p.l,
        Role::Position => position,
        Role::Colour => [0.0; 3],
        Role::TexCoord => [0.5; 3],
    };
    let mut out = v.to_vec();
    // A vec4 position gets w = 1.
    out.resize(ty_components, 1.0);
    out
}

/// The worst-to-best order of points.
fn rank(c: Class, ratio: Option<f64>) -> (Class, f64) {
    (c, ratio.unwrap_or(f64::INFINITY))
}

struct Verdict {
    class: Class,
    reason: String,
    ratio: Option<f64>,
    alt: usize,
}

fn names(r: &PointRef) -> (Vec<&'static str>, Vec<&'static str>) {
    (open::names(r.ctx.open), hard::names(r.ctx.hard))
}

/// Classifies a GPU value against the reference of its point.
fn classify(gpu: &[f32], r: &PointRef) -> Verdict {
    let (rules, hards) = names(r);
    let hard_note = if hards.is_empty() {
        String::new()
    } else {
        format!(" ({})", hards.join(", "))
    };
    if let Some(bad) = gpu.iter().find(|c| !c.is_finite()) {
        let what = if bad.is_nan() { "NaN" } else { "infinity" };
        let reason = if rules.is_empty() {
            format!("{what} where the reference is defined{hard_note}")
        } else {
            format!(
                "{what} from {}, undefined by the specification",
                rules.join(", ")
            )
        };
        return Verdict {
            class: Class::Unstable,
            reason,
            ratio: None,
            alt: 0,
        };
    }
    if !rules.is_empty() {
        return Verdict {
            class: Class::Undefined,
            reason: format!(
                "{} is undefined by the specification: finite here, may differ on another device",
                rules.join(", ")
            ),
            ratio: None,
            alt: 0,
        };
    }
    // A side of a branch the reference cannot bound makes every side moot.
    let unbounded = r
        .alts
        .iter()
        .flatten()
        .any(|b| !b.v.is_finite() || !b.e.is_finite());
    if unbounded {
        return Verdict {
            class: Class::Unstable,
            reason: format!("the reference has no finite error bound{hard_note}"),
            ratio: None,
            alt: 0,
        };
    }
    // Every bound is finite here (the unbounded case returned above).
    let ratio_of = |alt: &[Bounded]| -> f64 {
        gpu.iter()
            .zip(alt)
            .map(|(g, b)| {
                let d = (f64::from(*g) - b.v).abs();
                if d == 0.0 {
                    0.0
                } else if b.e > 0.0 {
                    d / b.e
                } else {
                    f64::INFINITY
                }
            })
            .fold(0.0, f64::max)
    };
    let best = r
        .alts
        .iter()
        .enumerate()
        .map(|(i, a)| (i, ratio_of(a)))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    match best {
        None => Verdict {
            class: Class::Unstable,
            reason: "the reference gave no value for the point".to_string(),
            ratio: None,
            alt: 0,
        },
        Some((alt, q)) if q <= 1.0 => Verdict {
            class: Class::Stable,
            reason: if r.alts.len() > 1 {
                format!("within the bound of a branch the bound leaves open{hard_note}")
            } else {
                format!("within the bound{hard_note}")
            },
            ratio: Some(q),
            alt,
        },
        Some((alt, q)) => Verdict {
            class: Class::Unstable,
            reason: format!("{q:.1} times the derived bound{hard_note}"),
            ratio: Some(q),
            alt,
        },
    }
}

/// A stage of a program with its shader file and the roles of its inputs
/// and outputs.
struct Probed<'a> {
    program: &'a ReadyProgram,
    stage: Stage,
    ready: &'a ReadyStage,
    file: String,
    inputs: Vec<Role>,
    output: PointOutput,
    outputs: Vec<Role>,
}

impl<'a> Probed<'a> {
    fn new(program: &'a ReadyProgram, stage: Stage) -> Result<Self, Diagnostic> {
        let (ready, file) = match stage {
            Stage::Vertex => (&program.vertex, &program.spec.vertex),
            Stage::Fragment => (&program.fragment, &program.spec.fragment),
        };
        let file = program.dir.join(file).display().to_string();
        let inputs = roles(
            &ready.reflection.inputs,
            &program.attributes,
            "input",
            &file,
        )?;
        let shading = program.spec.model.as_ref().map(|m| m.shading);
        let (output, outputs) = match (stage, shading) {
            (Stage::Vertex, Some(Shading::Phong)) => (
                PointOutput::Vectors,
                roles(&ready.reflection.outputs, &BTreeMap::new(), "output", &file)?,
            ),
            _ => (PointOutput::Colour, vec![Role::Colour]),
        };
        Ok(Self {
            program,
            stage,
            ready,
            file,
            inputs,
            output,
            outputs,
        })
    }

    fn reference(&self, u: &Uniforms, fx: &Effects, p: &Point, position: [f32; 3]) -> PointRef {
        let inputs = match self.stage {
            Stage::Fragment => PointInputs::Vectors {
                normal: p.n,
                eye: p.e,
                light: p.l,
            },
            Stage::Vertex => PointInputs::Attributes {
                position,
                normal: p.n,
            },
        };
        evaluate_point(u, fx, &Profile::LAVAPIPE, inputs, self.output)
    }

    /// The GPU outputs of a group of points that share uniforms, each in
    /// the reference's component order.
    fn gpu(
        &self,
        gpu: &Gpu,
        uniforms: &[UniformBuffer],
        cases: &[Case],
    ) -> Result<Vec<Vec<f32>>, String> {
        let key = format!("stability {} {}", self.program.spec.name, self.stage.name());
        let r = &self.ready.reflection;
        let module = &self.ready.translation.module;
        match self.stage {
            Stage::Fragment => {
                let out =
                    probe::probe_fragment(gpu, module, &r.inputs, uniforms, cases, Some(&key))
                        .map_err(|e| e.to_string())?;
                Ok(out.into_iter().map(|c| c.to_vec()).collect())
            }
            Stage::Vertex => {
                let out = probe::probe_vertex(
                    gpu,
                    module,
                    &r.inputs,
                    &r.outputs,
                    uniforms,
                    cases,
                    Some(&key),
                )
                .map_err(|e| e.to_string())?;
                (0..cases.len())
                    .map(|i| {
                        let mut v = Vec::new();
                        for want in self.wanted_outputs() {
                            let k = self
                                .outputs
                                .iter()
                                .position(|o| *o == want)
                                .ok_or("missing output")?;
                            let n = r.outputs[k].ty.components();
                            let got = out[k][i].ok_or("the probe's point was clipped")?;
                            v.extend_from_slice(&got[..n.min(4)]);
                        }
                        Ok(v)
                    })
                    .collect()
            }
        }
    }

    /// The outputs a row's values are of, with their component counts.
    fn shown(&self) -> Vec<(String, usize)> {
        let r = &self.ready.reflection;
        self.wanted_outputs()
            .iter()
            .filter_map(|want| {
                let k = self.outputs.iter().position(|o| o == want)?;
                let o = &r.outputs[k];
                Some((o.name.clone(), o.ty.components().min(4)))
            })
            .collect()
    }

    fn wanted_outputs(&self) -> Vec<Role> {
        match self.output {
            PointOutput::Colour => vec![Role::Colour],
            PointOutput::Vectors => vec![Role::Normal, Role::Eye, Role::Light],
        }
    }
}

/// Runs every case of one stage of a program.
pub fn run_stage(
    gpu: &Gpu,
    program: &ReadyProgram,
    stage: Stage,
) -> Result<Vec<Row>, Vec<Diagnostic>> {
    let probed = Probed::new(program, stage).map_err(|d| vec![d])?;
    let model = program
        .spec
        .model_or_error(Location::file(probed.file.clone()))
        .map_err(|d| vec![d])?;
    let mut rows = Vec::new();
    for case in catalogue(model, stage) {
        let mut refs = Vec::new();
        let mut groups: Vec<(Vec<UniformBuffer>, Vec<Case>, Vec<usize>)> = Vec::new();
        for (i, p) in case.points.iter().enumerate() {
            let (values, position) = values(model.light, &case, p);
            let fx = Effects::derive(model, &values.material);
            let u = Uniforms::of(&values).map_err(|e| {
                vec![Diagnostic::error(
                    Code::ProbeCase,
                    e.to_string(),
                    Location::file(probed.file.clone()),
                )]
            })?;
            refs.push(probed.reference(&u, &fx, p, position));
            let buffers = program.uniforms(Some(&values), &BTreeMap::new())?;
            let inputs: Case = probed
                .inputs
                .iter()
                .zip(&probed.ready.reflection.inputs)
                .map(|(r, v)| input(*r, p, position, v.ty.components()))
                .collect();
            let same = |g: &(Vec<UniformBuffer>, Vec<Case>, Vec<usize>)| {
                g.0.iter().zip(&buffers).all(|(a, b)| a.bytes == b.bytes)
            };
            match groups.iter_mut().find(|g| same(g)) {
                Some(g) => {
                    g.1.push(inputs);
                    g.2.push(i);
                }
                None => groups.push((buffers, vec![inputs], vec![i])),
            }
        }
        let mut outputs = vec![Vec::new(); case.points.len()];
        for (buffers, cases, index) in &groups {
            let got = probed.gpu(gpu, buffers, cases).map_err(|e| {
                vec![Diagnostic::error(
                    Code::GpuProbe,
                    e,
                    Location::file(probed.file.clone()),
                )]
            })?;
            for (k, g) in index.iter().zip(got) {
                outputs[*k] = g;
            }
        }
        rows.push(row(&probed, &case, &outputs, &refs));
    }
    Ok(rows)
}

fn row(probed: &Probed, case: &HardCase, outputs: &[Vec<f32>], refs: &[PointRef]) -> Row {
    let verdicts: Vec<Verdict> = outputs
        .iter()
        .zip(refs)
        .map(|(g, r)| classify(g, r))
        .collect();
    let worst = (0..verdicts.len())
        .max_by(|&a, &b| {
            let (ka, kb) = (
                rank(verdicts[a].class, verdicts[a].ratio),
                rank(verdicts[b].class, verdicts[b].ratio),
            );
            ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
        })
        .unwrap_or(0);
    let v = &verdicts[worst];
    let r = &refs[worst];
    let alt = &r.alts[v.alt.min(r.alts.len() - 1)];
    Row {
        program: probed.program.spec.name.clone(),
        stage: probed.stage,
        shader: probed.file.clone(),
        case: case.name.to_string(),
        what: case.what.to_string(),
        class: v.class,
        reason: v.reason.clone(),
        rules: open::names(r.ctx.open)
            .iter()
            .map(|s| s.to_string())
            .collect(),
        outputs: probed.shown(),
        gpu: outputs[worst].clone(),
        reference: alt.iter().map(|b| b.v).collect(),
        bound: alt.iter().map(|b| b.e).collect(),
        ratio: v.ratio,
        points: case.points.len(),
        worst_point: worst,
    }
}
