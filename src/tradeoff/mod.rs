//! `tradeoff`: what accuracy costs in time. A sweep of points (shading
//! frequency, tessellation, image size, the reference's own number types
//! and effect sets, the spot's cone test), each drawn on the GPU or
//! evaluated on the CPU, timed, and compared with the ideal image of the
//! scene (`ideal`).

mod builtin;
mod fixed;
mod ideal;
mod measure;
#[cfg(feature = "plot")]
mod plot;
mod sweep;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

pub use fixed::FfPoint;
pub use ideal::Picture;
pub use measure::{pareto, Errors, Peak, Timing};
#[cfg(feature = "plot")]
pub use plot::plot_svg;
pub use sweep::{
    default_sweep, kebab as sweep_kind, Base, MeshChoice, PointSpec, RefKind, Subject,
};

use crate::corpus::Manifest;
use crate::diag::{Code, Diagnostic, Location};
use crate::gpu::{AdapterSummary, Gpu};
use crate::reference::{Profile, Reference};
use crate::render::{self, PreparedScene};
use crate::scene::effects::Effects;

/// What the sweep runs on.
#[derive(Debug, Clone)]
pub struct Options {
    /// Replaces the built-in directional-light base scene.
    pub scene: Option<PathBuf>,
    /// The manifest the built-in scenes' programs come from; `None`: the
    /// corpus built into the binary.
    pub manifest: Option<PathBuf>,
    /// Timed runs per point (after warm-up runs).
    pub runs: usize,
    /// Also the fixed-function group: generated programs against the
    /// übershader.
    pub fixed_function: bool,
}

/// One measured point.
#[derive(Debug, Clone, Serialize)]
pub struct PointResult {
    #[serde(flatten)]
    pub spec: PointSpec,
    pub triangles: usize,
    /// GPU time per frame (GPU points): the render pass by timestamp
    /// queries where the device has them, else `wall_ms`.
    pub gpu_ms: Option<Timing>,
    /// Wall time of render and readback (GPU points).
    pub wall_ms: Option<Timing>,
    /// The reference's time for the same frame (set-up and evaluation).
    pub reference_ms: Timing,
    /// The point's image (the GPU's, or the reference's own) against the
    /// ideal image.
    pub error: Errors,
    /// Not beaten in both GPU time and p99 error by another GPU point of
    /// its group.
    pub pareto: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct TradeoffReport {
    pub adapter: AdapterSummary,
    /// How GPU time is measured.
    pub timer: &'static str,
    pub points: Vec<PointResult>,
    /// The fixed-function group ([`FfPoint`]).
    pub fixed_function: Vec<FfPoint>,
    /// Plain-words answers computed from the points.
    pub findings: Vec<String>,
}

/// The derived scene of a point: the base with its program, mesh and size
/// replaced, pointed at its manifest, written to `dir`.
fn scene_file(
    base: &str,
    base_dir: Option<&Path>,
    manifest: &Path,
    p: &PointSpec,
    program: &str,
    dir: &Path,
) -> Result<PathBuf, Diagnostic> {
    let bad =
        |e: String| Diagnostic::error(Code::SceneParse, e, Location::file("tradeoff base scene"));
    let mut t: toml::Table = base
        .parse()
        .map_err(|e: toml::de::Error| bad(e.to_string()))?;
    t.insert("program".into(), program.into());
    // A `--scene` keeps its own manifest (relative to its folder).
    let manifest = match (t.get("manifest").and_then(|m| m.as_str()), base_dir) {
        (Some(m), Some(d)) => d.join(m),
        _ => manifest.to_path_buf(),
    };
    let manifest = std::fs::canonicalize(&manifest).unwrap_or(manifest);
    t.insert("manifest".into(), manifest.display().to_string().into());
    let image = t
        .entry("image")
        .or_insert_with(|| toml::Table::new().into())
        .as_table_mut()
        .ok_or_else(|| bad("`image` is not a table".into()))?;
    image.insert("width".into(), i64::from(p.size).into());
    image.insert("height".into(), i64::from(p.size).into());
    let mut mesh = toml::Table::new();
    match p.mesh {
        MeshChoice::Sphere { segments } => {
            let radius = t
                .get("mesh")
                .and_then(|m| m.get("radius"))
                .and_then(|r| r.as_float())
                .unwrap_or(1.0);
            mesh.insert("kind".into(), "sphere".into());
            mesh.insert("radius".into(), radius.into());
            mesh.insert("segments".into(), i64::from(segments).into());
            mesh.insert("rings".into(), i64::from((segments / 2).max(2)).into());
        }
        MeshChoice::Teapot { tessellation } => {
            mesh.insert("kind".into(), "teapot".into());
            mesh.insert("tessellation".into(), i64::from(tessellation).into());
        }
    }
    t.insert("mesh".into(), mesh.into());
    let path = dir.join(format!(
        "{}.toml",
        p.label.replace([' ', '(', ')', '/'], "_")
    ));
    std::fs::write(&path, toml::to_string(&t).map_err(|e| bad(e.to_string()))?).map_err(|e| {
        Diagnostic::error(
            Code::OutputIo,
            format!("cannot write: {e}"),
            Location::file(path.display().to_string()),
        )
    })?;
    Ok(path)
}

/// A scene's text with its material's specular colour set to zero.
fn matte(scene: &str) -> String {
    let mut t: toml::Table = scene.parse().expect("the built-in scenes parse");
    if let Some(m) = t.get_mut("material").and_then(|m| m.as_table_mut()) {
        let zero: Vec<toml::Value> = [0.0, 0.0, 0.0, 0.0].iter().map(|x| (*x).into()).collect();
        m.insert("specular".into(), zero.into());
    }
    toml::to_string(&t).expect("a table serialises")
}

/// The radius of a prepared scene's sphere (the ideal is ray-cast).
fn sphere_radius(p: &PreparedScene) -> Option<f64> {
    match p.scene.mesh {
        crate::scene::MeshSpec::Sphere { radius, .. } => Some(radius),
        _ => None,
    }
}

struct Runner<'a> {
    gpu: &'a Gpu,
    opts: &'a Options,
    /// `--manifest`, or the built-in corpus written into `dir`.
    manifest: PathBuf,
    user_base: Option<(String, PathBuf)>,
    dir: tempfile::TempDir,
    ideals: HashMap<(Base, u32, u32), Picture>,
}

