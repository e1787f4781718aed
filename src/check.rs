//! `check`: a scene's program ported, translated and layout-checked, drawn
//! on the GPU, evaluated by the CPU reference, and compared pixel by pixel.
//! The verdict of each (program, scene) is plain data; printing lives in
//! `report`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::compare::{self, Comparison, ErrorStats, PixelCounts, WorstPixel};
use crate::corpus::Manifest;
use crate::diag::{Diagnostic, Location};
use crate::gpu::{AdapterSummary, Gpu};
use crate::reference::{Profile, Reference};
use crate::render::{self, Faults};
use crate::scene::effects::Effects;
use crate::scene::Scene;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Pass,
    Fail,
    /// Failed exactly as the manifest expects (a defective listing).
    Expected,
    /// No oracle could judge it (a program without a lighting model):
    /// never a pass.
    Unchecked,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Timings {
    /// Render and readback of the frame (device and pipeline creation excluded).
    pub gpu: f64,
    /// The CPU reference of the same frame (set-up, and its share of the
    /// streamed band pass).
    pub reference: f64,
    /// The comparison's share of the streamed band pass.
    pub compare: f64,
}

/// The result of one (program, scene).
#[derive(Debug, Clone, Serialize)]
pub struct CheckResult {
    /// The result's name among the results of a run: its folder under the
    /// output folder and its anchor in the report (letters, digits, `.`,
    /// `_` and `-` only; see [`result_ids`]).
    pub id: String,
    pub scene: String,
    pub program: String,
    /// The program's section of the notes and title, from the manifest.
    pub title: String,
    pub verdict: Verdict,
    pub effects: Vec<String>,
    pub size: [u32; 2],
    pub triangles: usize,
    pub pixels: PixelCounts,
    pub error: ErrorStats,
    pub worst: Vec<WorstPixel>,
    pub ulp_histogram: Vec<(String, u64)>,
    pub timings_ms: Timings,
    /// Image name (`gpu`, `reference`, `heatmap`, `mask`) to path.
    pub images: BTreeMap<String, String>,
    pub diagnostics: Vec<Diagnostic>,
    /// The program's uniform layouts and stage interface.
    pub layout: Option<crate::layout::ProgramLayout>,
    /// The images and per-pixel table, until `report` writes them.
    #[serde(skip)]
    pub artifacts: Option<compare::Images>,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct Summary {
    pub results: usize,
    pub passed: usize,
    pub failed: usize,
    pub expected: usize,
    pub unchecked: usize,
    pub mismatched_pixels: u64,
    pub adapter: Option<AdapterSummary>,
    pub profile: Option<Profile>,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct CheckReport {
    pub results: Vec<CheckResult>,
    pub summary: Summary,
}

impl CheckReport {
    pub fn new(results: Vec<CheckResult>, gpu: &Gpu) -> Self {
        let count = |v: Verdict| results.iter().filter(|r| r.verdict == v).count();
        let summary = Summary {
            results: results.len(),
            passed: count(Verdict::Pass),
            failed: count(Verdict::Fail),
            expected: count(Verdict::Expected),
            unchecked: count(Verdict::Unchecked),
            mismatched_pixels: results.iter().map(|r| r.pixels.mismatched).sum(),
            adapter: Some(gpu.adapter.clone()),
            profile: Some(Profile::for_adapter(&gpu.adapter.name)),
        };
        Self { results, summary }
    }

    pub fn ok(&self) -> bool {
        self.summary.failed == 0 && self.summary.unchecked == 0
    }
}

/// Options of a run.
#[derive(Debug, Clone, Default)]
pub struct Options {
    pub worst: usize,
    /// Make the images (GPU, reference, heatmap, mask) and the per-pixel
    /// table, for `report` to write.
    pub images: bool,
    pub faults: Faults,
    /// Check every scene with this program of its manifest instead of the
    /// one it names (a variant with the same lighting model).
    pub program: Option<String>,
}

/// The scene files of the targets: scene files as given, a program name
/// as every scene of `scenes_dir` that names it; none: every scene.
pub fn scene_files(targets: &[String], scenes_dir: &Path) -> Result<Vec<PathBuf>, Diagnostic> {
    let all = || -> Result<Vec<PathBuf>, Diagnostic> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(scenes_dir)
            .map_err(|e| {
                Diagnostic::error(
                    crate::diag::Code::InputIo,
                    format!("cannot read: {e}"),
                    Location::file(scenes_dir.display().to_string()),
                )
            })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        v.sort();
        Ok(v)
    };
    if targets.is_empty() {
        return all();
    }
    let mut out = Vec::new();
    for t in targets {
        let path = Path::new(t);
        if t.ends_with(".toml") || path.is_file() {
            if !path.is_file() {
                return Err(Diagnostic::error(
                    crate::diag::Code::InputMissing,
                    "no such scene file",
                    Location::file(t.clone()),
                ));
            }
            out.push(path.to_path_buf());
            continue;
        }
        let mut found = Vec::new();
        for s in all()? {
            if Scene::load(&s).is_ok_and(|sc| sc.program.get_ref() == t) {
                found.push(s);
            }
        }
        if found.is_empty() {
            return Err(Diagnostic::error(
                crate::diag::Code::InputProgram,
                format!(
                    "no scene of `{}` names a program `{t}`",
                    scenes_dir.display()
                ),
                Location::file(t.clone()),
            ));
        }
        out.extend(found);
    }
    Ok(out)
}

impl CheckResult {
    /// A result not yet judged (a failure until the comparison says otherwise).
    fn new(path: &Path, spec: &crate::corpus::ProgramSpec, size: [u32; 2]) -> Self {
        CheckResult {
            id: result_ids(&[path.to_path_buf()]).remove(0),
            scene: path.display().to_string(),
            program: spec.name.clone(),
            title: spec.heading(),
            verdict: Verdict::Fail,
            effects: Vec::new(),
            size,
            triangles: 0,
            pixels: PixelCounts::default(),
            error: ErrorStats::default(),
            worst: Vec::new(),
            ulp_histogram: Vec::new(),
            timings_ms: Timings::default(),
            images: BTreeMap::new(),
            diagnostics: Vec::new(),
            layout: None,
            artifacts: None,
        }
    }
}

/// The ids of the results of these scenes, one each and all different:
/// each path relative to the folder they all lie in, without `.toml`,
/// with every character but letters, digits, `.`, `_` and `-` made `_`
/// (`/` too) and no leading `.` (so an id is one plain file name: never
/// `..`, never a URL); a repeated id gets `-2`, `-3`, ... in order.
pub fn result_ids(scenes: &[PathBuf]) -> Vec<String> {
    let absolute: Vec<PathBuf> = scenes
        .iter()
        .map(|p| std::path::absolute(p).unwrap_or_else(|_| p.clone()))
        .collect();
    let dirs = absolute.iter().map(|p| p.parent().unwrap_or(Path::new("")));
    let root = dirs
        .reduce(|a, b| {
            let mut r = a;
            while !b.starts_with(r) {
                r = r.parent().unwrap_or(Path::new(""));
            }
            r
        })
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let mut seen: Vec<String> = Vec::new();
    absolute
        .iter()
        .map(|p| {
            let rel = p.strip_prefix(&root).unwrap_or(p);
            let rel = rel.to_string_lossy();
            let rel = rel.strip_suffix(".toml").unwrap_or(&rel);
            let mut id: String = rel
                .chars()
                .map(|c| match c {
                    'a'..='z' | 'A'..='Z' | '0'..='9' | '.' | '_' | '-' => c,
                    _ => '_',
                })
                .collect();
            if id.is_empty() || id.starts_with('.') {
                id.insert(0, '_');
            }
            let base = id.clone();
            let mut n = 1;
            while seen.contains(&id) {
                n += 1;
                id = format!("{base}-{n}");
            }
            seen.push(id.clone());
            id
        })
        .collect()
}

/// A scene whose program does not port or translate: a failure, or the
/// failure the manifest expects (the scene and manifest parsed, or
/// preparing would have reported bad input).
fn failed_to_prepare(
    path: &Path,
    program: Option<&str>,
    diags: Vec<Diagnostic>,
) -> Result<CheckResult, Vec<Diagnostic>> {
    let scene = Scene::load(path).map_err(|d| vec![d])?;
    let manifest = Manifest::load(&render::scene_manifest(&scene, path)).map_err(|d| vec![d])?;
    let spec = manifest
        .program(program.unwrap_or(scene.program.get_ref()))
        .ok_or_else(|| diags.clone())?;
    let mut result = CheckResult::new(path, spec, [scene.width(), scene.height()]);
    let expected = spec.expect.as_ref().is_some_and(|e| e.is_met_by(&diags));
    result.verdict = if expected {
        Verdict::Expected
    } else {
        Verdict::Fail
    };
    result.diagnostics = diags;
    Ok(result)
}

/// Checks one scene. `Err`: the scene is bad input (diagnostics say why).
pub fn check_scene(gpu: &Gpu, path: &Path, o: &Options) -> Result<CheckResult, Vec<Diagnostic>> {
    let prepared = match render::prepare_as(path, &o.faults, o.program.as_deref()) {
        Ok(p) => p,
        Err(diags) if crate::diag::is_bad_input(&diags) => return Err(diags),
        Err(diags) => return failed_to_prepare(path, o.program.as_deref(), diags),
    };
    let scene = &prepared.scene;
    let spec = &prepared.program.spec;
    let mut result = CheckResult::new(path, spec, [scene.width(), scene.height()]);
    let layout = crate::layout::check_program(
        &spec.name,
        &prepared.program.vertex.reflection,
        &prepared.program.fragment.reflection,
        &spec.varyings,
    );
    result
        .diagnostics
        .extend(layout.diagnostics.iter().filter(|d| d.is_error()).cloned());
    result.layout = Some(layout);
    let Some(model) = &spec.model else {
        result.verdict = Verdict::Unchecked;
        result.diagnostics.push(Diagnostic::new(
            crate::diag::Severity::Note,
            crate::diag::Code::CheckUnverified,
            format!(
                "program `{}` declares no lighting model, so the CPU reference has nothing \
                to compare with",
                spec.name
            ),
            Location::file(path.display().to_string()),
        ));
        return Ok(result);
    };
    let effects = Effects::derive(model, &prepared.scene.material);
    result.effects = effects.names();
    let at_scene = |msg: String| {
        vec![Diagnostic::error(
            crate::diag::Code::CheckReference,
            msg,
            Location::file(path.display().to_string()),
        )]
    };
    let t0 = Instant::now();
    let reference = Reference::new(
        model,
        effects,
        &prepared.values,
        &prepared.mesh,
        (scene.width(), scene.height()),
        scene.image.background,
        Profile::for_adapter(&gpu.adapter.name),
    )
    .map_err(|e| at_scene(e.to_string()))?;
    let reference = match &model.texture {
        None => reference,
        Some(t) => {
            let bound = prepared
                .draw
                .textures
                .iter()
                .find(|d| d.image.sampler == t.sampler);
            match bound {
                Some(d) => reference.with_texture(d.image.clone(), &prepared.mesh.texcoords),
                None => {
                    return Err(at_scene(format!(
                        "the model applies texture `{}`, which the program does not sample",
                        t.sampler
                    )))
                }
            }
        }
    };
    let setup = t0.elapsed();
    result.triangles = reference.triangles();
    gpu.warm(&prepared.draw);
    let t1 = Instant::now();
    let image = match render::render(gpu, &prepared) {
        Ok(i) => i,
        Err(e) => {
            result.diagnostics.push(Diagnostic::error(
                crate::diag::Code::GpuRender,
                e.to_string(),
                Location::file(path.display().to_string()),
            ));
            return Ok(result);
        }
    };
    result.timings_ms.gpu = ms(t1.elapsed());
    let mut cmp = compare::compare(
        &reference,
        &image,
        compare::Options {
            worst: o.worst,
            images: o.images,
        },
    );
    result.timings_ms.reference = ms(setup) + share(&cmp, true);
    result.timings_ms.compare = share(&cmp, false);
    if let Some(d) = unverified(&cmp.pixels, path) {
        result.diagnostics.push(d);
    }
    result.pixels = cmp.pixels;
    result.error = cmp.error;
    result.worst = cmp.worst.clone();
    result.ulp_histogram = cmp.ulp_histogram.clone();
    result.artifacts = cmp.images.take();
    result.verdict = if cmp.passed() && result.diagnostics.is_empty() {
        Verdict::Pass
    } else {
        Verdict::Fail
    };
    Ok(result)
}

/// A frame with covered pixels but none verified (every one unstable)
/// checked nothing: it fails rather than passes (a scene of overflowing
/// values, say).
fn unverified(p: &PixelCounts, scene: &Path) -> Option<Diagnostic> {
    (p.verified == 0 && p.unstable > 0).then(|| {
        Diagnostic::error(
            crate::diag::Code::CheckUnverified,
            format!(
                "nothing was verified: no covered pixel has a stable value to compare, {} \
                are unstable (hard cases, or values beyond f32's range)",
                p.unstable
            ),
            Location::file(scene.display().to_string()),
        )
    })
}

fn ms(d: std::time::Duration) -> f64 {
    (d.as_secs_f64() * 1e5).round() / 1e2
}

/// The wall time of the streamed pass, split by the thread time of each step.
fn share(c: &Comparison, reference: bool) -> f64 {
    let (r, k) = (c.reference_cpu.as_secs_f64(), c.compare_cpu.as_secs_f64());
    let part = if reference { r } else { k };
    let total = r + k;
    if total == 0.0 {
        return 0.0;
    }
    ms(c.wall.mul_f64(part / total))
}
