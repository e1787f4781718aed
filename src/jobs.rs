//! Which shaders a command works on, and in which program context each is
//! ported (bindings and varying locations are shared by the two stages of a
//! program, so a shader is ported together with its partner).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::corpus::{Expectation, Manifest};
use crate::diag::{Diagnostic, Location};
use crate::port::{self, PortOptions, Ported};
use crate::program::{read, PortFailure};
use crate::source::SourceFile;
use crate::Stage;

/// One shader to process.
#[derive(Debug, Clone)]
pub struct ShaderJob {
    pub path: PathBuf,
    pub stage: Stage,
    /// The manifest beside the shader, if it has one.
    pub manifest: Option<Arc<Manifest>>,
    /// Named on the command line as a file (not found in a folder).
    pub named: bool,
}

impl ShaderJob {
    pub fn file_name(&self) -> String {
        self.path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    }

    /// The file as its manifest names it: relative to the manifest's folder
    /// (`stable/3.3-phong.frag`), else its file name.
    pub fn manifest_name(&self) -> String {
        self.manifest
            .as_ref()
            .and_then(|m| {
                let dir = std::fs::canonicalize(&m.dir).ok()?;
                let file = std::fs::canonicalize(&self.path).ok()?;
                let rel = file.strip_prefix(dir).ok()?;
                Some(rel.to_string_lossy().replace('\\', "/"))
            })
            .unwrap_or_else(|| self.file_name())
    }

    /// The program (first in manifest order) whose context the shader is ported in.
    pub fn program(&self) -> Option<&crate::corpus::ProgramSpec> {
        self.manifest.as_ref()?.program_of(&self.manifest_name())
    }

    pub fn expectation(&self) -> Option<&Expectation> {
        self.manifest
            .as_ref()?
            .expectation_for(&self.manifest_name())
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
            if files.is_empty() {
                return Err(Diagnostic::error(
                    crate::diag::Code::InputMissing,
                    "no shaders (.vert, .frag) in this directory",
                    Location::file(path.display().to_string()),
                ));
            }
            for f in files {
                let stage = Stage::from_path(&f).expect("filtered above");
                jobs.push(ShaderJob {
                    path: f,
                    stage,
                    manifest: manifest.clone(),
                    named: false,
                });
            }
        } else if path.is_file() {
            let stage = Stage::from_path(path).ok_or_else(|| unknown_stage(path))?;
            let dir = path
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            let manifest = Manifest::find(dir)?.map(Arc::new);
            jobs.push(ShaderJob {
                path: path.clone(),
                stage,
                manifest,
                named: true,
            });
        } else {
            return Err(not_readable(path));
        }
    }
    Ok(jobs)
}

/// A shader file whose extension names no stage.
pub fn unknown_stage(path: &Path) -> Diagnostic {
    Diagnostic::error(
        crate::diag::Code::InputStage,
        "cannot tell the shader stage: use the extension .vert or .frag (also read: \
        .vs/.fs, .vsh/.fsh, .vertexshader/.fragmentshader)",
        Location::file(path.display().to_string()),
    )
}

/// Why a path is neither a file nor a directory: missing, a symlink loop,
/// a device or a FIFO (each says so, not "no such file").
pub fn not_readable(path: &Path) -> Diagnostic {
    let why = match std::fs::metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            "no such file or directory".to_string()
        }
        Err(e) => format!("cannot read: {e}"),
        Ok(m) if m.file_type().is_dir() || m.file_type().is_file() => "cannot read".to_string(),
        Ok(_) => "not a regular file or a directory (a device, a FIFO or a socket)".to_string(),
    };
    Diagnostic::error(
        crate::diag::Code::InputMissing,
        why,
        Location::file(path.display().to_string()),
    )
}

fn io_error(path: &Path, e: std::io::Error) -> Diagnostic {
    Diagnostic::error(
        crate::diag::Code::InputIo,
        format!("cannot read: {e}"),
        Location::file(path.display().to_string()),
    )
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
    translate_jobs(std::slice::from_ref(job), opts)
        .pop()
        .expect("one outcome per job")
}

