//! The hub of the data flow: a program's two stages, each ported in the
//! program's context (both stages agree on bindings and varying
//! locations), translated and reflected exactly once. `translate`,
//! `layout`, `render`, `probe` and `check` all consume this one value.
//!
//! Two names, for the two states a program is in: a [`Program`] holds
//! each stage as far as it got ([`ProgramStage`]: maybe unreadable, maybe
//! with errors), which is what `translate` and `layout` report on; a
//! [`ReadyProgram`] is one whose both stages translated ([`ReadyStage`]:
//! ported, translated and reflected, no `Option`), what the GPU path
//! runs, made by [`Program::into_ready`].

pub mod fixed;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::corpus::{Manifest, ProgramSpec, UniformSource};
use crate::diag::{Code, Diagnostic, Location, Severity};
use crate::port::{self, PortOptions, Ported};
use crate::reflect::{self, ShaderReflection};
use crate::source::SourceFile;
use crate::translate::{self, Translation};
use crate::Stage;

/// One stage as far as it got: read, ported, translated, reflected.
#[derive(Debug)]
pub struct ProgramStage {
    pub path: PathBuf,
    /// The original source, when it could be read.
    pub source: Option<SourceFile>,
    pub ported: Option<Ported>,
    pub translation: Option<Translation>,
    /// Reflection from the translated module, or from naga's IR as parsed
    /// when validation failed (so layouts are checked all the same).
    pub reflection: Option<ShaderReflection>,
    /// Port warnings and every error, at original lines.
    pub diagnostics: Vec<Diagnostic>,
    /// The file could not be read: bad input rather than a shader defect.
    pub unreadable: bool,
}

impl ProgramStage {
    fn build(path: &Path, ported: Result<Ported, PortFailure>) -> Self {
        let mut s = ProgramStage {
            path: path.to_path_buf(),
            source: None,
            ported: None,
            translation: None,
            reflection: None,
            diagnostics: Vec::new(),
            unreadable: false,
        };
        match ported {
            Err(PortFailure::Io(d)) => {
                s.diagnostics.push(d);
                s.unreadable = true;
            }
            Err(PortFailure::Shader(src, d)) => {
                s.source = Some(src);
                s.diagnostics = d;
            }
            Ok(p) => {
                s.source = Some(p.source.clone());
                s.diagnostics.extend(p.warnings.iter().cloned());
                match translate::translate(&p) {
                    Ok(t) => {
                        s.reflection =
                            Some(reflect::reflect_translated(&p, &t.module, &t.wgsl_module));
                        s.translation = Some(t);
                    }
                    Err(d) => {
                        s.diagnostics.extend(d);
                        let parsed = translate::parse(&p).ok();
                        s.reflection = Some(reflect::reflect(&p, parsed.as_ref()));
                    }
                }
                s.ported = Some(p);
            }
        }
        if let Some(src) = &s.source {
            crate::preprocess::explain(&mut s.diagnostics, src);
        }
        s
    }

    /// The stage a program checked alone does not have.
    fn absent() -> Self {
        ProgramStage {
            path: PathBuf::new(),
            source: None,
            ported: None,
            translation: None,
            reflection: None,
            diagnostics: Vec::new(),
            unreadable: false,
        }
    }

    /// Whether this is the missing stage of a shader checked alone.
    pub fn is_absent(&self) -> bool {
        self.path.as_os_str().is_empty()
    }

    /// Translated, with its reflection: ready to run.
    fn into_ready(self) -> Result<ReadyStage, Vec<Diagnostic>> {
        match (self.ported, self.translation, self.reflection) {
            (Some(ported), Some(translation), Some(reflection)) => Ok(ReadyStage {
                ported,
                translation,
                reflection,
            }),
            _ => Err(self
                .diagnostics
                .into_iter()
                .filter(|d| d.is_error())
                .collect()),
        }
    }

    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.diagnostics.iter().filter(|d| d.is_error())
    }
}