impl Runner<'_> {
    fn base(&self, b: Base) -> (String, Option<&Path>) {
        match (b, &self.user_base) {
            (Base::Directional, Some((text, dir))) => (text.clone(), Some(dir.as_path())),
            (Base::Directional, None) => (sweep::DIRECTIONAL_SCENE.to_string(), None),
            (Base::Spot, _) => (sweep::SPOT_SCENE.to_string(), None),
            (Base::Teapot, _) => (sweep::TEAPOT_SCENE.to_string(), None),
            (Base::Matte, _) => (matte(sweep::DIRECTIONAL_SCENE), None),
        }
    }

    fn prepare(&self, p: &PointSpec, program: &str) -> Result<PreparedScene, Vec<Diagnostic>> {
        let (text, dir) = self.base(p.base);
        let path = scene_file(&text, dir, &self.manifest, p, program, self.dir.path())
            .map_err(|d| vec![d])?;
        render::prepare(&path)
    }

    /// The ideal image of a point's scene (cached per base, mesh kind, size).
    fn ideal(
        &mut self,
        p: &PointSpec,
        prepared: &PreparedScene,
    ) -> Result<Picture, Vec<Diagnostic>> {
        let fine = match p.mesh {
            MeshChoice::Sphere { .. } => 0,
            MeshChoice::Teapot { .. } => sweep::TEAPOT_IDEAL,
        };
        let key = (p.base, fine, p.size);
        if let Some(i) = self.ideals.get(&key) {
            return Ok(i.clone());
        }
        let model = prepared
            .program
            .spec
            .model_or_error(Location::file(prepared.path.display().to_string()))
            .map_err(|d| vec![d])?;
        let fx = Effects::derive(model, &prepared.scene.material);
        let at = |e: crate::reference::RefError| {
            vec![Diagnostic::error(
                Code::CheckReference,
                e.to_string(),
                Location::file(prepared.path.display().to_string()),
            )]
        };
        let size = (p.size, p.size);
        let img = match sphere_radius(prepared) {
            Some(r) if fine == 0 => ideal::sphere(&fx, &prepared.values, r, size).map_err(at)?,
            _ => {
                let mesh = crate::scene::mesh::teapot(sweep::TEAPOT_IDEAL);
                ideal::fine_mesh(model, &fx, &prepared.values, &mesh, size).map_err(at)?
            }
        };
        self.ideals.insert(key, img.clone());
        Ok(img)
    }

    fn reference_time(
        &self,
        prepared: &PreparedScene,
        kind: RefKind,
    ) -> Result<(Timing, Picture), Vec<Diagnostic>> {
        let model = prepared
            .program
            .spec
            .model_or_error(Location::file(prepared.path.display().to_string()))
            .map_err(|d| vec![d])?;
        let scene_fx = Effects::derive(model, &prepared.scene.material);
        let size = (prepared.scene.width(), prepared.scene.height());
        let clear = prepared.scene.image.background;
        let profile = Profile::for_adapter(&self.gpu.adapter.name);
        let values = &prepared.values;
        let mesh = &prepared.mesh;
        let at = |e: crate::reference::RefError| {
            vec![Diagnostic::error(
                Code::CheckReference,
                e.to_string(),
                Location::file(prepared.path.display().to_string()),
            )]
        };
        let runs = self.opts.runs;
        macro_rules! timed {
            ($n:ty, $fx:expr) => {{
                let fx = $fx;
                // Set-up and evaluation, as `check` pays them per frame.
                Reference::<$n>::build(model, fx.clone(), values, mesh, size, clear, profile)
                    .map_err(at)?;
                let (t, r) = measure::time(1, runs, || {
                    let r = Reference::<$n>::build(
                        model,
                        fx.clone(),
                        values,
                        mesh,
                        size,
                        clear,
                        profile,
                    )
                    .expect("built once above");
                    r.evaluate();
                    r
                });
                (t, ideal::picture(&r))
            }};
        }
        Ok(match kind {
            RefKind::Bounded => timed!(crate::reference::Bounded, scene_fx),
            RefKind::BoundedFull => timed!(crate::reference::Bounded, Effects::full(model)),
            RefKind::F64 => timed!(f64, scene_fx),
            RefKind::F32 => timed!(f32, scene_fx),
        })
    }

    fn point(&mut self, p: &PointSpec) -> Result<PointResult, Vec<Diagnostic>> {
        let program = match &p.subject {
            Subject::Gpu { program } => program.clone(),
            Subject::Reference { .. } => sweep::PHONG.to_string(),
        };
        let prepared = self.prepare(p, &program)?;
        let ideal = self.ideal(p, &prepared)?;
        let triangles = prepared.mesh.indices.len() / 3;
        let (gpu_ms, error, reference_ms) = match &p.subject {
            Subject::Gpu { .. } => {
                self.gpu.warm(&prepared.draw);
                let gpu_err = |e: crate::gpu::GpuError| {
                    vec![Diagnostic::error(
                        Code::GpuRender,
                        e.to_string(),
                        Location::file(prepared.path.display().to_string()),
                    )]
                };
                render::render(self.gpu, &prepared).map_err(gpu_err)?;
                let mut stamps = Vec::new();
                let (wall, img) = measure::time(0, self.opts.runs, || {
                    let img = render::render(self.gpu, &prepared);
                    if let Ok(i) = &img {
                        stamps.extend(i.gpu_ms);
                    }
                    img
                });
                let img = img.map_err(gpu_err)?;
                let pass = (stamps.len() == wall.runs).then(|| Timing::of(stamps));
                let got = measure::gpu_picture(&img, prepared.scene.image.background);
                let (rt, _) = self.reference_time(&prepared, RefKind::Bounded)?;
                let times = (pass.unwrap_or(wall), wall);
                (Some(times), measure::errors(&got, &ideal, p.size), rt)
            }
            Subject::Reference { reference } => {
                let (rt, img) = self.reference_time(&prepared, *reference)?;
                (None, measure::errors(&img, &ideal, p.size), rt)
            }
        };
        Ok(PointResult {
            spec: p.clone(),
            triangles,
            gpu_ms: gpu_ms.map(|t| t.0),
            wall_ms: gpu_ms.map(|t| t.1),
            reference_ms,
            error,
            pareto: false,
        })
    }
}

