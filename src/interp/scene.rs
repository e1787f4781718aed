//! The evaluation as a frame's oracle: the vertex stage per vertex, and
//! the fragment stage per pixel on what the reference's rasterizer
//! interpolates ([`Reference::of_program`](crate::reference::Reference::of_program)).

use std::sync::Mutex;

use naga::{Binding, Interpolation, Module, ShaderStage, TypeInner};

use super::{Outcome, Stage, VertexCase};
use crate::reference::num::Bounded;
use crate::reference::{FragmentIn, FragmentShader, ProgramVertex, Shaded};

/// The vertex stage evaluated at every vertex (`inputs[i]`: vertex `i`'s
/// attributes by location). `Err`: why the frame cannot be evaluated (a
/// vertex whose position is unknown: an open rule, or a construct the
/// evaluation does not know).
pub fn vertices(
    stage: &Stage,
    inputs: &[Vec<(u32, Vec<f32>)>],
) -> Result<Vec<ProgramVertex>, String> {
    inputs
        .iter()
        .enumerate()
        .map(|(i, attributes)| {
            let case = VertexCase {
                inputs: attributes,
                vertex_index: i as u32,
            };
            match stage.vertex(&case) {
                Outcome::Values {
                    outputs,
                    position: Some(p),
                    ambiguous,
                    ..
                } if p.len() == 4 => Ok(ProgramVertex {
                    clip: [p[0], p[1], p[2], p[3]],
                    outputs: outputs.into_iter().map(|o| (o.location, o.value)).collect(),
                    unstable: ambiguous.is_some(),
                }),
                Outcome::Values { .. } => Err("the vertex stage writes no position".into()),
                Outcome::Discarded => Err("the vertex stage discards".into()),
                Outcome::Unstable(why) => Err(format!("vertex {i} is unstable: {why}")),
                Outcome::Unsupported(why) => Err(format!("cannot evaluate {why}")),
            }
        })
        .collect()
}

/// The locations a fragment stage reads flat: declared so, or integers
/// (never interpolated).
pub fn flat_locations(module: &Module) -> Vec<u32> {
    let Some(entry) = module
        .entry_points
        .iter()
        .find(|e| e.stage == ShaderStage::Fragment)
    else {
        return Vec::new();
    };
    let mut flat = Vec::new();
    let mut visit = |ty: naga::Handle<naga::Type>, b: Option<&Binding>| {
        if let Some(Binding::Location {
            location,
            interpolation,
            ..
        }) = b
        {
            let integer = match module.types[ty].inner {
                TypeInner::Scalar(s) | TypeInner::Vector { scalar: s, .. } => {
                    s.kind != naga::ScalarKind::Float
                }
                _ => false,
            };
            if integer || *interpolation == Some(Interpolation::Flat) {
                flat.push(*location);
            }
        }
    };
    for a in &entry.function.arguments {
        match &module.types[a.ty].inner {
            TypeInner::Struct { members, .. } if a.binding.is_none() => {
                for m in members {
                    visit(m.ty, m.binding.as_ref());
                }
            }
            _ => visit(a.ty, a.binding.as_ref()),
        }
    }
    flat
}

/// A fragment stage as a frame's [`FragmentShader`]. A pixel it cannot
/// evaluate is unstable, and the first such reason is kept
/// ([`SceneFragment::unsupported`]): the frame is then not checked.
pub struct SceneFragment {
    stage: Stage<'static>,
    /// Whether the stage takes derivatives (each pixel then evaluates its
    /// 2x2 quad).
    derivatives: bool,
    unsupported: Mutex<Option<String>>,
}

impl SceneFragment {
    pub fn new(stage: Stage<'static>) -> Self {
        let derivatives = stage.takes_derivatives();
        SceneFragment {
            stage,
            derivatives,
            unsupported: Mutex::new(None),
        }
    }

    /// What the evaluation could not do at some pixel, if anything.
    pub fn unsupported(&self) -> Option<String> {
        self.unsupported
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    fn refuse(&self, why: String) -> Shaded {
        self.unsupported
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get_or_insert(why);
        Shaded::Unstable
    }
}

impl FragmentShader for SceneFragment {
    fn shade(&self, f: &FragmentIn) -> Shaded {
        self.shaded(self.stage.frame_fragment(f))
    }

    fn needs_quad(&self) -> bool {
        self.derivatives
    }

    fn shade_quad(&self, quad: &[FragmentIn; 4], lane: usize) -> Shaded {
        self.shaded(self.stage.quad_fragment(quad, lane))
    }
}

impl SceneFragment {
    fn shaded(&self, outcome: Outcome) -> Shaded {
        match outcome {
            Outcome::Values {
                outputs, ambiguous, ..
            } => {
                let Some(out) = outputs.iter().find(|o| o.location == 0) else {
                    return self.refuse("a fragment stage with no output at location 0".into());
                };
                let [r, g, b, a]: [Bounded; 4] = match out.value.as_slice().try_into() {
                    Ok(v) => v,
                    Err(_) => {
                        return self.refuse(format!(
                            "an output of {} components at location 0 (the frame's target \
                             has 4, and the rest are undefined)",
                            out.value.len()
                        ))
                    }
                };
                Shaded::Colour {
                    value: [r, g, b, a],
                    unsure: ambiguous.is_some(),
                }
            }
            Outcome::Discarded => Shaded::Discarded,
            Outcome::Unstable(_) => Shaded::Unstable,
            Outcome::Unsupported(why) => self.refuse(format!("cannot evaluate {why}")),
        }
    }
}