/// A stage that translated: what the GPU path runs.
#[derive(Debug)]
pub struct ReadyStage {
    pub ported: Ported,
    pub translation: Translation,
    pub reflection: ShaderReflection,
}

/// A program whose two stages translated, with the uniform sources and
/// attribute names that apply to it: the same value as [`Program`], taken
/// on once both stages are known to run.
#[derive(Debug)]
pub struct ReadyProgram {
    pub spec: ProgramSpec,
    pub vertex: ReadyStage,
    pub fragment: ReadyStage,
    pub sources: BTreeMap<String, UniformSource>,
    pub attributes: BTreeMap<String, String>,
    /// The manifest's directory (names the program's pipeline).
    pub dir: PathBuf,
}

/// A manifest's program, ready to run, or why not.
pub fn ready_program(
    m: &Manifest,
    name: &str,
    opts: PortOptions,
) -> Result<ReadyProgram, Vec<Diagnostic>> {
    Program::of_manifest(m, name, opts)
        .map_err(|d| vec![d])?
        .into_ready()
}

/// A program as far as it got: both stages, and what the manifest says
/// about it.
#[derive(Debug)]
pub struct Program {
    pub name: String,
    /// The manifest's entry (`None` for an ad-hoc pair of files).
    pub spec: Option<ProgramSpec>,
    pub vertex: ProgramStage,
    pub fragment: ProgramStage,
    /// Fragment input to the vertex output it reads, where names differ.
    pub varyings: BTreeMap<String, String>,
    /// Uniform sources: the manifest's, then the program's.
    pub sources: BTreeMap<String, UniformSource>,
    /// Vertex input name to mesh attribute.
    pub attributes: BTreeMap<String, String>,
    /// The manifest's directory (names the program's pipeline).
    pub dir: PathBuf,
}

/// The error for a program name a manifest does not have (the one place
/// that says so): `code` says whose field named it, `at` where.
pub fn unknown_program(
    m: &Manifest,
    manifest: &Path,
    name: &str,
    code: Code,
    at: Location,
) -> Diagnostic {
    let known: Vec<&str> = m.programs.iter().map(|p| p.name.as_str()).collect();
    Diagnostic::error(
        code,
        format!("program: no program `{name}` in {}", manifest.display()),
        at,
    )
    .with_note(format!("programs: {}", known.join(", ")))
}

impl Program {
    /// Ports, translates and reflects both stages of a pair of files.
    pub fn build(
        name: &str,
        vertex: &Path,
        fragment: &Path,
        varyings: &BTreeMap<String, String>,
        opts: PortOptions,
    ) -> Program {
        let pp = port_program(vertex, fragment, varyings, opts);
        Program::of_ported(name, pp)
    }

    fn of_ported(name: &str, pp: PortedProgram) -> Program {
        Program {
            name: name.to_string(),
            spec: None,
            vertex: ProgramStage::build(&pp.vertex.path, pp.vertex.ported),
            fragment: ProgramStage::build(&pp.fragment.path, pp.fragment.ported),
            varyings: pp.renames,
            sources: BTreeMap::new(),
            attributes: BTreeMap::new(),
            dir: PathBuf::new(),
        }
    }

    /// Both stages from sources in memory (their paths name them in
    /// diagnostics and anchor their `#include`s), preprocessed as files
    /// are.
    pub fn of_sources(
        name: &str,
        vertex: &SourceFile,
        fragment: &SourceFile,
        opts: PortOptions,
    ) -> Program {
        let expand = |s: &SourceFile| {
            crate::preprocess::preprocess(s, &opts.preprocess)
                .map_err(|d| PortFailure::Shader(s.clone(), d))
        };
        let stages = [
            (vertex.path.as_path(), expand(vertex)),
            (fragment.path.as_path(), expand(fragment)),
        ];
        let none = BTreeMap::new();
        let pp = port_program_sources(stages, &none, opts);
        Program::of_ported(name, pp)
    }

