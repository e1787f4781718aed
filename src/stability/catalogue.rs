//! The hard-case catalogue, generated from a program's lighting model: the
//! rows of docs/precision.md's table that the model can meet, each as a few
//! exact points in camera space, for the stage that lights (fragment for
//! Phong, vertex for Gouraud) and, for the vertex stage of every program,
//! the model-matrix cases.

use glam::{DMat4, DVec3};

use crate::model::{LightKind, LightingModel, Shading, SpecularForm, SpecularGate, Term};
use crate::Stage;

/// One probed point: camera-space vectors as the lighting stage sees them
/// before it normalises them (`e` towards the eye, `l` towards the light).
/// A vertex stage gets them as attributes: position `-e` (through the
/// inverse model matrix), normal `n` in model space, the light `l` away.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub n: [f32; 3],
    pub e: [f32; 3],
    pub l: [f32; 3],
}

/// The values a case changes from the catalogue's base scene.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Setup {
    pub shininess: Option<f64>,
    /// The model matrix (vertex cases); identity otherwise.
    pub model: Option<DMat4>,
}

/// A case of the catalogue.
#[derive(Debug, Clone, PartialEq)]
pub struct HardCase {
    /// Stable name, e.g. `half-vector-opposite`.
    pub name: &'static str,
    /// What it feeds, in words.
    pub what: &'static str,
    pub stage: Stage,
    pub setup: Setup,
    pub points: Vec<Point>,
}

/// One f32 unit of least precision at 1.0 (below 1: half of it).
const ULP1: f32 = f32::EPSILON;

fn unit(v: [f64; 3]) -> [f32; 3] {
    let v = DVec3::from(v).normalize();
    [v.x as f32, v.y as f32, v.z as f32]
}

fn scale(v: [f32; 3], k: f32) -> [f32; 3] {
    v.map(|c| c * k)
}

/// The base scene's spot: at the camera's side, axis `-z` (away from the
/// light), so `l` near `+z` is inside the cone.
pub const SPOT_AXIS: [f64; 3] = [0.0, 0.0, -1.0];
/// The base spot's cutoff, radians.
pub const SPOT_CUTOFF: f64 = 0.3;

/// An ordinary lit point inside the spot's cone, `n.h` below 1.
fn ordinary() -> Point {
    Point {
        n: [0.0, 0.0, 1.0],
        e: [0.0, 0.0, 1.0],
        l: unit([0.2, 0.1, 1.0]),
    }
}

/// The catalogue of a lighting model for one of its stages.
pub fn catalogue(model: &LightingModel, stage: Stage) -> Vec<HardCase> {
    let lighting = match model.shading {
        Shading::Phong => Stage::Fragment,
        Shading::Gouraud | Shading::Flat => Stage::Vertex,
    };
    let mut out = Vec::new();
    if stage == lighting {
        out.extend(lighting_cases(model, stage));
    }
    if stage == Stage::Vertex {
        out.extend(model_matrix_cases(stage, lighting == Stage::Vertex));
    }
    out
}

fn case(name: &'static str, what: &'static str, stage: Stage, points: Vec<Point>) -> HardCase {
    HardCase {
        name,
        what,
        stage,
        setup: Setup::default(),
        points,
    }
}