/// A vertex and a fragment shader that no manifest pairs, ported as one
/// program all the same (so that their bindings do not collide and their
/// varyings meet at one location).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pair {
    pub name: String,
    pub vertex: PathBuf,
    pub fragment: PathBuf,
}

/// The pair each job belongs to, for the jobs no manifest program claims:
/// a vertex and a fragment shader of one folder with one stem (`x.vert`
/// and `x.frag`, `x.vs` and `x.fs`); failing that, the one vertex and the
/// one fragment shader the command line names as files. A job in neither
/// is ported alone.
pub fn pairs(jobs: &[ShaderJob]) -> Vec<Option<Pair>> {
    let unclaimed = |j: &ShaderJob| j.program().is_none();
    let stem = |j: &ShaderJob| {
        (
            j.path.parent().map(Path::to_path_buf),
            j.path.file_stem().map(|s| s.to_owned()),
        )
    };
    let mut out: Vec<Option<Pair>> = vec![None; jobs.len()];
    let make = |v: &ShaderJob, f: &ShaderJob, name: String| Pair {
        name,
        vertex: v.path.clone(),
        fragment: f.path.clone(),
    };
    for (i, v) in jobs.iter().enumerate() {
        if v.stage != Stage::Vertex || !unclaimed(v) {
            continue;
        }
        let partners: Vec<usize> = (0..jobs.len())
            .filter(|&k| {
                jobs[k].stage == Stage::Fragment && unclaimed(&jobs[k]) && stem(&jobs[k]) == stem(v)
            })
            .collect();
        let rivals = jobs
            .iter()
            .filter(|j| j.stage == Stage::Vertex && unclaimed(j) && stem(j) == stem(v))
            .count();
        if let ([k], 1) = (partners.as_slice(), rivals) {
            let name = v.path.with_extension("").display().to_string();
            let pair = make(v, &jobs[*k], name);
            out[i] = Some(pair.clone());
            out[*k] = Some(pair);
        }
    }
    let alone = |st: Stage| -> Vec<usize> {
        (0..jobs.len())
            .filter(|&k| {
                jobs[k].stage == st && jobs[k].named && unclaimed(&jobs[k]) && out[k].is_none()
            })
            .collect()
    };
    if let ([v], [f]) = (
        alone(Stage::Vertex).as_slice(),
        alone(Stage::Fragment).as_slice(),
    ) {
        let name = format!("{} + {}", jobs[*v].path.display(), jobs[*f].path.display());
        let pair = make(&jobs[*v], &jobs[*f], name);
        out[*v] = Some(pair.clone());
        out[*f] = Some(pair);
    }
    out
}

/// Ports and translates shaders: each in the context of the first program
/// that uses it, or of the [`Pair`] it forms with another shader given;
/// every program built once (a shader two jobs share, or the two stages of
/// one program, are not ported twice); a shader in neither, alone.
pub fn translate_jobs(jobs: &[ShaderJob], opts: PortOptions) -> Vec<ShaderOutcome> {
    use crate::program::Program;
    let pairs = pairs(jobs);
    let mut built: Vec<(String, Program)> = Vec::new();
    let mut program = |key: String, make: &dyn Fn() -> Program| -> usize {
        built
            .iter()
            .position(|(k, _)| *k == key)
            .unwrap_or_else(|| {
                built.push((key, make()));
                built.len() - 1
            })
    };
    let mut outcomes = Vec::with_capacity(jobs.len());
    let mut at = Vec::with_capacity(jobs.len());
    for (job, pair) in jobs.iter().zip(&pairs) {
        let slot = match (job.program(), &job.manifest, pair) {
            (Some(spec), Some(m), _) => Some(program(
                format!("manifest|{}|{}", m.dir.display(), spec.name),
                &|| Program::of_spec(m, spec, opts.clone()),
            )),
            (_, _, Some(p)) => Some(program(
                format!("pair|{}|{}", p.vertex.display(), p.fragment.display()),
                &|| {
                    Program::build(
                        &p.name,
                        &p.vertex,
                        &p.fragment,
                        &Default::default(),
                        opts.clone(),
                    )
                },
            )),
            _ => None,
        };
        at.push(slot);
    }
    for (job, slot) in jobs.iter().zip(at) {
        let mut out = match slot {
            Some(k) => outcome_of(job, built[k].1.stage(job.stage)),
            None => standalone(job, opts.clone()),
        };
        judge_expectation(&mut out);
        outcomes.push(out);
    }
    outcomes
}

