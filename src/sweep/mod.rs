//! `check --probe`: any shader checked without a scene or a lighting
//! model. Each translated fragment stage runs on the device's probe path
//! (one point per generated case, its inputs exact), and each output is
//! judged against [`crate::interp`]'s evaluation of the same IR: its f64
//! value, within the bound an f32 device may be off by.
//!
//! The original GLSL runs on OpenGL on the same cases ([`gl`]), judged
//! against the same evaluation. The evaluation reads the port, so:
//! - the device away from it: naga's back end or the Vulkan driver is off;
//! - OpenGL away from it: the port changed the meaning (or packed a
//!   uniform elsewhere than GL reads it), or GL's driver is off.

mod generate;
mod gl;
mod judge;

use std::path::PathBuf;

use serde::Serialize;

use crate::gl::Worker;
use crate::gpu::{Gpu, UniformBuffer};
use crate::interp::{self, FragmentCase, Profile};
use crate::jobs::{self, ShaderOutcome};
use crate::port::PortOptions;
use crate::Stage;
pub use generate::Rng;
pub use judge::{Input, Sample, Tally};

/// Cases per stage unless asked otherwise.
pub const DEFAULT_CASES: usize = 256;

/// Cases drawn with one set of uniform values (one probe draw).
pub const BATCH: usize = 32;

#[derive(Debug, Clone)]
pub struct Options {
    pub cases: usize,
    pub seed: u64,
    pub port: PortOptions,
    /// A deliberate layout fault, for the tests that prove a sweep catches
    /// one: moves the packed bytes of a member (`Block.member`).
    #[doc(hidden)]
    pub misplace: Option<(String, i64)>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Pass,
    Fail,
    Unchecked,
}

/// One shader's stage, swept.
#[derive(Debug, Clone, Serialize)]
pub struct StageResult {
    pub file: String,
    pub stage: Stage,
    pub verdict: Verdict,
    /// Why it was not checked, or what a failure means.
    pub reason: Option<String>,
    pub cases: usize,
    /// The device (wgpu) against the evaluation.
    #[serde(flatten)]
    pub tally: Tally,
    /// OpenGL against the evaluation; `None` where GL did not run.
    pub gl: Option<Tally>,
    /// Why OpenGL did not judge this stage.
    pub gl_reason: Option<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct SweepReport {
    pub seed: u64,
    /// Why OpenGL judged nothing in this run (no driver), if so.
    pub gl_unavailable: Option<String>,
    pub cases_per_stage: usize,
    pub adapter: String,
    pub shaders: Vec<StageResult>,
}

impl SweepReport {
    /// No stage failed.
    pub fn ok(&self) -> bool {
        self.shaders.iter().all(|s| s.verdict != Verdict::Fail)
    }
}

/// A seed from the clock, for a run that names none.
pub fn fresh_seed() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(1)
}

/// Sweeps every shader of `paths` (files and folders, paired as
/// `translate` pairs them).
/// `worker` runs the originals on OpenGL (`Err`: why it cannot, and the
/// device alone judges).
pub fn run(
    gpu: &Gpu,
    worker: Result<&mut Worker, String>,
    paths: &[PathBuf],
    opts: &Options,
) -> Result<SweepReport, crate::diag::Diagnostic> {
    let jobs = jobs::collect(paths)?;
    let outcomes = jobs::translate_jobs(&jobs, opts.port.clone());
    let profile = Profile::for_adapter(&gpu.adapter.name);
    let (mut worker, gl_unavailable) = match worker {
        Ok(w) => (Some(w), None),
        Err(why) => (None, Some(why)),
    };
    let shaders = outcomes
        .iter()
        .map(|o| stage(gpu, worker.as_deref_mut(), o, opts, &profile))
        .collect();
    Ok(SweepReport {
        seed: opts.seed,
        gl_unavailable,
        cases_per_stage: opts.cases,
        adapter: gpu.adapter.name.clone(),
        shaders,
    })
}

/// FNV-1a: a shader's own seed from the run's and its file name, so that a
/// shader's cases do not depend on what else the run holds.
fn mix(seed: u64, name: &str) -> u64 {
    name.bytes().fold(seed ^ 0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    })
}

fn result(
    o: &ShaderOutcome,
    verdict: Verdict,
    reason: Option<String>,
    cases: usize,
    tally: Tally,
) -> StageResult {
    StageResult {
        file: o.job.path.display().to_string(),
        stage: o.job.stage,
        verdict,
        reason,
        cases,
        tally,
        gl: None,
        gl_reason: None,
    }
}

