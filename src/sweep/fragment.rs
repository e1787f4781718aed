//! A fragment stage swept: each case a point at its own pixel on the
//! device's probe and, fed by a generated vertex stage, on OpenGL; each
//! judged against the evaluation of the port's IR.

use rayon::prelude::*;

use super::batch::{self, Batch};
use super::generate::Rng;
use super::gl_side::{self, GlSide};
use super::judge::Tally;
use super::{gl, mix, unchecked, verdict, Options, StageResult, BATCH};
use crate::gl::Worker;
use crate::gpu::Gpu;
use crate::interp::{self, FragmentCase, Profile};
use crate::jobs::ShaderOutcome;
use crate::reflect::ShaderReflection;
use crate::translate::Translation;

pub(super) fn sweep(
    gpu: &Gpu,
    worker: Option<&mut Worker>,
    o: &ShaderOutcome,
    (reflection, t): (&ShaderReflection, &Translation),
    opts: &Options,
    profile: &Profile,
) -> StageResult {
    let inputs = &reflection.inputs;
    let mut gl = gl_side::open(worker, o, reflection, opts, |original| {
        Ok(vec![gl::vertex_text(original, inputs)?])
    });
    let mut rng = Rng::new(mix(opts.seed, &o.job.file_name()));
    let key = format!("sweep|{}|{:x}", o.job.path.display(), mix(0, &t.wgsl));
    let mut tally = Tally::default();
    // A depth-only pass is judged by the depth it leaves.
    let depth_only = crate::probe::depth_only(&t.module);
    let mut done = 0;
    while done < opts.cases {
        let n = BATCH.min(opts.cases - done);
        let b = batch::batch(&mut rng, reflection, &t.module, opts, n);
        let bytes = b.bytes();
        let evaluation =
            match interp::Stage::new(&t.module, naga::ShaderStage::Fragment, &bytes, *profile) {
                Ok(s) => s,
                Err(e) => return unchecked(o, e.to_string()),
            };
        let device = match crate::probe::probe_fragments(
            gpu,
            &t.module,
            inputs,
            &b.uniforms,
            &b.cases,
            Some(&key),
        ) {
            Ok(d) => d,
            Err(e) => return unchecked(o, format!("the device's probe: {e}")),
        };
        let on_gl = gl
            .as_mut()
            .ok()
            .and_then(|g| on_gl(g, reflection, &b, depth_only));
        // The evaluation is most of a sweep's time: its cases on every core.
        let outcomes: Vec<interp::Outcome> = b
            .cases
            .par_iter()
            .enumerate()
            .map(|(i, case)| {
                let pixel = crate::probe::fragment_pixel(i, n);
                let located = batch::located(inputs, case);
                let outcome = evaluation.fragment(&FragmentCase {
                    inputs: &located,
                    frag_coord: [pixel.0 as f32 + 0.5, pixel.1 as f32 + 0.5, 0.5, 1.0],
                });
                if depth_only {
                    depth_as_output(outcome, 0.5)
                } else {
                    outcome
                }
            })
            .collect();
        for (i, (case, outcome)) in b.cases.iter().zip(outcomes).enumerate() {
            let pixel = crate::probe::fragment_pixel(i, n);
            if let interp::Outcome::Unsupported(why) = &outcome {
                return unchecked(o, format!("cannot evaluate {why}"));
            }
            tally.add(done + i, &outcome, device[i], 4, inputs, case);
            if let (Ok(g), Some(frame)) = (gl.as_mut(), &on_gl) {
                // Channels the original does not write keep the clear.
                let value = gl::read(frame, pixel);
                let written = if depth_only {
                    1
                } else {
                    frame.written as usize
                };
                g.tally
                    .add(done + i, &outcome, value, written, inputs, case);
                g.tally.other_side(done + i, device[i]);
                tally.other_side(done + i, value);
            }
        }
        done += n;
    }
    let (gl_tally, gl_reason) = gl_side::outcome(gl);
    verdict(o, opts.cases, tally, gl_tally, gl_reason)
}

/// A depth-only stage's outcome as the one component its probe reads:
/// the depth it writes, or else the point's (`z`), as the device stores
/// it, clamped to the depth range [0, 1]; one within its bound of an end
/// of the range is ambiguous (the device's is clamped, or not).
fn depth_as_output(o: interp::Outcome, z: f64) -> interp::Outcome {
    match o {
        interp::Outcome::Values {
            depth,
            mut ambiguous,
            position,
            ..
        } => {
            let d = depth.unwrap_or(interp::Bounded::new(z, 0.0));
            let near_end = d.v.abs() <= d.e || (d.v - 1.0).abs() <= d.e;
            if d.e > 0.0 && near_end && ambiguous.is_none() {
                ambiguous = Some(format!(
                    "a depth of {} within its bound {:e} of an end of the depth range",
                    d.v, d.e
                ));
            }
            interp::Outcome::Values {
                outputs: vec![interp::Output {
                    location: 0,
                    value: vec![interp::Bounded::new(d.v.clamp(0.0, 1.0), d.e)],
                }],
                position,
                depth: None,
                ambiguous,
            }
        }
        other => other,
    }
}

/// The batch drawn on GL, one point a case at its pixel.
fn on_gl(
    g: &mut GlSide,
    reflection: &ShaderReflection,
    b: &Batch,
    read_depth: bool,
) -> Option<crate::gl::GlFrame> {
    let values = match &b.values {
        Ok(v) => v.clone(),
        Err(why) => {
            g.fail(why);
            return None;
        }
    };
    let n = b.cases.len();
    let (w, h) = crate::probe::grid_of(n);
    let pixels: Vec<f32> = (0..n)
        .flat_map(|i| {
            let (x, y) = crate::probe::fragment_pixel(i, n);
            [
                (x as f32 + 0.5) / w as f32 * 2.0 - 1.0,
                1.0 - (y as f32 + 0.5) / h as f32 * 2.0,
            ]
        })
        .collect();
    let d = gl::fragment_draw(
        &g.original,
        g.generated[0].clone(),
        &reflection.inputs,
        &b.cases,
        &pixels,
        values,
        &g.samplers,
        (w, h),
    );
    g.draw(&crate::gl::GlDraw { read_depth, ..d })
}
