//! One probed point's reference: the frame's equations on a point's exact
//! stage inputs.

use super::lit_all;
use super::num::{Bounded, Num, Profile};
use super::shade::{self, Ctx, Frame, Uniforms};
use crate::scene::effects::Effects;

/// The reference of one probed point: every way the device may compute
/// it (the sides of its unsure branches, the first the most likely) and
/// what the evaluation met (hard cases, open rules).
#[derive(Debug, Clone)]
pub struct PointRef {
    /// Per alternative, the stage's output components with their bounds.
    pub alts: Vec<Vec<Bounded>>,
    pub ctx: Ctx,
}

/// What a point's stage takes: a fragment stage's raw (interpolated)
/// camera-space vectors, or a vertex stage's attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointInputs {
    Vectors {
        normal: [f32; 3],
        eye: [f32; 3],
        light: [f32; 3],
    },
    Attributes {
        position: [f32; 3],
        normal: [f32; 3],
    },
}

/// What a point's stage outputs: the lit colour, or (a Phong vertex
/// stage) the camera-space normal, eye and light vectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointOutput {
    Colour,
    Vectors,
}

/// Evaluates one point as a probe runs it: the same equations the frame
/// reference evaluates, on exact stage inputs.
pub fn evaluate_point(
    u: &Uniforms,
    fx: &Effects,
    profile: &Profile,
    inputs: PointInputs,
    output: PointOutput,
) -> PointRef {
    let input = |v: [f32; 3]| v.map(Bounded::input);
    let mut ctx = Ctx::default();
    let raw = match inputs {
        PointInputs::Vectors { normal, eye, light } => [input(normal), input(eye), input(light)],
        PointInputs::Attributes { position, normal } => {
            shade::vertex_vectors::<Bounded>(u, fx, position, normal, &mut ctx)
        }
    };
    if output == PointOutput::Vectors {
        return PointRef {
            alts: vec![raw.iter().flatten().copied().collect()],
            ctx,
        };
    }
    let g = &fx.guards;
    let n = match inputs {
        // The vertex stage has normalised its normal already.
        PointInputs::Attributes { .. } => raw[0],
        PointInputs::Vectors { .. } => shade::unit(raw[0], g, &mut ctx),
    };
    shade::flag_vectors(raw[1], raw[2], fx, &mut ctx);
    let unit = [
        n,
        shade::unit(raw[1], g, &mut ctx),
        shade::unit(raw[2], g, &mut ctx),
    ];
    let frame = Frame::<Bounded>::new(u, fx);
    let mut alts = Vec::new();
    let lit = lit_all(shade::shader(fx), fx, &frame, unit, profile, |c, _| {
        alts.push(c.to_vec())
    });
    ctx.hard |= lit.hard;
    ctx.open |= lit.open;
    ctx.unsure |= lit.unsure;
    PointRef { alts, ctx }
}