fn unchecked(o: &ShaderOutcome, why: String) -> StageResult {
    result(o, Verdict::Unchecked, Some(why), 0, Tally::default())
}

/// The OpenGL side of a stage: the original's text, its generated vertex
/// stage and its samplers, or why GL cannot judge it.
struct GlStage<'w> {
    worker: &'w mut Worker,
    fragment: String,
    vertex: String,
    samplers: Vec<String>,
    tally: Tally,
    failed: Option<String>,
}

fn gl_stage<'w>(
    worker: Option<&'w mut Worker>,
    o: &ShaderOutcome,
    reflection: &crate::reflect::ShaderReflection,
    opts: &Options,
) -> Result<GlStage<'w>, String> {
    let worker = worker.ok_or("OpenGL is not available")?;
    if let Some(b) = reflection.blocks.iter().find(|b| {
        crate::port::fixed::STATE
            .iter()
            .any(|s| s.block == b.id.name)
    }) {
        return Err(format!(
            "reads OpenGL's fixed-function state (`{}`): the probe does not set it on GL yet",
            b.id.name
        ));
    }
    let composed = crate::gl::compose(&o.job.path, &opts.port.preprocess)
        .map_err(|(f, line, e)| format!("{}:{line}: {e}", f.display()))?;
    let vertex = gl::vertex_text(&composed.text, &reflection.inputs)?;
    Ok(GlStage {
        worker,
        fragment: composed.text,
        vertex,
        samplers: reflection
            .textures
            .iter()
            .map(|t| t.ported.name.clone())
            .collect(),
        tally: Tally::default(),
        failed: None,
    })
}

fn stage(
    gpu: &Gpu,
    worker: Option<&mut Worker>,
    o: &ShaderOutcome,
    opts: &Options,
    profile: &Profile,
) -> StageResult {
    let (Some(p), Some(t)) = (&o.ported, &o.translation) else {
        let first = o
            .diagnostics
            .iter()
            .find(|d| d.is_error())
            .map_or("no diagnostic".to_string(), |d| d.message.clone());
        return unchecked(o, format!("did not translate: {first}"));
    };
    if o.job.stage == Stage::Vertex {
        return vertex_stage(gpu, worker, o, (p, t), opts, profile);
    }
    let reflection = crate::reflect::reflect_translated(p, t);
    let inputs = &reflection.inputs;
    let mut gl = gl_stage(worker, o, &reflection, opts);
    let mut rng = Rng::new(mix(opts.seed, &o.job.file_name()));
    let key = format!("sweep|{}|{:x}", o.job.path.display(), mix(0, &t.wgsl));
    let mut tally = Tally::default();
    let mut done = 0;
    while done < opts.cases {
        let n = BATCH.min(opts.cases - done);
        let (mut uniforms, values) = match uniforms(&mut rng, &reflection) {
            Ok(u) => u,
            Err(why) => {
                // The device and the evaluation still read the same bytes;
                // OpenGL, fed by name, cannot judge.
                if let Ok(g) = gl.as_mut() {
                    g.failed.get_or_insert(why);
                }
                (ir_uniforms(&mut rng, &t.module), Default::default())
            }
        };
        if let Some((member, by)) = &opts.misplace {
            crate::render::misplace_member(reflection.blocks.iter(), &mut uniforms, member, *by);
        }
        let cases: Vec<Vec<Vec<f32>>> = (0..n).map(|_| generate::case(&mut rng, inputs)).collect();
        let bytes: Vec<(u32, &[u8])> = uniforms
            .iter()
            .map(|u| (u.binding, u.bytes.as_slice()))
            .collect();
        let evaluation =
            match interp::Stage::new(&t.module, naga::ShaderStage::Fragment, &bytes, *profile) {
                Ok(s) => s,
                Err(e) => return unchecked(o, e.to_string()),
            };
        let device = match crate::probe::probe_fragments(
            gpu,
            &t.module,
            inputs,
            &uniforms,
            &cases,
            Some(&key),
        ) {
            Ok(d) => d,
            Err(e) => return unchecked(o, format!("the device's probe: {e}")),
        };
        let on_gl = gl
            .as_mut()
            .ok()
            .and_then(|g| gl_batch(g, inputs, &cases, values));
        for (i, case) in cases.iter().enumerate() {
            let pixel = crate::probe::fragment_pixel(i, n);
            let located: Vec<(u32, Vec<f32>)> = inputs
                .iter()
                .zip(case)
                .map(|(v, c)| (v.location, c.clone()))
                .collect();
            let outcome = evaluation.fragment(&FragmentCase {
                inputs: &located,
                frag_coord: [pixel.0 as f32 + 0.5, pixel.1 as f32 + 0.5, 0.5, 1.0],
            });
            if let interp::Outcome::Unsupported(why) = &outcome {
                return unchecked(o, format!("cannot evaluate {why}"));
            }
            tally.add(done + i, &outcome, device[i], 4, inputs, case);
            if let (Ok(g), Some(frame)) = (gl.as_mut(), &on_gl) {
                // Channels the original does not write keep the clear.
                let value = gl::read(frame, pixel);
                g.tally.add(
                    done + i,
                    &outcome,
                    value,
                    frame.written as usize,
                    inputs,
                    case,
                );
            }
        }
        done += n;
    }
    let (gl_tally, gl_reason) = match gl {
        Ok(g) if g.failed.is_none() => (Some(g.tally), None),
        Ok(g) => (None, g.failed),
        Err(why) => (None, Some(why)),
    };
    verdict(o, opts.cases, tally, gl_tally, gl_reason)
}