/// Runs a sweep; `starting` is called as each point starts (progress).
pub fn run(
    gpu: &Gpu,
    points: &[PointSpec],
    opts: &Options,
    mut starting: impl FnMut(&PointSpec),
) -> Result<TradeoffReport, Vec<Diagnostic>> {
    let user_base = match &opts.scene {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| {
                vec![Diagnostic::error(
                    Code::SceneIo,
                    format!("cannot read: {e}"),
                    Location::file(path.display().to_string()),
                )]
            })?;
            // Loaded once as a scene, for its errors at their lines.
            crate::scene::Scene::load(path).map_err(|d| vec![d])?;
            let dir = path
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new("."))
                .to_path_buf();
            Some((text, dir))
        }
        None => None,
    };
    let dir = tempfile::tempdir().map_err(|e| {
        vec![Diagnostic::error(
            Code::OutputIo,
            format!("cannot create a temporary folder: {e}"),
            Location::file("."),
        )]
    })?;
    let manifest = match &opts.manifest {
        Some(m) => m.clone(),
        None => builtin::write(&dir.path().join("corpus")).map_err(|e| {
            vec![Diagnostic::error(
                Code::OutputIo,
                format!("cannot write the built-in corpus: {e}"),
                Location::file(dir.path().display().to_string()),
            )]
        })?,
    };
    if user_base.is_none() {
        Manifest::load(&manifest).map_err(|d| vec![d])?;
    }
    let mut runner = Runner {
        gpu,
        opts,
        manifest,
        user_base,
        dir,
        ideals: HashMap::new(),
    };
    let mut results = Vec::with_capacity(points.len());
    for p in points {
        starting(p);
        results.push(runner.point(p)?);
    }
    mark_pareto(&mut results);
    let ff = if opts.fixed_function {
        fixed::run(gpu, runner.dir.path(), opts.runs)?
    } else {
        Vec::new()
    };
    let mut findings = findings(&results);
    findings.extend(fixed_findings(&ff));
    Ok(TradeoffReport {
        adapter: gpu.adapter.clone(),
        timer: if gpu.timestamps() {
            "the render pass, by timestamp queries (median of the timed runs)"
        } else {
            "wall time of render and readback (median of the timed runs): no timestamp queries"
        },
        points: results,
        fixed_function: ff,
        findings,
    })
}