    /// One shader from memory, ported standalone, the other stage absent.
    pub fn of_source(src: &SourceFile, stage: crate::Stage, opts: PortOptions) -> Program {
        let ported = crate::preprocess::preprocess(src, &opts.preprocess)
            .map_err(|d| PortFailure::Shader(src.clone(), d))
            .and_then(|pre| {
                crate::port::port_standalone(&pre, stage, opts)
                    .map_err(|d| PortFailure::Shader(pre, d))
            });
        Program::alone(&src.path, stage, ported)
    }

    /// One shader alone (for `layout FILE`): ported standalone, the other
    /// stage absent.
    pub fn single(path: &Path, stage: crate::Stage, opts: PortOptions) -> Program {
        let ported = read(path, &opts).and_then(|src| {
            crate::port::port_standalone(&src, stage, opts).map_err(|d| PortFailure::Shader(src, d))
        });
        Program::alone(path, stage, ported)
    }

    fn alone(path: &Path, stage: crate::Stage, ported: Result<Ported, PortFailure>) -> Program {
        let built = ProgramStage::build(path, ported);
        let (vertex, fragment) = match stage {
            crate::Stage::Vertex => (built, ProgramStage::absent()),
            crate::Stage::Fragment => (ProgramStage::absent(), built),
        };
        Program {
            name: path.display().to_string(),
            spec: None,
            vertex,
            fragment,
            varyings: BTreeMap::new(),
            sources: BTreeMap::new(),
            attributes: BTreeMap::new(),
            dir: PathBuf::new(),
        }
    }

    /// A program of a manifest.
    pub fn of_manifest(m: &Manifest, name: &str, opts: PortOptions) -> Result<Program, Diagnostic> {
        let spec = m.program(name).ok_or_else(|| {
            let path = m.dir.join(crate::corpus::MANIFEST_NAME);
            unknown_program(
                m,
                &path,
                name,
                Code::InputProgram,
                Location::file(path.display().to_string()),
            )
        })?;
        Ok(Self::of_spec(m, spec, opts))
    }

    pub fn of_spec(m: &Manifest, spec: &ProgramSpec, opts: PortOptions) -> Program {
        let mut p = Self::build(
            &spec.name,
            &m.path(&spec.vertex),
            &m.path(&spec.fragment),
            &spec.varyings,
            opts,
        );
        let mut sources = m.uniforms.clone();
        sources.extend(spec.uniforms.clone());
        p.sources = sources;
        p.attributes = m.attributes.clone();
        p.spec = Some(spec.clone());
        p.dir = m.dir.clone();
        p
    }

    /// Every program of a manifest (or those named), in manifest order.
    pub fn all(m: &Manifest, names: Option<&[String]>, opts: PortOptions) -> Vec<Program> {
        m.programs
            .iter()
            .filter(|p| names.is_none_or(|n| n.contains(&p.name)))
            .map(|p| Self::of_spec(m, p, opts.clone()))
            .collect()
    }

    pub fn stage(&self, s: crate::Stage) -> &ProgramStage {
        match s {
            crate::Stage::Vertex => &self.vertex,
            crate::Stage::Fragment => &self.fragment,
        }
    }

    /// Both stages translated, or every error of both.
    pub fn into_ready(self) -> Result<ReadyProgram, Vec<Diagnostic>> {
        let Some(spec) = self.spec else {
            return Err(vec![Diagnostic::error(
                Code::InputProgram,
                format!(
                    "`{}` is not a program of a manifest: it has no lighting model or \
                    uniform sources to run with",
                    self.name
                ),
                Location::file(self.vertex.path.display().to_string()),
            )]);
        };
        match (self.vertex.into_ready(), self.fragment.into_ready()) {
            (Ok(vertex), Ok(fragment)) => Ok(ReadyProgram {
                spec,
                vertex,
                fragment,
                sources: self.sources,
                attributes: self.attributes,
                dir: self.dir,
            }),
            (v, f) => Err(v.err().into_iter().chain(f.err()).flatten().collect()),
        }
    }

