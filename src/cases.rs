//! Probe case tables: a TOML file that names a program, a stage, a scene
//! (for the uniforms) and a list of cases, each a value per stage input by
//! name. Run with `shadercheck probe --cases FILE`.
//!
//! ```toml
//! program = "phong-directional"
//! stage = "fragment"
//! scene = "../scenes/sphere-phong-directional.toml"
//! [[case]]
//! "DataIn.normal" = [0.0, 0.0, 1.0]
//! "DataIn.eye" = [0.0, 0.0, 1.0]
//! "DataIn.lightDir" = [1.0, 1.0, 1.0]
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::corpus::{parse_toml, Manifest};
use crate::diag::{Diagnostic, Location};
use crate::gpu::Gpu;
use crate::port::PortedVar;
use crate::probe::{self, Case};
use crate::scene::values::SceneValues;
use crate::source::SourceFile;
use crate::Stage;

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CaseTable {
    pub program: toml::Spanned<String>,
    /// The manifest that names the program (relative to this file); default:
    /// the scene's `manifest`, else the command's `--manifest`.
    #[serde(default)]
    pub manifest: Option<String>,
    pub stage: Stage,
    /// Scene whose matrices, lights and material fill the uniforms (relative to this file).
    pub scene: String,
    #[serde(default, rename = "case")]
    pub cases: Vec<BTreeMap<String, Vec<f32>>>,
}

/// One probed case: the inputs and what the stage produced.
#[derive(Debug, Clone, Serialize)]
pub struct ProbeRow {
    pub inputs: BTreeMap<String, Vec<f32>>,
    /// Output name to value (`None`: the vertex probe's point was clipped).
    pub outputs: BTreeMap<String, Option<Vec<f32>>>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ProbeReport {
    pub program: String,
    pub stage: Stage,
    pub adapter: crate::gpu::AdapterSummary,
    pub rows: Vec<ProbeRow>,
}

impl CaseTable {
    pub fn load(path: &Path) -> Result<(CaseTable, SourceFile), Diagnostic> {
        let src = SourceFile::read(path).map_err(|e| {
            Diagnostic::error(
                crate::diag::Code::ProbeIo,
                e,
                Location::file(path.display().to_string()),
            )
        })?;
        let t: CaseTable = parse_toml(&src, crate::diag::Code::ProbeParse)?;
        if t.cases.is_empty() {
            return Err(Diagnostic::error(
                crate::diag::Code::ProbeCase,
                "the table has no `[[case]]`: nothing to probe",
                Location::file(src.name()),
            ));
        }
        Ok((t, src))
    }
}

/// The cases of a table as value lists in the order of `vars`; every input
/// must be given, with its component count.
fn order(table: &CaseTable, vars: &[PortedVar], file: &str) -> Result<Vec<Case>, Diagnostic> {
    let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    table
        .cases
        .iter()
        .enumerate()
        .map(|(i, c)| {
            if let Some(extra) = c.keys().find(|k| !names.contains(&k.as_str())) {
                return Err(Diagnostic::error(
                    crate::diag::Code::ProbeCase,
                    format!(
                        "case[{i}]: `{extra}` is not an input of the {} shader (inputs: {})",
                        table.stage.name(),
                        names.join(", ")
                    ),
                    Location::file(file.to_string()),
                ));
            }
            vars.iter()
                .map(|v| match c.get(&v.name) {
                    Some(x) => match v.ty.count_mismatch(x.len()) {
                        None => Ok(x.clone()),
                        Some(why) => Err(format!("case[{i}].\"{}\" {why}", v.name)),
                    },
                    None => Err(format!("case[{i}] gives no value for input `{}`", v.name)),
                })
                .collect::<Result<Case, String>>()
                .map_err(|e| {
                    Diagnostic::error(
                        crate::diag::Code::ProbeCase,
                        e,
                        Location::file(file.to_string()),
                    )
                })
        })
        .collect()
}

/// Runs a case table on the GPU.
pub fn run(gpu: &Gpu, path: &Path, manifest: &Path) -> Result<ProbeReport, Vec<Diagnostic>> {
    let (table, src) = CaseTable::load(path).map_err(|d| vec![d])?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let scene_path: PathBuf = dir.join(&table.scene);
    let scene = crate::scene::Scene::load(&scene_path).map_err(|d| vec![d])?;
    // The table's manifest, else the scene's (as `render` reads it), else
    // the command's.
    let manifest = match (&table.manifest, &scene.manifest) {
        (Some(m), _) => dir.join(m),
        (None, Some(_)) => crate::render::scene_manifest(&scene, &scene_path),
        (None, None) => manifest.to_path_buf(),
    };
    let m = Manifest::load(&manifest).map_err(|d| vec![d])?;
    let name = table.program.get_ref();
    if m.program(name).is_none() {
        return Err(vec![crate::program::unknown_program(
            &m,
            &manifest,
            name,
            crate::diag::Code::ProbeProgram,
            Location::new(&src, table.program.span()),
        )]);
    }
    let program = crate::program::ready_program(&m, name, Default::default())?;
    let values = SceneValues::of(&scene);
    let unknown = program.unknown_uniforms(&scene.uniforms, &scene_path);
    if !unknown.is_empty() {
        return Err(unknown);
    }
    let uniforms = program.uniforms(Some(&values), &scene.uniforms)?;
    let stage = match table.stage {
        Stage::Vertex => &program.vertex,
        Stage::Fragment => &program.fragment,
    };
    let file = path.display().to_string();
    let cases = order(&table, &stage.reflection.inputs, &file).map_err(|d| vec![d])?;
    let gpu_err = |e: crate::gpu::GpuError| {
        vec![Diagnostic::error(
            crate::diag::Code::GpuProbe,
            e.to_string(),
            Location::file(file.clone()),
        )]
    };
    let outputs: Vec<(String, Vec<Option<Vec<f32>>>)> = match table.stage {
        Stage::Fragment => {
            let r = probe::probe_fragment(
                gpu,
                &stage.translation.module,
                &stage.reflection.inputs,
                &uniforms,
                &cases,
                None,
            )
            .map_err(gpu_err)?;
            let name = stage
                .reflection
                .outputs
                .first()
                .map_or("color".to_string(), |o| o.name.clone());
            vec![(name, r.into_iter().map(|p| Some(p.to_vec())).collect())]
        }
        Stage::Vertex => {
            let r = probe::probe_vertex(
                gpu,
                &stage.translation.module,
                &stage.reflection.inputs,
                &stage.reflection.outputs,
                &uniforms,
                &cases,
                None,
            )
            .map_err(gpu_err)?;
            stage
                .reflection
                .outputs
                .iter()
                .zip(r)
                .map(|(o, vals)| {
                    let n = o.ty.components();
                    (
                        o.name.clone(),
                        vals.into_iter()
                            .map(|v| v.map(|p| p[..n].to_vec()))
                            .collect(),
                    )
                })
                .collect()
        }
    };
    let rows = table
        .cases
        .iter()
        .enumerate()
        .map(|(i, c)| ProbeRow {
            inputs: c.clone(),
            outputs: outputs
                .iter()
                .map(|(n, v)| (n.clone(), v[i].clone()))
                .collect(),
        })
        .collect();
    Ok(ProbeReport {
        program: table.program.into_inner(),
        stage: table.stage,
        adapter: gpu.adapter.clone(),
        rows,
    })
}
