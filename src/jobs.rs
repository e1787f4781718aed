//! Which shaders a command works on, and in which program context each is
//! ported (bindings and varying locations are shared by the two stages of a
//! program, so a shader is ported together with its partner).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::corpus::{Expectation, Manifest};
use crate::diag::{Diagnostic, Location};
use crate::port::{self, PortOptions, Ported};
use crate::source::SourceFile;
use crate::Stage;

/// One shader to process.
#[derive(Debug, Clone)]
pub struct ShaderJob {
    pub path: PathBuf,
    pub stage: Stage,
    /// The manifest beside the shader, if it has one.
    pub manifest: Option<Arc<Manifest>>,
}

impl ShaderJob {
    pub fn file_name(&self) -> String {
        self.path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    }

    /// The program (first in manifest order) whose context the shader is ported in.
    pub fn program(&self) -> Option<&crate::corpus::ProgramSpec> {
        self.manifest.as_ref()?.program_of(&self.file_name())
    }

    pub fn expectation(&self) -> Option<&Expectation> {
        self.manifest.as_ref()?.expectation_for(&self.file_name())
    }
}

/// Expands files and directories into shader jobs, in a stable order.
/// A file that is not a shader, or a path that does not exist, is an error.
pub fn collect(paths: &[PathBuf]) -> Result<Vec<ShaderJob>, Diagnostic> {
    let mut jobs = Vec::new();
    for path in paths {
        if path.is_dir() {
            let manifest = Manifest::find(path)?.map(Arc::new);
            let mut files: Vec<PathBuf> = std::fs::read_dir(path)
                .map_err(|e| io_error(path, e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && Stage::from_path(p).is_some())
                .collect();
            files.sort();
            for f in files {
                let stage = Stage::from_path(&f).expect("filtered above");
                jobs.push(ShaderJob {
                    path: f,
                    stage,
                    manifest: manifest.clone(),
                });
            }
        } else if path.is_file() {
            let stage = Stage::from_path(path).ok_or_else(|| {
                Diagnostic::error(
                    "input::stage",
                    "cannot tell the shader stage: use the extension .vert or .frag",
                    Location::file(path.display().to_string()),
                )
            })?;
            let dir = path
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            let manifest = Manifest::find(dir)?.map(Arc::new);
            jobs.push(ShaderJob {
                path: path.clone(),
                stage,
                manifest,
            });
        } else {
            return Err(Diagnostic::error(
                "input::missing",
                "no such file or directory",
                Location::file(path.display().to_string()),
            ));
        }
    }
    Ok(jobs)
}

fn io_error(path: &Path, e: std::io::Error) -> Diagnostic {
    Diagnostic::error(
        "input::io",
        format!("cannot read: {e}"),
        Location::file(path.display().to_string()),
    )
}

/// Why a job could not be ported: a bad input, or a shader defect.
#[derive(Debug)]
pub enum PortFailure {
    /// The file could not be read.
    Io(Diagnostic),
    /// The shader has errors.
    Shader(SourceFile, Vec<Diagnostic>),
}

/// Reads and ports a job's shader in its program context.
pub fn port_job(job: &ShaderJob, opts: PortOptions) -> Result<Ported, PortFailure> {
    let src = read(&job.path)?;
    let scanned = port::scan(&src, job.stage).map_err(|d| PortFailure::Shader(src.clone(), d))?;
    let plan = match (job.program(), &job.manifest) {
        (Some(p), Some(m)) => {
            let (other_file, other_stage) = match job.stage {
                Stage::Vertex => (&p.fragment, Stage::Fragment),
                Stage::Fragment => (&p.vertex, Stage::Vertex),
            };
            let other = read(&m.path(other_file))?;
            // The partner's own defects are reported when it is processed;
            // here it only lends its declarations.
            match port::scan(&other, other_stage) {
                Ok(o) => match job.stage {
                    Stage::Vertex => port::plan_program(&scanned, &o, &p.varyings, opts),
                    Stage::Fragment => port::plan_program(&o, &scanned, &p.varyings, opts),
                },
                Err(_) => port::plan_standalone(&scanned, job.stage, opts),
            }
        }
        _ => port::plan_standalone(&scanned, job.stage, opts),
    };
    port::port(&src, job.stage, &scanned, &plan, opts).map_err(|d| PortFailure::Shader(src, d))
}

fn read(path: &Path) -> Result<SourceFile, PortFailure> {
    SourceFile::read(path).map_err(|e| {
        PortFailure::Io(Diagnostic::error(
            "input::io",
            e,
            Location::file(path.display().to_string()),
        ))
    })
}

/// How the translation of one shader ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    Translated,
    /// Failed exactly where the manifest says the listing is defective.
    ExpectedFailure,
    Failed,
}

#[derive(Debug)]
pub struct ShaderOutcome {
    pub job: ShaderJob,
    pub status: Status,
    pub source: Option<SourceFile>,
    pub ported: Option<Ported>,
    pub translation: Option<crate::translate::Translation>,
    /// Errors and warnings, all at original locations.
    pub diagnostics: Vec<Diagnostic>,
}

/// Ports and translates one shader, and judges the result against the
/// manifest's expectation.
pub fn translate_job(job: &ShaderJob, opts: PortOptions) -> ShaderOutcome {
    let mut out = ShaderOutcome {
        job: job.clone(),
        status: Status::Failed,
        source: None,
        ported: None,
        translation: None,
        diagnostics: Vec::new(),
    };
    match port_job(job, opts) {
        Err(PortFailure::Io(d)) => out.diagnostics.push(d),
        Err(PortFailure::Shader(src, d)) => {
            out.source = Some(src);
            out.diagnostics = d;
        }
        Ok(p) => {
            out.source = Some(p.source.clone());
            out.diagnostics.extend(p.warnings.iter().cloned());
            match crate::translate::translate(&p) {
                Ok(t) => {
                    out.translation = Some(t);
                    out.status = Status::Translated;
                }
                Err(d) => out.diagnostics.extend(d),
            }
            out.ported = Some(p);
        }
    }
    judge_expectation(&mut out);
    out
}

fn judge_expectation(out: &mut ShaderOutcome) {
    let Some(e) = out.job.expectation().cloned() else {
        return;
    };
    let hit = out
        .diagnostics
        .iter()
        .any(|d| d.is_error() && d.code == e.code && d.location.line == e.line);
    let loc = Location::file(out.job.path.display().to_string());
    match out.status {
        Status::Failed if hit => out.status = Status::ExpectedFailure,
        Status::Failed => out.diagnostics.push(Diagnostic::error(
            "manifest::expectation",
            format!(
                "expected `{}` at line {} ({}), but the shader failed differently",
                e.code, e.line, e.reason
            ),
            loc,
        )),
        _ => {
            out.status = Status::Failed;
            out.diagnostics.push(Diagnostic::error(
                "manifest::expectation",
                format!(
                    "expected `{}` at line {} ({}), but the shader translated",
                    e.code, e.line, e.reason
                ),
                loc,
            ));
        }
    }
}
