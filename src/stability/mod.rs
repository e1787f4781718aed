//! `stability`: the hard cases of each program's lighting model
//! ([`catalogue`]), probed on the GPU stage by stage with exact inputs and
//! evaluated by the reference with its error bound, each classified as
//! stable, unstable or undefined by the specification ([`Class`]).

mod catalogue;
mod run;

use std::path::Path;

use serde::Serialize;

pub use catalogue::{catalogue, HardCase, Point, Setup};
pub use run::{run_stage, Class, Row};

use crate::corpus::Manifest;
use crate::diag::{Code, Diagnostic, Location};
use crate::gpu::{AdapterSummary, Gpu};
use crate::program::Program;
use crate::Stage;

/// A program that was not probed, and why.
#[derive(Debug, Clone, Serialize)]
pub struct Skipped {
    pub program: String,
    pub reason: String,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct Counts {
    pub stable: usize,
    pub undefined: usize,
    pub unstable: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct StabilityReport {
    /// The device every GPU value came from.
    pub adapter: AdapterSummary,
    pub rows: Vec<Row>,
    pub skipped: Vec<Skipped>,
    pub counts: Counts,
}

impl StabilityReport {
    /// Exit 1 where a case is unstable.
    pub fn ok(&self) -> bool {
        self.counts.unstable == 0
    }
}

/// The programs the targets name: program names, or folders (every
/// program with a shader inside); none: every program.
pub fn select(
    m: &Manifest,
    targets: &[String],
    manifest: &Path,
) -> Result<Vec<String>, Diagnostic> {
    if targets.is_empty() {
        return Ok(m.programs.iter().map(|p| p.name.clone()).collect());
    }
    let dir = manifest.parent().unwrap_or(Path::new("."));
    let mut out: Vec<String> = Vec::new();
    for t in targets {
        if m.program(t).is_some() {
            out.push(t.clone());
            continue;
        }
        let path = Path::new(t);
        if path.is_dir() {
            let want = std::fs::canonicalize(path).ok();
            let inside = |f: &str| {
                let p = std::fs::canonicalize(dir.join(f)).ok();
                matches!((&p, &want), (Some(p), Some(w)) if p.starts_with(w))
            };
            let found: Vec<String> = m
                .programs
                .iter()
                .filter(|p| inside(&p.vertex) || inside(&p.fragment))
                .map(|p| p.name.clone())
                .collect();
            if found.is_empty() {
                return Err(Diagnostic::error(
                    Code::InputProgram,
                    format!(
                        "no program of {} has a shader in this folder",
                        manifest.display()
                    ),
                    Location::file(t.clone()),
                ));
            }
            out.extend(found);
            continue;
        }
        let names: Vec<&str> = m.programs.iter().map(|p| p.name.as_str()).collect();
        return Err(Diagnostic::error(
            Code::InputProgram,
            format!(
                "`{t}` is neither a program of {} nor a folder",
                manifest.display()
            ),
            Location::file(t.clone()),
        )
        .with_note(format!("programs: {}", names.join(", "))));
    }
    out.dedup();
    Ok(out)
}

/// Runs the hard cases of the named programs. A program whose listing
/// fails as the manifest expects is skipped with its reason; any other
/// failure to build is returned.
pub fn run(gpu: &Gpu, m: &Manifest, names: &[String]) -> Result<StabilityReport, Vec<Diagnostic>> {
    let mut rows = Vec::new();
    let mut skipped = Vec::new();
    let mut errors = Vec::new();
    for name in names {
        let program = Program::of_manifest(m, name, Default::default()).map_err(|d| vec![d])?;
        if program.spec.as_ref().is_some_and(|s| s.model.is_none()) {
            skipped.push(Skipped {
                program: name.clone(),
                reason: "no lighting model: the catalogue's hard cases come from one".into(),
            });
            continue;
        }
        if program
            .spec
            .as_ref()
            .and_then(|s| s.model.as_ref())
            .is_some_and(|m| m.gl.is_some())
        {
            // The catalogue's points are the notes' vectors (one light);
            // GL 2.1's equation reads its lights from the GL state.
            skipped.push(Skipped {
                program: name.clone(),
                reason: "a GL 2.1 model: the hard-case catalogue covers the notes' \
                         one-light models (`check` verifies it)"
                    .into(),
            });
            continue;
        }
        if let Some(e) = program.spec.as_ref().and_then(|s| s.expect.clone()) {
            let diags: Vec<Diagnostic> = [&program.vertex, &program.fragment]
                .iter()
                .flat_map(|s| s.diagnostics.iter().cloned())
                .collect();
            if e.is_met_by(&diags) {
                skipped.push(Skipped {
                    program: name.clone(),
                    reason: format!("does not translate, as the manifest expects: {}", e.reason),
                });
                continue;
            }
        }
        let ready = match program.into_ready() {
            Ok(r) => r,
            Err(d) => {
                errors.extend(d);
                continue;
            }
        };
        for stage in [Stage::Vertex, Stage::Fragment] {
            match run_stage(gpu, &ready, stage) {
                Ok(r) => rows.extend(r),
                Err(d) => errors.extend(d),
            }
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let count = |c: Class| rows.iter().filter(|r| r.class == c).count();
    let counts = Counts {
        stable: count(Class::Stable),
        undefined: count(Class::Undefined),
        unstable: count(Class::Unstable),
    };
    Ok(StabilityReport {
        adapter: gpu.adapter.clone(),
        rows,
        skipped,
        counts,
    })
}