/// A vertex stage: each case a point in its own 1x1 viewport on the
/// device; each output it reads back judged against the evaluation, and
/// whether the point was drawn at all against the evaluation's position.
fn vertex_stage(
    gpu: &Gpu,
    worker: Option<&mut Worker>,
    o: &ShaderOutcome,
    (p, t): (&crate::port::Ported, &crate::translate::Translation),
    opts: &Options,
    profile: &Profile,
) -> StageResult {
    let reflection = crate::reflect::reflect_translated(p, t);
    let (inputs, outputs) = (&reflection.inputs, &reflection.outputs);
    let locations: Vec<(u32, usize, f64)> = outputs
        .iter()
        .map(|v| {
            let integer = !matches!(
                v.ty,
                crate::types::GlslType::Scalar {
                    scalar: crate::types::Scalar::Float
                } | crate::types::GlslType::Vector {
                    scalar: crate::types::Scalar::Float,
                    ..
                }
            );
            (
                v.location,
                v.ty.components(),
                judge::readback(&v.qualifiers, integer),
            )
        })
        .collect();
    let mut gl = gl_vertex(worker, o, &reflection, opts);
    let mut rng = Rng::new(mix(opts.seed, &o.job.file_name()));
    let key = format!("sweep|{}|{:x}", o.job.path.display(), mix(0, &t.wgsl));
    let mut tally = Tally::default();
    let mut done = 0;
    while done < opts.cases {
        let n = BATCH.min(opts.cases - done);
        let (mut uniforms, values) = match uniforms(&mut rng, &reflection) {
            Ok(u) => u,
            Err(why) => {
                if let Ok(g) = gl.as_mut() {
                    g.failed.get_or_insert(why);
                }
                (ir_uniforms(&mut rng, &t.module), Default::default())
            }
        };
        if let Some((member, by)) = &opts.misplace {
            crate::render::misplace_member(reflection.blocks.iter(), &mut uniforms, member, *by);
        }
        let cases: Vec<Vec<Vec<f32>>> = (0..n).map(|_| generate::case(&mut rng, inputs)).collect();
        let bytes: Vec<(u32, &[u8])> = uniforms
            .iter()
            .map(|u| (u.binding, u.bytes.as_slice()))
            .collect();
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
            &uniforms,
            &cases,
            Some(&key),
        ) {
            Ok(d) => d,
            Err(e) => return unchecked(o, format!("the device's probe: {e}")),
        };
        let on_gl = gl
            .as_mut()
            .ok()
            .and_then(|g| gl_vertex_batch(g, inputs, &cases, values));
        for (i, case) in cases.iter().enumerate() {
            let located: Vec<(u32, Vec<f32>)> = inputs
                .iter()
                .zip(case)
                .map(|(v, c)| (v.location, c.clone()))
                .collect();
            let outcome = evaluation.vertex(&interp::VertexCase {
                inputs: &located,
                vertex_index: i as u32,
            });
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
    let (gl_tally, gl_reason) = match gl {
        Ok(g) if g.failed.is_none() => (Some(g.tally), None),
        Ok(g) => (None, g.failed),
        Err(why) => (None, Some(why)),
    };
    verdict(o, opts.cases, tally, gl_tally, gl_reason)
}

/// The OpenGL side of a vertex stage: the original's text and a generated
/// fragment stage per output, or why GL cannot judge it.
struct GlVertex<'w> {
    worker: &'w mut Worker,
    vertex: String,
    fragments: Vec<String>,
    samplers: Vec<String>,
    tally: Tally,
    failed: Option<String>,
}

