//! `check --probe`: any shader checked without a scene or a lighting
//! model. Each translated stage runs on generated cases (`generate`), one
//! point a case with exact inputs, on the device's probe path and, as
//! written, on OpenGL (`fragment`, `vertex`); each output is judged
//! against [`crate::interp`]'s evaluation of the port's IR: its f64 value,
//! within the bound an f32 device may be off by (`judge`).
//!
//! The evaluation reads the port, so:
//! - the device away from it: naga's back end or the Vulkan driver is off;
//! - OpenGL away from it: the port changed the meaning (or packed a
//!   uniform elsewhere than GL reads it), or GL's driver is off.

mod batch;
mod fragment;
mod generate;
mod gl;
mod gl_side;
mod judge;
mod vertex;

use std::path::PathBuf;

use serde::Serialize;

use crate::gl::Worker;
use crate::gpu::Gpu;
use crate::interp::Profile;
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
    let reflection = crate::reflect::reflect_translated(p, &t.module, &t.wgsl_module);
    match o.job.stage {
        Stage::Vertex => vertex::sweep(gpu, worker, o, (&reflection, t), opts, profile),
        Stage::Fragment => fragment::sweep(gpu, worker, o, (&reflection, t), opts, profile),
    }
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