fn lighting_cases(model: &LightingModel, stage: Stage) -> Vec<HardCase> {
    let specular = model.terms.contains(&Term::Specular);
    let spot = model.light == LightKind::Spot;
    let local = model.light != LightKind::Directional;
    let o = ordinary();
    let z = [0.0, 0.0, 1.0];
    let mut out = vec![case(
        "ordinary",
        "an ordinary lit point (the control)",
        stage,
        vec![o],
    )];
    // (Phong's reflection vector needs no normalize of `l + e`.)
    if specular && model.specular == SpecularForm::BlinnPhong {
        let l = o.l;
        out.push(case(
            "half-vector-opposite",
            "l = -e: the half vector normalize(l + e) of a zero vector",
            stage,
            vec![
                Point {
                    e: scale(l, -1.0),
                    ..o
                },
                Point {
                    e: scale(l, -2.0),
                    ..o
                },
                Point {
                    e: scale(l, -0.5),
                    ..o
                },
            ],
        ));
    }
    if specular && model.fixed_shininess.is_none() {
        // n.h = 0.95 and 0.83: pow of an ordinary base.
        let points = vec![
            Point {
                l: unit([0.6, 0.0, 0.8]),
                e: z,
                n: z,
            },
            Point {
                l: unit([0.8, 0.0, 0.6]),
                e: z,
                n: z,
            },
        ];
        for (name, s) in [
            ("shininess-0", 0.0),
            ("shininess-1e-3", 1e-3),
            ("shininess-1000", 1000.0),
            ("shininess-1e6", 1e6),
        ] {
            out.push(HardCase {
                setup: Setup {
                    shininess: Some(s),
                    model: None,
                },
                ..case(
                    name,
                    "pow(n.h, s) at an extreme shininess",
                    stage,
                    points.clone(),
                )
            });
        }
        // l + e along x, so n.h = 0 exactly while n.l = 0.8 > 0.
        out.push(HardCase {
            setup: Setup {
                shininess: Some(0.0),
                model: None,
            },
            ..case(
                "pow-zero",
                "pow(0, 0): n.h = 0 with shininess 0",
                stage,
                vec![Point {
                    n: z,
                    l: [0.6, 0.0, 0.8],
                    e: [0.6, 0.0, -0.8],
                }],
            )
        });
    }
    if specular && model.specular_gate == SpecularGate::Diffuse {
        // n.l a few ULP either side of 0 where `if (n.l > 0)` gates a full
        // highlight (n.h = 1).
        let points = [-4.0f32, -1.0, 0.0, 1.0, 4.0]
            .iter()
            .map(|k| Point {
                n: z,
                l: [1.0, 0.0, k * ULP1],
                e: [-1.0, 0.0, 1.0],
            })
            .collect();
        out.push(case(
            "grazing-n.l",
            "n.l a few ULP either side of 0 at the specular branch",
            stage,
            points,
        ));
    }
    if spot {
        let axis = scale(unit(SPOT_AXIS), -1.0);
        let nudged = [axis[0] + ULP1, axis[1], axis[2]];
        out.push(case(
            "spot-cone-centre",
            "the light vector on the spot's axis: acos(dot) of a value a few ULP from 1",
            stage,
            [1.0f32, 3.0, 1e-3, 7.1]
                .iter()
                .map(|k| Point {
                    l: scale(axis, *k),
                    ..o
                })
                .chain([Point { l: nudged, ..o }])
                .collect(),
        ));
        let at = |a: f64| unit([a.sin(), 0.0, a.cos()]);
        out.push(case(
            "spot-cone-boundary",
            "the light vector at the cone's border: acos(dot) = cutoff",
            stage,
            [SPOT_CUTOFF, SPOT_CUTOFF - 1e-5, SPOT_CUTOFF + 1e-5]
                .iter()
                .map(|a| Point { l: at(*a), ..o })
                .collect(),
        ));
    }
    out.push(case(
        "zero-normal",
        "a zero normal (a degenerate mesh, opposite normals interpolated)",
        stage,
        vec![Point { n: [0.0; 3], ..o }],
    ));
    // Not a denormal one: the device may flush a denormal input to 0 before
    // the shader runs (Vulkan), which is the zero-normal case.
    out.push(case(
        "short-normal",
        "a normal of length 1e-10 and 1e-20 (its dot product underflows f32)",
        stage,
        [1e-10f32, 1e-20]
            .iter()
            .map(|k| Point {
                n: scale(z, *k),
                ..o
            })
            .collect(),
    ));
    if local {
        out.push(case(
            "light-at-surface",
            "a point light at the surface point: l = 0 and |l| = 1e-30",
            stage,
            vec![
                Point { l: [0.0; 3], ..o },
                Point {
                    l: scale(o.l, 1e-30),
                    ..o
                },
            ],
        ));
        out.push(case(
            "far-light",
            "a light 1e20 away: dot(l, l) overflows f32",
            stage,
            vec![Point {
                l: scale(o.l, 1e20),
                ..o
            }],
        ));
    }
    out
}

/// Cases of the model matrix, for a vertex stage: the host computes the
/// normal matrix in f64 (as the notes' application does); the shader
/// normalises `normal * n`.
fn model_matrix_cases(stage: Stage, lights: bool) -> Vec<HardCase> {
    let o = ordinary();
    let diagonal = Point {
        n: unit([1.0, 1.0, 1.0]),
        ..o
    };
    let mut out = Vec::new();
    if !lights {
        // A Phong vertex stage: its own control and degenerate normals.
        out.push(case(
            "ordinary",
            "an ordinary vertex (the control)",
            stage,
            vec![diagonal],
        ));
        out.push(case(
            "zero-normal",
            "a zero normal attribute (a degenerate mesh)",
            stage,
            vec![Point { n: [0.0; 3], ..o }],
        ));
    }
    for (name, what, s) in [
        (
            "near-singular-model-scale",
            "model scale (1, 1, 1e-20): the normal matrix holds 1e20",
            [1.0, 1.0, 1e-20],
        ),
        (
            "non-uniform-model-scale",
            "model scale (1e4, 1, 1e-4): condition number 1e8",
            [1e4, 1.0, 1e-4],
        ),
    ] {
        out.push(HardCase {
            setup: Setup {
                shininess: None,
                model: Some(DMat4::from_scale(DVec3::from(s))),
            },
            ..case(name, what, stage, vec![diagonal])
        });
    }
    out
}