/// Marks, per group, the GPU points no other GPU point of the group beats
/// in both time and 99th-percentile error (the max is a silhouette or a
/// cone border pixel, where a tessellation moves an edge by a pixel).
fn mark_pareto(results: &mut [PointResult]) {
    let groups: Vec<&'static str> = results.iter().map(|r| r.spec.group).collect();
    for g in groups {
        let idx: Vec<usize> = (0..results.len())
            .filter(|&i| results[i].spec.group == g && results[i].gpu_ms.is_some())
            .collect();
        let pts: Vec<(f64, f64)> = idx
            .iter()
            .map(|&i| {
                (
                    results[i].gpu_ms.map_or(0.0, |t| t.median),
                    results[i].error.p99,
                )
            })
            .collect();
        for k in pareto(&pts) {
            results[idx[k]].pareto = true;
        }
    }
}

/// Per state, the generated program's time and size against the
/// übershader's.
fn fixed_findings(ff: &[FfPoint]) -> Vec<String> {
    ff.chunks(2)
        .filter_map(|pair| {
            let [generated, uber] = pair else { return None };
            let total = |p: &FfPoint| p.expressions[0] + p.expressions[1];
            Some(format!(
                "fixed function, {}: the generated program {:.2} ms and {} IR expressions, \
                 the übershader {:.2} ms ({:.2}x) and {} (frames {} apart at most)",
                generated.scene,
                generated.gpu_ms.median,
                total(generated),
                uber.gpu_ms.median,
                uber.gpu_ms.median / generated.gpu_ms.median,
                total(uber),
                format_args!("{:.1e}", uber.max_diff),
            ))
        })
        .collect()
}