fn gl_vertex<'w>(
    worker: Option<&'w mut Worker>,
    o: &ShaderOutcome,
    reflection: &crate::reflect::ShaderReflection,
    opts: &Options,
) -> Result<GlVertex<'w>, String> {
    let worker = worker.ok_or("OpenGL is not available")?;
    if let Some(b) = reflection.blocks.iter().find(|b| {
        crate::port::fixed::STATE
            .iter()
            .any(|s| s.block == b.id.name)
    }) {
        return Err(format!(
            "reads OpenGL's fixed-function state (`{}`): the probe does not set it on GL yet",
            b.id.name
        ));
    }
    for v in &reflection.inputs {
        let float = matches!(
            v.ty,
            crate::types::GlslType::Scalar {
                scalar: crate::types::Scalar::Float
            } | crate::types::GlslType::Vector {
                scalar: crate::types::Scalar::Float,
                ..
            }
        );
        if !float || v.name.starts_with("gl_") {
            return Err(format!(
                "the attribute `{}` of type `{}`: the GL probe feeds float attributes by name only",
                v.name, v.ty
            ));
        }
    }
    let composed = crate::gl::compose(&o.job.path, &opts.port.preprocess)
        .map_err(|(f, line, e)| format!("{}:{line}: {e}", f.display()))?;
    let fragments = (0..reflection.outputs.len())
        .map(|k| gl::fragment_text(&composed.text, &reflection.outputs, k))
        .collect::<Result<_, _>>()?;
    Ok(GlVertex {
        worker,
        vertex: composed.text,
        fragments,
        samplers: reflection
            .textures
            .iter()
            .map(|t| t.ported.name.clone())
            .collect(),
        tally: Tally::default(),
        failed: None,
    })
}

/// One batch of a vertex stage on GL: a frame per output; `None` (the
/// reason kept) where a draw failed.
fn gl_vertex_batch(
    g: &mut GlVertex,
    inputs: &[crate::port::PortedVar],
    cases: &[Vec<Vec<f32>>],
    values: std::collections::BTreeMap<String, Vec<f64>>,
) -> Option<Vec<crate::gl::GlFrame>> {
    if g.failed.is_some() {
        return None;
    }
    let n = cases.len();
    let grid = crate::probe::grid_of(n);
    let viewports: Vec<(u32, u32)> = (0..n).map(|i| crate::probe::fragment_pixel(i, n)).collect();
    let mut frames = Vec::new();
    for f in &g.fragments {
        let d = gl::vertex_draw(
            &g.vertex,
            f.clone(),
            inputs,
            cases,
            values.clone(),
            &g.samplers,
            grid,
            viewports.clone(),
        );
        match g.worker.draw(&d) {
            Ok(f) if f.linked && f.unset.is_empty() && !f.pixels.is_empty() => frames.push(f),
            Ok(f) if !f.linked => {
                g.failed = Some(format!(
                    "OpenGL did not link the original with the generated fragment stage: {}",
                    first_line(&[&f.vertex_log, &f.fragment_log, &f.link_log])
                ));
                return None;
            }
            Ok(f) if !f.unset.is_empty() => {
                g.failed = Some(format!(
                    "OpenGL has uniforms the probe gave no value: {}",
                    f.unset.join(", ")
                ));
                return None;
            }
            Ok(_) => {
                g.failed = Some("OpenGL drew nothing".into());
                return None;
            }
            Err(e) => {
                g.failed = Some(e.to_string());
                return None;
            }
        }
    }
    Some(frames)
}

/// One batch drawn on GL; `None` (and the reason kept) where it failed.
fn gl_batch(
    g: &mut GlStage,
    inputs: &[crate::port::PortedVar],
    cases: &[Vec<Vec<f32>>],
    values: std::collections::BTreeMap<String, Vec<f64>>,
) -> Option<crate::gl::GlFrame> {
    if g.failed.is_some() {
        return None;
    }
    let n = cases.len();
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
    let d = gl::draw(
        &g.fragment,
        g.vertex.clone(),
        inputs,
        cases,
        &pixels,
        values,
        &g.samplers,
        (w, h),
    );
    match g.worker.draw(&d) {
        Ok(f) if f.linked && f.unset.is_empty() && !f.pixels.is_empty() => Some(f),
        Ok(f) if !f.linked => {
            g.failed = Some(format!(
                "OpenGL did not link the original with the generated vertex stage: {}",
                first_line(&[&f.fragment_log, &f.vertex_log, &f.link_log])
            ));
            None
        }
        Ok(f) if !f.unset.is_empty() => {
            g.failed = Some(format!(
                "OpenGL has uniforms the probe gave no value: {}",
                f.unset.join(", ")
            ));
            None
        }
        Ok(_) => {
            g.failed = Some("OpenGL drew nothing".into());
            None
        }
        Err(e) => {
            g.failed = Some(e.to_string());
            None
        }
    }
}

