//! A vertex stage swept: each case a point in its own 1x1 viewport on the
//! device's vertex probe and on OpenGL (the original fed its attributes by
//! name, a generated fragment stage per output); whether each point was
//! drawn, and each output read back there, judged against the evaluation.

use rayon::prelude::*;

use super::batch::{self, Batch};
use super::generate::Rng;
use super::gl_side::{self, GlSide};
use super::judge::{self, Tally};
use super::{gl, mix, unchecked, verdict, Options, StageResult, BATCH};
use crate::gl::Worker;
use crate::gpu::Gpu;
use crate::interp::{self, Profile};
use crate::jobs::ShaderOutcome;
use crate::port::PortedVar;
use crate::reflect::ShaderReflection;
use crate::translate::Translation;
use crate::types::{GlslType, Scalar};

fn float(v: &PortedVar) -> bool {
    matches!(
        v.ty,
        GlslType::Scalar {
            scalar: Scalar::Float
        } | GlslType::Vector {
            scalar: Scalar::Float,
            ..
        } | GlslType::Matrix {
            scalar: Scalar::Float,
            ..
        }
    )
}

pub(super) fn sweep(
    gpu: &Gpu,
    worker: Option<&mut Worker>,
    o: &ShaderOutcome,
    (reflection, t): (&ShaderReflection, &Translation),
    opts: &Options,
    profile: &Profile,
) -> StageResult {
    let (inputs, outputs) = (&reflection.inputs, &reflection.outputs);
    let locations: Vec<(u32, usize, f64)> = outputs
        .iter()
        .map(|v| {
            let read = judge::readback(&v.qualifiers, !float(v));
            (v.location, v.ty.components(), read)
        })
        .collect();
    let mut gl = gl_side::open(worker, o, reflection, opts, |original| {
        if let Some(v) = inputs
            .iter()
            .find(|v| !float(v) || v.name.starts_with("gl_"))
        {
            return Err(format!(
                "the attribute `{}` of type `{}`: the GL probe feeds float attributes by name only",
                v.name, v.ty
            ));
        }
        (0..outputs.len())
            .map(|k| gl::fragment_text(original, outputs, k))
            .collect()
    });
    let mut rng = Rng::new(mix(opts.seed, &o.job.file_name()));
    let key = format!("sweep|{}|{:x}", o.job.path.display(), mix(0, &t.wgsl));
    let mut tally = Tally::default();
    let mut done = 0;
    while done < opts.cases {
        let n = BATCH.min(opts.cases - done);
        let b = batch::batch(&mut rng, reflection, &t.module, opts, n);
        let bytes = b.bytes();
        let evaluation =
            match interp::Stage::new(&t.module, naga::ShaderStage::Vertex, &bytes, *profile) {
                Ok(s) => s,
                Err(e) => return unchecked(o, e.to_string()),
            };
        let device = match crate::probe::probe_vertex(
            gpu,
            &t.module,
            inputs,
            outputs,
            &b.uniforms,
            &b.cases,
            Some(&key),
        ) {
            Ok(d) => d,
            Err(e) => return unchecked(o, format!("the device's probe: {e}")),
        };
        let on_gl = gl.as_mut().ok().and_then(|g| on_gl(g, inputs, &b));
        // The evaluation is most of a sweep's time: its cases on every core.
        let outcomes: Vec<interp::Outcome> = b
            .cases
            .par_iter()
            .enumerate()
            .map(|(i, case)| {
                let located = batch::located(inputs, case);
                evaluation.vertex(&interp::VertexCase {
                    inputs: &located,
                    vertex_index: i as u32,
                })
            })
            .collect();
        for (i, (case, outcome)) in b.cases.iter().zip(outcomes).enumerate() {
            if let interp::Outcome::Unsupported(why) = &outcome {
                return unchecked(o, format!("cannot evaluate {why}"));
            }
            let at: Vec<Option<[f32; 4]>> = device.iter().map(|d| d[i]).collect();
            tally.add_vertex(done + i, &outcome, &at, &locations, inputs, case);
            if let (Ok(g), Some(frames)) = (gl.as_mut(), &on_gl) {
                let pixel = crate::probe::fragment_pixel(i, n);
                let at: Vec<Option<[f32; 4]>> = frames.iter().map(|f| gl::read(f, pixel)).collect();
                g.tally
                    .add_vertex(done + i, &outcome, &at, &locations, inputs, case);
            }
        }
        done += n;
    }
    let (gl_tally, gl_reason) = gl_side::outcome(gl);
    verdict(o, opts.cases, tally, gl_tally, gl_reason)
}

/// The batch on GL: a frame per output, each case in its own viewport.
fn on_gl(g: &mut GlSide, inputs: &[PortedVar], b: &Batch) -> Option<Vec<crate::gl::GlFrame>> {
    let values = match &b.values {
        Ok(v) => v,
        Err(why) => {
            g.fail(why);
            return None;
        }
    };
    let n = b.cases.len();
    let grid = crate::probe::grid_of(n);
    let viewports: Vec<(u32, u32)> = (0..n).map(|i| crate::probe::fragment_pixel(i, n)).collect();
    let mut frames = Vec::new();
    for k in 0..g.generated.len() {
        let d = gl::vertex_draw(
            &g.original,
            g.generated[k].clone(),
            inputs,
            &b.cases,
            values.clone(),
            &g.samplers,
            grid,
            viewports.clone(),
        );
        frames.push(g.draw(&d)?);
    }
    Some(frames)
}