fn outcome_of(job: &ShaderJob, s: &crate::program::ProgramStage) -> ShaderOutcome {
    ShaderOutcome {
        job: job.clone(),
        status: if s.translation.is_some() {
            Status::Translated
        } else {
            Status::Failed
        },
        source: s.source.clone(),
        ported: s.ported.clone(),
        translation: s.translation.clone(),
        diagnostics: s.diagnostics.clone(),
    }
}

fn standalone(job: &ShaderJob, opts: PortOptions) -> ShaderOutcome {
    let mut out = ShaderOutcome {
        job: job.clone(),
        status: Status::Failed,
        source: None,
        ported: None,
        translation: None,
        diagnostics: Vec::new(),
    };
    let ported = read(&job.path, &opts).and_then(|src| {
        port::port_standalone(&src, job.stage, opts).map_err(|d| PortFailure::Shader(src, d))
    });
    match ported {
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
    if let Some(src) = &out.source {
        crate::preprocess::explain(&mut out.diagnostics, src);
    }
    out
}

fn judge_expectation(out: &mut ShaderOutcome) {
    let Some(e) = out.job.expectation().cloned() else {
        return;
    };
    let hit = e.is_met_by(&out.diagnostics);
    let loc = Location::file(out.job.path.display().to_string());
    match out.status {
        Status::Failed if hit => out.status = Status::ExpectedFailure,
        Status::Failed => out.diagnostics.push(Diagnostic::error(
            crate::diag::Code::ManifestExpectation,
            format!(
                "expected `{}` at line {} ({}), but the shader failed differently",
                e.code, e.line, e.reason
            ),
            loc,
        )),
        _ => {
            out.status = Status::Failed;
            out.diagnostics.push(Diagnostic::error(
                crate::diag::Code::ManifestExpectation,
                format!(
                    "expected `{}` at line {} ({}), but the shader translated",
                    e.code, e.line, e.reason
                ),
                loc,
            ));
        }
    }
}

/// The layout check of one program (ported, translated and reflected once):
/// std140 against naga and WGSL, stage against stage, the interface, and
/// glslang's reflection when `use_glslang`.
pub fn layout_program(
    p: &crate::program::Program,
    use_glslang: bool,
) -> crate::layout::ProgramLayout {
    use crate::layout;
    let (vs, fs) = (&p.vertex, &p.fragment);
    let mut pl = match (&vs.reflection, &fs.reflection) {
        (Some(v), None) if fs.is_absent() => layout::check_shader(&p.name, v, Stage::Vertex),
        (None, Some(f)) if vs.is_absent() => layout::check_shader(&p.name, f, Stage::Fragment),
        (Some(v), Some(f)) => layout::check_program(&p.name, v, f, &p.varyings),
        _ => layout::ProgramLayout {
            name: p.name.clone(),
            vertex: vs.path.display().to_string(),
            fragment: fs.path.display().to_string(),
            blocks: Vec::new(),
            resources: Vec::new(),
            interface: Vec::new(),
            unused_outputs: Vec::new(),
            glslang: false,
            diagnostics: Vec::new(),
        },
    };
    pl.diagnostics.splice(0..0, p.layout_notes());
    let present: Vec<&Path> = [vs, fs]
        .iter()
        .filter(|s| !s.is_absent())
        .map(|s| s.path.as_path())
        .collect();
    let all_reflected = [vs, fs]
        .iter()
        .all(|s| s.is_absent() || s.reflection.is_some());
    if use_glslang && all_reflected {
        match glslang_reflection(&present, [vs, fs]) {
            Ok(g) => layout::compare_with_glslang(&mut pl, &g),
            Err(e) => pl.diagnostics.push(Diagnostic::new(
                crate::diag::Severity::Note,
                crate::diag::Code::LayoutGlslang,
                format!("glslang cannot compile the program, so its offsets are not compared: {e}"),
                Location::file(
                    present
                        .first()
                        .map_or(String::new(), |p| p.display().to_string()),
                ),
            )),
        }
    }
    pl
}

/// glslang's reflection to compare a program's blocks with: the named
/// blocks of the linked program, and each stage's loose uniforms from that
/// stage alone. Linked, glslang merges both stages' loose uniforms into one
/// default block, where the port gathers them into one block per stage
/// (`VertexUniforms`, `FragmentUniforms`), so like is compared with like.
fn glslang_reflection(
    present: &[&Path],
    stages: [&crate::program::ProgramStage; 2],
) -> Result<crate::layout::glslang::GlslangReflection, String> {
    use crate::layout::glslang::{reflect_files, DEFAULT_BLOCK};
    let mut linked = reflect_files(present)?;
    linked.remove(DEFAULT_BLOCK);
    for s in stages {
        let gathered = s
            .reflection
            .as_ref()
            .and_then(|r| r.blocks.iter().find(|b| b.id.gathered));
        if let Some(b) = gathered {
            let alone = reflect_files(&[s.path.as_path()])?;
            if let Some(d) = alone.get(DEFAULT_BLOCK) {
                linked.insert(b.id.name.clone(), d.clone());
            }
        }
    }
    Ok(linked)
}

/// The layout report of several programs, with the cross-corpus check over
/// every distinct shader they use.
pub fn layout_report(
    programs: &[crate::program::Program],
    use_glslang: bool,
) -> crate::layout::LayoutReport {
    let mut out = Vec::new();
    let mut shaders: Vec<&crate::reflect::ShaderReflection> = Vec::new();
    for p in programs {
        out.push(layout_program(p, use_glslang));
        for r in [&p.vertex.reflection, &p.fragment.reflection]
            .into_iter()
            .flatten()
        {
            if !shaders.iter().any(|s| s.file == r.file) {
                shaders.push(r);
            }
        }
    }
    crate::layout::LayoutReport {
        programs: out,
        corpus: crate::layout::check_corpus(&shaders),
    }
}

/// Compiles every translated outcome's WGSL with the browser's WebGPU in
/// one batch: a module Tint rejects fails its outcome, with Tint's
/// messages as diagnostics; warnings are kept as warnings.
#[cfg(feature = "browser")]
pub fn validate_in_browser(
    browser: &mut crate::browser::Browser,
    outcomes: &mut [ShaderOutcome],
) -> Result<(), crate::browser::Error> {
    let judged: Vec<usize> = outcomes
        .iter()
        .enumerate()
        .filter(|(_, o)| o.status == Status::Translated && o.translation.is_some())
        .map(|(i, _)| i)
        .collect();
    let modules: Vec<&str> = judged
        .iter()
        .filter_map(|&i| outcomes[i].translation.as_ref().map(|t| t.wgsl.as_str()))
        .collect();
    let results = browser.compile(&modules)?;
    let adapter = browser.adapter().clone();
    for (&i, messages) in judged.iter().zip(results) {
        let o = &mut outcomes[i];
        let Some(t) = &o.translation else { continue };
        let diags = crate::browser::diagnostics(
            o.ported.as_ref(),
            &t.wgsl,
            &o.job.path,
            &messages,
            &adapter,
        );
        if diags.iter().any(Diagnostic::is_error) {
            o.status = Status::Failed;
        }
        o.diagnostics.extend(diags);
    }
    Ok(())
}