/// One 8-bit step: what a display shows.
const STEP: f64 = 1.0 / 255.0;

fn findings(rs: &[PointResult]) -> Vec<String> {
    let mut out = Vec::new();
    let of = |group: &str, program: &str| -> Vec<&PointResult> {
        rs.iter()
            .filter(|r| {
                r.spec.group == group
                    && r.spec.subject
                        == Subject::Gpu {
                            program: program.to_string(),
                        }
            })
            .collect()
    };
    for p in [sweep::FLAT, sweep::GOURAUD, sweep::PHONG] {
        let pts = of("shading x tessellation", p);
        if pts.is_empty() {
            continue;
        }
        let first = |ok: &dyn Fn(&Errors) -> bool| pts.iter().find(|r| ok(&r.error)).copied();
        let say = |what: &str, r: Option<&PointResult>| match r {
            Some(r) => format!(
                "{what} under one 8-bit step (1/255) from {} ({:.2} ms on the GPU)",
                r.spec.mesh.name(),
                r.gpu_ms.map_or(0.0, |t| t.median)
            ),
            None => format!("{what} never under one 8-bit step in the sweep"),
        };
        let peak = first(&|e: &Errors| e.peak_error.abs() < STEP);
        let p99 = first(&|e: &Errors| e.p99 < STEP);
        out.push(format!(
            "{p}: highlight peak error {}; 99th-percentile error {}",
            say("", peak).trim_start(),
            say("", p99).trim_start()
        ));
    }
    let g = of("shading x tessellation", sweep::GOURAUD);
    let ph = of("shading x tessellation", sweep::PHONG);
    if let (Some(a), Some(b)) = (
        g.iter()
            .find(|r| r.spec.mesh == MeshChoice::Sphere { segments: 64 }),
        ph.iter()
            .find(|r| r.spec.mesh == MeshChoice::Sphere { segments: 64 }),
    ) {
        let (ta, tb) = (
            a.gpu_ms.map_or(0.0, |t| t.median),
            b.gpu_ms.map_or(0.0, |t| t.median),
        );
        out.push(format!(
            "per-pixel shading at sphere 64, 512 px: {tb:.3} ms against Gouraud's {ta:.3} ms ({:.2}x), max error {:.4} against {:.4}, highlight peak error {:+.4} against {:+.4}",
            tb / ta.max(1e-9),
            b.error.max,
            a.error.max,
            b.error.peak_error,
            a.error.peak_error
        ));
    }
    let refs: HashMap<RefKind, &PointResult> = rs
        .iter()
        .filter_map(|r| match r.spec.subject {
            Subject::Reference { reference } => Some((reference, r)),
            _ => None,
        })
        .collect();
    if let (Some(b), Some(f)) = (refs.get(&RefKind::Bounded), refs.get(&RefKind::F64)) {
        out.push(format!(
            "the error bound costs the reference {:.2}x: {:.2} ms with it, {:.2} ms plain f64 (same image: max difference to the ideal {:.2e} and {:.2e})",
            b.reference_ms.median / f.reference_ms.median.max(1e-9),
            b.reference_ms.median,
            f.reference_ms.median,
            b.error.max,
            f.error.max
        ));
    }
    if let (Some(b), Some(full)) = (refs.get(&RefKind::Bounded), refs.get(&RefKind::BoundedFull)) {
        out.push(format!(
            "evaluating only the scene's effects: {:.2} ms against {:.2} ms for the full model",
            b.reference_ms.median, full.reference_ms.median
        ));
    }
    let spot: Vec<&PointResult> = rs
        .iter()
        .filter(|r| r.spec.group == "spot cutoff")
        .collect();
    if let [a, c] = spot.as_slice() {
        out.push(format!(
            "spot cone test: acos {:.3} ms, max error {:.4}; cosine comparison {:.3} ms, max error {:.4}",
            a.gpu_ms.map_or(0.0, |t| t.median),
            a.error.max,
            c.gpu_ms.map_or(0.0, |t| t.median),
            c.error.max
        ));
    }
    out
}
