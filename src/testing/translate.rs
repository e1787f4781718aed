//! Translation snapshots.

use std::path::Path;

use serde::Serialize;

use crate::diag::Diagnostic;
use crate::jobs::{self, ShaderOutcome, Status};
use crate::port::{PortOptions, Rewrite};

/// A translation as a snapshot records it: the WGSL where it translated,
/// what the port rewrote, and every diagnostic.
#[derive(Debug, Clone, Serialize)]
pub struct TranslationSnapshot {
    /// The path as given.
    pub file: String,
    /// Translated, failed, or failed as the manifest expects.
    pub status: Status,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// The WGSL, where it translated.
    pub wgsl: Option<String>,
    /// What the port rewrote, each at the line it came from.
    pub rewrites: Vec<Rewrite>,
    /// Every error and warning, at the lines of the original source.
    pub diagnostics: Vec<Diagnostic>,
}

/// The WGSL that `shadercheck translate PATH` writes. Panics, printing the
/// diagnostics, where the shader does not translate.
#[track_caller]
pub fn wgsl(path: impl AsRef<Path>) -> String {
    let o = outcome(path.as_ref());
    match (&o.status, &o.translation) {
        (Status::Translated, Some(t)) => t.wgsl.clone(),
        _ => panic!(
            "{} does not translate:\n{}",
            o.job.path.display(),
            rendered(&o)
        ),
    }
}

/// The diagnostics of translating PATH as the CLI prints them (errors and
/// warnings with their excerpts), for a snapshot of what a user is told;
/// empty where there are none.
pub fn diagnostics(path: impl AsRef<Path>) -> String {
    rendered(&outcome(path.as_ref()))
}

/// PATH's translation as plain data, translated or not.
pub fn translation(path: impl AsRef<Path>) -> TranslationSnapshot {
    let o = outcome(path.as_ref());
    TranslationSnapshot {
        file: o.job.path.display().to_string(),
        status: o.status,
        wgsl: o.translation.as_ref().map(|t| t.wgsl.clone()),
        rewrites: o.ported.map(|p| p.rewrites).unwrap_or_default(),
        diagnostics: o.diagnostics,
    }
}

#[track_caller]
fn outcome(path: &Path) -> ShaderOutcome {
    let jobs = match jobs::collect(&[path.to_path_buf()]) {
        Ok(j) => j,
        Err(d) => panic!("{}", crate::diag::render_plain(&d)),
    };
    let mut outcomes = jobs::translate_jobs(&jobs, PortOptions::default());
    match (outcomes.pop(), outcomes.is_empty()) {
        (Some(o), true) => o,
        _ => panic!("{} is a folder: name one shader", path.display()),
    }
}

fn rendered(o: &ShaderOutcome) -> String {
    let sources: Vec<_> = o.source.iter().collect();
    crate::diag::render(&o.diagnostics, &sources)
}
