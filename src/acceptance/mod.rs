//! `acceptance`: which shaders the GL driver and shadercheck each accept.
//! Every shader of a translate run is compiled as written (only
//! `#include` expanded, `-D` defined) by OpenGL on its own, a stage at a
//! time, with no scene. Where the two disagree that is a finding: a
//! shader GL rejects but we translated is GLSL we accept silently; one GL
//! compiles but we refuse is one a user cannot port with us.

use std::path::PathBuf;

use serde::Serialize;

use crate::diag::{Code, Diagnostic, Location};
use crate::gl::GlProfile;
use crate::gl::{GlDraw, GlError, Worker};
use crate::jobs::{ShaderOutcome, Status};
use crate::render::gl::log_diagnostics;
use crate::Stage;

/// How a shader fared on GL.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GlVerdict {
    Compiled,
    Rejected,
    /// GL did not say: the shader could not be composed (an `#include`
    /// that we refused too), or the worker failed on it.
    NotRun,
}

/// Where GL and shadercheck disagree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Disagreement {
    /// GL rejects a shader we translated.
    GlRejects,
    /// GL compiles a shader we refuse (as a failure, or as the defect
    /// the manifest expects).
    GlAccepts,
}

/// One shader's acceptance by both.
#[derive(Debug, Clone, Serialize)]
pub struct Acceptance {
    pub file: PathBuf,
    pub stage: Stage,
    pub ours: Status,
    pub gl: GlVerdict,
    pub disagreement: Option<Disagreement>,
    /// The finding first, then GL's log at the user's lines (and, where
    /// the worker failed, why).
    pub diagnostics: Vec<Diagnostic>,
}

/// All shaders of a run, and the driver that judged them.
#[derive(Debug, Clone, Serialize)]
pub struct AcceptanceReport {
    /// `GL_VERSION` of the contexts used (the first that answered).
    pub version: String,
    pub shaders: Vec<Acceptance>,
}

impl AcceptanceReport {
    pub fn disagreements(&self) -> impl Iterator<Item = &Acceptance> {
        self.shaders.iter().filter(|a| a.disagreement.is_some())
    }

    /// Whether a finding fails the run: GL rejects what we translated, or
    /// compiles what we refuse as a failure (an expected failure that GL
    /// compiles is said, and leaves the run as the manifest expects).
    pub fn failed(&self) -> bool {
        self.shaders.iter().any(|a| {
            a.disagreement
                .is_some_and(|d| d == Disagreement::GlRejects || a.ours == Status::Failed)
        })
    }
}

/// Compiles each outcome's shader on GL and compares the verdicts.
pub fn cross_check(
    worker: &mut Worker,
    outcomes: &[ShaderOutcome],
    opts: &crate::preprocess::Options,
) -> AcceptanceReport {
    let mut version = String::new();
    let shaders = outcomes
        .iter()
        .map(|o| {
            let (a, v) = accept(worker, o, opts);
            if version.is_empty() {
                version = v;
            }
            a
        })
        .collect();
    AcceptanceReport { version, shaders }
}

fn accept(
    worker: &mut Worker,
    o: &ShaderOutcome,
    opts: &crate::preprocess::Options,
) -> (Acceptance, String) {
    let path = &o.job.path;
    let mut a = Acceptance {
        file: path.clone(),
        stage: o.job.stage,
        ours: o.status,
        gl: GlVerdict::NotRun,
        disagreement: None,
        diagnostics: Vec::new(),
    };
    // A shader we could not compose (a refused `#include`) is not put to
    // GL: our own diagnostic says why.
    let Ok(composed) = crate::gl::compose(path, opts) else {
        return (a, String::new());
    };
    let text = composed.text.clone();
    let mut d = GlDraw {
        profile: Some(GlProfile::of_source(&text)),
        ..GlDraw::default()
    };
    let log = |f: &crate::gl::GlFrame| match o.job.stage {
        Stage::Vertex => f.vertex_log.clone(),
        Stage::Fragment => f.fragment_log.clone(),
    };
    match o.job.stage {
        Stage::Vertex => d.vertex = text,
        Stage::Fragment => d.fragment = text,
    }
    let frame = match worker.draw(&d) {
        Ok(f) => f,
        Err(e) => {
            a.diagnostics.push(not_run(&e, path));
            return (a, String::new());
        }
    };
    a.gl = if frame.compiled {
        GlVerdict::Compiled
    } else {
        GlVerdict::Rejected
    };
    // GL's log is said where the verdicts differ: elsewhere its warnings
    // are the driver's opinion, not a finding.
    let mut said = log_diagnostics(&log(&frame), &composed);
    if !frame.compiled && !said.iter().any(Diagnostic::is_error) {
        said.push(Diagnostic::error(
            Code::GlCompile,
            "OpenGL rejects the shader (its log says nothing more)",
            at(path),
        ));
    }
    a.disagreement = disagreement(o.status, a.gl);
    if let Some(k) = a.disagreement {
        a.diagnostics
            .push(finding(k, o.status, &frame.version, path));
        a.diagnostics.extend(said);
    }
    (a, frame.version)
}

fn disagreement(ours: Status, gl: GlVerdict) -> Option<Disagreement> {
    match (ours, gl) {
        (Status::Translated, GlVerdict::Rejected) => Some(Disagreement::GlRejects),
        (Status::Failed | Status::ExpectedFailure, GlVerdict::Compiled) => {
            Some(Disagreement::GlAccepts)
        }
        _ => None,
    }
}

fn finding(k: Disagreement, ours: Status, version: &str, path: &std::path::Path) -> Diagnostic {
    match (k, ours) {
        (Disagreement::GlRejects, _) => Diagnostic::error(
            Code::GlRejects,
            format!("OpenGL ({version}) rejects this shader, which shadercheck translated"),
            at(path),
        )
        .with_note("the GLSL is invalid as written: its port may run, but not the original"),
        (Disagreement::GlAccepts, Status::ExpectedFailure) => Diagnostic::warning(
            Code::GlAccepts,
            format!("OpenGL ({version}) compiles this shader, which the manifest expects to fail"),
            at(path),
        ),
        (Disagreement::GlAccepts, _) => Diagnostic::error(
            Code::GlAccepts,
            format!("OpenGL ({version}) compiles this shader, which shadercheck refuses"),
            at(path),
        )
        .with_note("shadercheck's diagnostics above say why it refused it"),
    }
}

fn not_run(e: &GlError, path: &std::path::Path) -> Diagnostic {
    let code = if e.unavailable() {
        Code::GlUnavailable
    } else {
        Code::GlCrash
    };
    Diagnostic::warning(
        code,
        format!("OpenGL did not compile `{}`: {e}", path.display()),
        at(path),
    )
}

fn at(path: &std::path::Path) -> Location {
    Location::file(path.display().to_string())
}