fn first_line(logs: &[&str]) -> String {
    logs.iter()
        .flat_map(|l| l.lines())
        .find(|l| !l.trim().is_empty())
        .unwrap_or("no log")
        .to_string()
}

/// Every uniform global's bytes, generated at the IR's layout.
fn ir_uniforms(rng: &mut Rng, module: &naga::Module) -> Vec<UniformBuffer> {
    module
        .global_variables
        .iter()
        .filter(|(_, g)| g.space == naga::AddressSpace::Uniform)
        .filter_map(|(_, g)| {
            let b = g.binding.as_ref()?;
            Some(UniformBuffer {
                binding: b.binding,
                bytes: generate::ir_uniform(rng, module, g.ty),
            })
        })
        .collect()
}

/// One set of uniform values: each block packed as `check` packs it, and
/// the same values by key for OpenGL.
#[allow(clippy::type_complexity)]
fn uniforms(
    rng: &mut Rng,
    reflection: &crate::reflect::ShaderReflection,
) -> Result<
    (
        Vec<UniformBuffer>,
        std::collections::BTreeMap<String, Vec<f64>>,
    ),
    String,
> {
    let mut sources = std::collections::BTreeMap::new();
    for b in &reflection.blocks {
        for m in &b.members {
            let key = format!("{}.{}", b.id.name, m.name);
            let s = generate::source(rng, &m.ty).ok_or_else(|| {
                format!(
                    "the uniform `{key}` of type `{}`: the probe generates no value for it",
                    m.ty
                )
            })?;
            sources.insert(key, s);
        }
    }
    let mut buffers = Vec::new();
    let mut values = std::collections::BTreeMap::new();
    let said = |d: Vec<crate::diag::Diagnostic>| {
        d.first()
            .map_or("a uniform could not be packed".to_string(), |d| {
                d.message.clone()
            })
    };
    for b in &reflection.blocks {
        let bytes = crate::pack::pack_block(b, &sources, None).map_err(said)?;
        buffers.push(UniformBuffer {
            binding: b.id.binding,
            bytes,
        });
        values.extend(crate::pack::member_values(b, &sources, None).map_err(said)?);
    }
    Ok((buffers, values))
}

fn verdict(
    o: &ShaderOutcome,
    cases: usize,
    tally: Tally,
    gl: Option<Tally>,
    gl_reason: Option<String>,
) -> StageResult {
    let with_gl = |mut r: StageResult| {
        r.gl = gl.clone();
        r.gl_reason = gl_reason.clone();
        r
    };
    if tally.no_output {
        return with_gl(result(
            o,
            Verdict::Unchecked,
            Some("writes no output at location 0 (the probe's target)".into()),
            cases,
            tally,
        ));
    }
    let device_off = tally.mismatched > 0;
    let gl_off = gl.as_ref().is_some_and(|g| g.mismatched > 0);
    if device_off || gl_off {
        let mut why = Vec::new();
        if gl_off {
            why.push(
                "OpenGL (the original) is away from the evaluation of the port: the port changed \
                the meaning, or GL's driver is off",
            );
        }
        if device_off {
            why.push(
                "the device is away from the evaluation of the same IR: naga's back end or the \
                Vulkan driver is off",
            );
        }
        return with_gl(result(o, Verdict::Fail, Some(why.join("; ")), cases, tally));
    }
    if tally.passed == 0 {
        let why = format!(
            "no case could be judged: {} unstable ({}), {} ambiguous ({})",
            tally.unstable,
            tally.first_unstable.as_deref().unwrap_or("-"),
            tally.ambiguous,
            tally.first_ambiguous.as_deref().unwrap_or("-")
        );
        return with_gl(result(o, Verdict::Unchecked, Some(why), cases, tally));
    }
    with_gl(result(o, Verdict::Pass, None, cases, tally))
}
