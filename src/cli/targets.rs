//! Which programs a command's targets name: program names, manifest
//! directories, or an ad-hoc pair of files.

use std::path::{Path, PathBuf};

use super::LayoutArgs;
use shadercheck::corpus::Manifest;
use shadercheck::diag::{Diagnostic, Location};
use shadercheck::port::PortOptions;
use shadercheck::program::Program;

/// What `layout` checks: programs of a manifest, or an ad-hoc pair of files
/// (with no varying mapping: a mismatch is reported, not guessed).
pub(super) fn layout_targets(
    a: &LayoutArgs,
    opts: PortOptions,
) -> Result<Vec<Program>, Diagnostic> {
    let paths: Vec<&Path> = a.targets.iter().map(PathBuf::as_path).collect();
    let manifest = super::manifest_for(&a.manifest, &paths);
    let load = || Manifest::load(&manifest);
    if a.targets.is_empty() {
        return Ok(Program::all(&load()?, None, opts));
    }
    let (files, names): (Vec<&PathBuf>, Vec<&PathBuf>) = a
        .targets
        .iter()
        .partition(|t| shadercheck::Stage::from_path(t).is_some());
    let mut programs = Vec::new();
    let mut program_names = Vec::new();
    for path in names {
        if path.is_dir() {
            match Manifest::find(path)? {
                Some(m) => programs.extend(Program::all(&m, None, opts.clone())),
                None => programs.extend(unmanaged(path, &opts)?),
            }
        } else if let Some(t) = path.to_str() {
            program_names.push(t.to_string());
        } else {
            // Not UTF-8, so no program's name: a folder that is not there.
            return Err(Diagnostic::error(
                shadercheck::diag::Code::InputMissing,
                "no such folder, and not a .vert or .frag file",
                Location::file(path.display().to_string()),
            ));
        }
    }
    if !program_names.is_empty() {
        let m = load()?;
        for n in &program_names {
            if m.program(n).is_none() {
                return Err(shadercheck::program::unknown_program(
                    &m,
                    &manifest,
                    n,
                    shadercheck::diag::Code::InputProgram,
                    Location::file(manifest.display().to_string()),
                )
                .with_note(
                    "a target is a program name, a directory with a programs.toml, or a \
                    .vert and a .frag file",
                ));
            }
        }
        programs.extend(Program::all(&m, Some(&program_names), opts.clone()));
    }
    if !files.is_empty() {
        let pick = |st| {
            files
                .iter()
                .filter(|f| shadercheck::Stage::from_path(f) == Some(st))
                .collect::<Vec<_>>()
        };
        let (v, f) = (
            pick(shadercheck::Stage::Vertex),
            pick(shadercheck::Stage::Fragment),
        );
        // One shader alone: its blocks, no interface (as glslang reflects it).
        if files.len() == 1 {
            let path = files[0].as_path();
            if !path.is_file() {
                return Err(shadercheck::jobs::not_readable(path));
            }
            let stage = shadercheck::Stage::from_path(path).expect("partitioned by stage");
            programs.push(Program::single(path, stage, opts));
            return Ok(programs);
        }
        if v.len() != 1 || f.len() != 1 {
            return Err(Diagnostic::error(
                shadercheck::diag::Code::InputPair,
                "give one shader, one vertex (.vert) and one fragment (.frag) shader, or program names",
                Location::file(
                    files
                        .iter()
                        .map(|s| s.display().to_string())
                        .collect::<Vec<_>>()
                        .join(" "),
                ),
            ));
        }
        for p in [v[0], f[0]] {
            if !p.is_file() {
                return Err(Diagnostic::error(
                    shadercheck::diag::Code::InputMissing,
                    "no such file",
                    Location::file(p.display().to_string()),
                ));
            }
        }
        let name = format!("{} + {}", v[0].display(), f[0].display());
        programs.push(Program::build(
            &name,
            v[0].as_ref(),
            f[0].as_ref(),
            &Default::default(),
            opts,
        ));
    }
    Ok(programs)
}

/// The programs of a folder without a manifest: its shaders paired by
/// file name as `translate` pairs them, the others each alone.
fn unmanaged(dir: &Path, opts: &PortOptions) -> Result<Vec<Program>, Diagnostic> {
    let jobs = shadercheck::jobs::collect(&[dir.to_path_buf()])?;
    let pairs = shadercheck::jobs::pairs(&jobs);
    let mut out = Vec::new();
    for (job, pair) in jobs.iter().zip(&pairs) {
        match pair {
            Some(p) if p.vertex == job.path => out.push(Program::build(
                &p.name,
                &p.vertex,
                &p.fragment,
                &Default::default(),
                opts.clone(),
            )),
            Some(_) => {}
            None => out.push(Program::single(&job.path, job.stage, opts.clone())),
        }
    }
    Ok(out)
}