    /// Diagnostics of both stages, with translation failures turned into
    /// notes (for `layout`, whose findings are the layouts themselves).
    pub fn layout_notes(&self) -> Vec<Diagnostic> {
        let mut out = Vec::new();
        for s in [&self.vertex, &self.fragment] {
            for d in &s.diagnostics {
                let mut d = d.clone();
                if s.ported.is_some() && d.is_error() {
                    d.severity = Severity::Note;
                    d.message = format!("does not translate: {}", d.message);
                }
                out.push(d);
            }
        }
        out
    }
}

/// Why a job could not be ported: a bad input, or a shader defect.
#[derive(Debug)]
pub enum PortFailure {
    /// The file could not be read.
    Io(Diagnostic),
    /// The shader has errors.
    Shader(SourceFile, Vec<Diagnostic>),
}

/// Reads and preprocesses a shader.
pub fn read(path: &Path, opts: &PortOptions) -> Result<SourceFile, PortFailure> {
    use crate::preprocess::{self, ReadError};
    preprocess::read(path, &opts.preprocess).map_err(|e| match e {
        ReadError::Io(d) => PortFailure::Io(d),
        ReadError::Shader(src, d) => PortFailure::Shader(src, d),
    })
}

/// Both stages of a program, each ported in the program's context.
struct PortedProgram {
    vertex: PortedStage,
    fragment: PortedStage,
    renames: std::collections::BTreeMap<String, String>,
}

struct PortedStage {
    path: PathBuf,
    ported: Result<Ported, PortFailure>,
}

/// Ports a vertex and a fragment shader as one program.
fn port_program(
    vertex: &Path,
    fragment: &Path,
    renames: &std::collections::BTreeMap<String, String>,
    opts: PortOptions,
) -> PortedProgram {
    let vs = read(vertex, &opts);
    let fs = read(fragment, &opts);
    port_program_sources([(vertex, vs), (fragment, fs)], renames, opts)
}

/// Ports the two stages of a program from their read (preprocessed)
/// sources: the plan that links their bindings and locations is made
/// from both, where both scan.
fn port_program_sources(
    [(vertex, vs), (fragment, fs)]: [(&Path, Result<SourceFile, PortFailure>); 2],
    renames: &std::collections::BTreeMap<String, String>,
    opts: PortOptions,
) -> PortedProgram {
    let scan = |src: Result<SourceFile, PortFailure>,
                stage: Stage|
     -> Result<(SourceFile, port::scan::Scanned), PortFailure> {
        let src = src?;
        let s = port::scan(&src, stage).map_err(|d| PortFailure::Shader(src.clone(), d))?;
        Ok((src, s))
    };
    let vs = scan(vs, Stage::Vertex);
    let fs = scan(fs, Stage::Fragment);
    let plan = match (&vs, &fs) {
        (Ok((_, v)), Ok((_, f))) => Some(port::plan_program(v, f, renames)),
        _ => None,
    };
    let stage = |path: &Path,
                 scanned: Result<(SourceFile, port::scan::Scanned), PortFailure>,
                 st: Stage| {
        let ported = scanned.and_then(|(src, s)| {
            let plan = plan
                .clone()
                .unwrap_or_else(|| port::plan_standalone(&s, st));
            port::port(&src, st, &s, &plan, opts.clone()).map_err(|d| PortFailure::Shader(src, d))
        });
        PortedStage {
            path: path.to_path_buf(),
            ported,
        }
    };
    PortedProgram {
        vertex: stage(vertex, vs, Stage::Vertex),
        fragment: stage(fragment, fs, Stage::Fragment),
        renames: renames.clone(),
    }
}
