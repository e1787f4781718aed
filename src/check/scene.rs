//! One scene checked: prepared, drawn by the port on wgpu and by the
//! original on OpenGL, evaluated by the reference, and judged.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::compare::{self, Against, Comparison, PixelCounts};
use crate::corpus::Manifest;
use crate::diag::{Code, Diagnostic, Location, Severity};
use crate::gl::Worker;
use crate::gpu::{Gpu, Image};
use crate::reference::{Profile, Reference};
use crate::render::{self, PreparedScene};
use crate::scene::effects::Effects;
use crate::scene::Scene;

#[cfg(feature = "browser")]
use super::browser;
use super::gl::{self as glside, Drawn, GlSide};
use super::program;
use super::{Artifacts, CheckResult, Options, Oracle, Timings, Verdict};

/// How long one GL draw (compile, link, draw, readback) may take before
/// its worker is stopped as hung.
pub const GL_TIME_LIMIT: Duration = Duration::from_secs(60);

/// Checks scenes on one GPU, with OpenGL where it was set up.
pub struct Checker<'g> {
    gpu: &'g Gpu,
    gl: Gl,
    /// The browser's WebGPU, compiling each program's WGSL.
    #[cfg(feature = "browser")]
    browser: Option<crate::browser::Browser>,
}

enum Gl {
    Off,
    Ready(Worker),
    Unavailable(String),
}

impl<'g> Checker<'g> {
    /// A checker with the reference oracle only.
    pub fn new(gpu: &'g Gpu) -> Self {
        Checker {
            gpu,
            gl: Gl::Off,
            #[cfg(feature = "browser")]
            browser: None,
        }
    }

    /// The same checker compiling each program's WGSL with the browser's
    /// WebGPU too: a module it rejects fails the result.
    #[cfg(feature = "browser")]
    pub fn with_browser(mut self, b: crate::browser::Browser) -> Self {
        self.browser = Some(b);
        self
    }

    /// A checker with OpenGL too, drawn by workers that run `exe` with the
    /// hidden worker command (this program's binary). A machine without
    /// EGL or a GL context leaves OpenGL unavailable, saying why.
    pub fn with_gl(gpu: &'g Gpu, exe: PathBuf, limit: Duration) -> Self {
        let gl = match open_worker(exe, limit) {
            Ok(w) => Gl::Ready(w),
            Err(e) => Gl::Unavailable(e.to_string()),
        };
        Checker {
            gl,
            ..Checker::new(gpu)
        }
    }

    /// Why the OpenGL oracle cannot run, where it was set up and cannot.
    pub fn gl_unavailable(&self) -> Option<&str> {
        match &self.gl {
            Gl::Unavailable(why) => Some(why),
            _ => None,
        }
    }

    /// Checks one scene. `Err`: the scene is bad input (diagnostics say
    /// why).
    pub fn check(&mut self, path: &Path, o: &Options) -> Result<CheckResult, Vec<Diagnostic>> {
        let prepared = match render::prepare_as(path, &o.faults, o.program.as_deref()) {
            Ok(p) => p,
            Err(diags) if crate::diag::is_bad_input(&diags) => return Err(diags),
            Err(diags) => return failed_to_prepare(path, o.program.as_deref(), diags),
        };
        let mut result = prepared_result(&prepared);
        #[cfg(feature = "browser")]
        self.compile_in_browser(&prepared, &mut result);
        let has_model = prepared.program.spec.model.is_some();
        let gl_asked = o.oracle.gl() && !matches!(self.gl, Gl::Off);
        self.gpu.warm(&prepared.draw);
        let t = Instant::now();
        let port = match render::render(self.gpu, &prepared) {
            Ok(i) => i,
            Err(e) => {
                result.diagnostics.push(Diagnostic::error(
                    Code::GpuRender,
                    e.to_string(),
                    at(path),
                ));
                return Ok(result);
            }
        };
        result.timings_ms.gpu = ms(t.elapsed());
        let mut gl = if gl_asked {
            self.draw_gl(&prepared, o, &mut result)
        } else {
            None
        };
        if let (Some(g), Some(side)) = (gl.as_mut(), &result.gl) {
            glside::fill_unwritten(g, &port, side.written);
        }
        #[cfg(feature = "browser")]
        let in_browser = self
            .draw_in_browser(&prepared, o, &mut result)
            .map(|drawn| (drawn, port.clone()));
        if has_model {
            judge(self.gpu, &prepared, o, port, gl, &mut result)?;
        } else {
            judge_program(self.gpu, &prepared, o, port, gl, &mut result);
        }
        if o.images {
            let p = &prepared.program;
            let wgsl = [&p.vertex, &p.fragment].map(|s| s.translation.wgsl.as_str());
            if let Some(a) = result.artifacts.as_mut() {
                a.webgpu = crate::gpu::webgpu::describe(&prepared.draw, wgsl).ok();
            }
        }
        #[cfg(feature = "browser")]
        if let Some(((frame, adapter), port)) = in_browser {
            browser::judge(&prepared, o, frame, &port, &adapter, &mut result);
            let away = result
                .browser_frame
                .as_ref()
                .is_some_and(|b| b.pixels.mismatched > 0);
            if away && matches!(result.verdict, Verdict::Pass | Verdict::Unchecked) {
                result.verdict = Verdict::Fail;
            }
        }
        Ok(result)
    }

    /// The scene drawn on the browser's WebGPU, where the run asks for it
    /// and the browser compiled the program: the frame, its draw time and
    /// the adapter's name. A draw WebGPU refuses is an error in `result`;
    /// a browser that fails is said once and not asked again.
    #[cfg(feature = "browser")]
    fn draw_in_browser(
        &mut self,
        p: &PreparedScene,
        o: &Options,
        result: &mut CheckResult,
    ) -> Option<((Image, f64), String)> {
        use crate::browser::Error;
        let rejected = result
            .diagnostics
            .iter()
            .any(|d| d.code == Code::BrowserRejects);
        if !o.oracle.browser() || rejected {
            return None;
        }
        let b = self.browser.as_mut()?;
        let adapter = result.browser.clone().unwrap_or_default();
        match browser::draw(b, p) {
            Ok(drawn) => Some((drawn, adapter)),
            Err(e @ (Error::Device(_) | Error::Unsupported(_))) => {
                result.diagnostics.push(Diagnostic::error(
                    Code::BrowserDraw,
                    format!("the browser did not draw the scene: {e}"),
                    at(&p.path),
                ));
                None
            }
            Err(e) => {
                self.browser_stopped(&e, p, result);
                None
            }
        }
    }

    /// The program's two WGSL modules compiled by the browser: Tint's
    /// messages into the result. A browser that fails (a hang, a crash)
    /// is said once in the result and not asked again.
    #[cfg(feature = "browser")]
    fn compile_in_browser(&mut self, p: &PreparedScene, result: &mut CheckResult) {
        let Some(b) = self.browser.as_mut() else {
            return;
        };
        let stages = [&p.program.vertex, &p.program.fragment];
        let modules = stages.map(|s| s.translation.wgsl.as_str());
        match b.compile(&modules) {
            Ok(messages) => {
                let a = b.adapter().clone();
                for (s, m) in stages.iter().zip(messages) {
                    let file = std::path::PathBuf::from(s.ported.source.name());
                    let d = crate::browser::diagnostics(
                        Some(&s.ported),
                        &s.translation.wgsl,
                        &file,
                        &m,
                        &a,
                    );
                    result.diagnostics.extend(d);
                }
                result.browser = Some(format!("{} ({} {})", a.browser, a.vendor, a.architecture));
            }
            Err(e) => self.browser_stopped(&e, p, result),
        }
    }

    /// A browser that failed (a hang, a crash) is said once in the result
    /// it failed on and not asked again.
    #[cfg(feature = "browser")]
    fn browser_stopped(
        &mut self,
        e: &crate::browser::Error,
        p: &PreparedScene,
        result: &mut CheckResult,
    ) {
        result.diagnostics.push(Diagnostic::new(
            Severity::Warning,
            Code::BrowserUnavailable,
            format!("the browser's WebGPU stopped and no longer judges: {e}"),
            at(&p.path),
        ));
        self.browser = None;
    }

    /// OpenGL's frame of the scene, its side and diagnostics recorded in
    /// `result`; `None` where GL drew nothing.
    fn draw_gl(
        &mut self,
        p: &PreparedScene,
        o: &Options,
        result: &mut CheckResult,
    ) -> Option<Image> {
        let worker = match &mut self.gl {
            Gl::Ready(w) => w,
            // Said once for the run (`gl_unavailable`), unless OpenGL was
            // the only oracle asked for: then each result lacks its judge.
            Gl::Unavailable(why) => {
                if o.oracle == Oracle::Gl {
                    result
                        .diagnostics
                        .push(gl_unavailable(why, &p.path, o.oracle));
                }
                return None;
            }
            Gl::Off => return None,
        };
        match glside::draw(worker, p, &o.faults.port.preprocess) {
            Drawn::Frame {
                side,
                frame,
                ms,
                diagnostics,
            } => {
                result.timings_ms.gl = ms;
                result.diagnostics.extend(diagnostics);
                result.gl = Some(*side);
                frame
            }
            Drawn::Unavailable(why) => {
                result
                    .diagnostics
                    .push(gl_unavailable(&why, &p.path, o.oracle));
                None
            }
            Drawn::Failed(d) => {
                result.diagnostics.extend(d);
                result.gl = Some(GlSide::default());
                None
            }
        }
    }
}

/// Checks one scene with the reference oracle alone.
pub fn check_scene(gpu: &Gpu, path: &Path, o: &Options) -> Result<CheckResult, Vec<Diagnostic>> {
    Checker::new(gpu).check(path, o)
}

/// A GL worker that has answered a 1x1 draw: an `Err` says why this
/// machine cannot make a GL context at all.
pub fn open_worker(exe: PathBuf, limit: Duration) -> Result<Worker, crate::gl::GlError> {
    Worker::new(exe, limit).and_then(probe)
}

fn probe(mut w: Worker) -> Result<Worker, crate::gl::GlError> {
    let d = crate::gl::GlDraw {
        vertex: "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n".into(),
        fragment: "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n".into(),
        width: 1,
        height: 1,
        ..Default::default()
    };
    w.draw(&d).map(|_| w)
}

/// The note (or, where OpenGL was the only oracle asked for, the error)
/// that OpenGL did not judge a scene.
fn gl_unavailable(why: &str, scene: &Path, oracle: Oracle) -> Diagnostic {
    let severity = if oracle == Oracle::Gl {
        Severity::Error
    } else {
        Severity::Note
    };
    Diagnostic::new(
        severity,
        Code::GlUnavailable,
        format!("the OpenGL oracle did not run: {why}"),
        at(scene),
    )
}

/// A result for a prepared scene, its layout checked; a failure until
/// judged.
fn prepared_result(p: &PreparedScene) -> CheckResult {
    let spec = &p.program.spec;
    let mut result = CheckResult::new(&p.path, spec, [p.scene.width(), p.scene.height()]);
    let layout = crate::layout::check_program(
        &spec.name,
        &p.program.vertex.reflection,
        &p.program.fragment.reflection,
        &spec.varyings,
    );
    result
        .diagnostics
        .extend(layout.diagnostics.iter().filter(|d| d.is_error()).cloned());
    result.layout = Some(layout);
    result
}

/// A program whose frame cannot be evaluated: no verdict but `unchecked`
/// (or a failure, where something errs), saying `why`. Where OpenGL drew
/// too, how its frame and the port's differ is information.
fn unchecked(
    result: &mut CheckResult,
    p: &PreparedScene,
    frames: (&Image, Option<Image>),
    why: &str,
) {
    let mut note = format!(
        "program `{}` declares no lighting model, and its stages cannot be evaluated on \
        the CPU: {why}",
        p.program.spec.name
    );
    let (port, gl) = frames;
    let mut artifacts = Artifacts {
        port: Some(port.clone()),
        ..Artifacts::default()
    };
    if let (Some(g), Some(side)) = (gl, result.gl.as_mut()) {
        let d = compare::difference(port, &g, p.scene.image.background);
        note.push_str(&format!(
            "; OpenGL's frame and the port's differ at {} of {} covered pixels, by at \
            most {:.3e} (information, not a verdict)",
            d.differing, d.covered, d.max_abs
        ));
        side.versus_port = Some(d);
        artifacts.gl = Some(g);
    }
    result.artifacts = Some(artifacts);
    result.diagnostics.push(Diagnostic::new(
        Severity::Note,
        Code::CheckUnverified,
        note,
        at(&p.path),
    ));
    result.verdict = if result.diagnostics.iter().any(Diagnostic::is_error) {
        Verdict::Fail
    } else {
        Verdict::Unchecked
    };
}

/// Judges a program without a lighting model by its own stages evaluated
/// on the CPU ([`program`]): the port's frame, and OpenGL's, each within
/// the evaluation's bound of it.
fn judge_program(
    gpu: &Gpu,
    p: &PreparedScene,
    o: &Options,
    port: Image,
    gl: Option<Image>,
    result: &mut CheckResult,
) {
    let t = Instant::now();
    let ev = match program::evaluate(p, Profile::for_adapter(&gpu.adapter.name)) {
        Ok(ev) => ev,
        Err(why) => return unchecked(result, p, (&port, gl), &why),
    };
    result.triangles = ev.reference.triangles();
    let cpu = (&ev.reference, Oracle::Evaluation);
    compare_frames(cpu, t.elapsed(), p, o, port, gl, result);
    let port_away = result.pixels.mismatched > 0;
    let gl_away = result
        .gl
        .as_ref()
        .and_then(|g| g.pixels)
        .is_some_and(|c| c.mismatched > 0);
    let mut note = format!(
        "program `{}` declares no lighting model: its ported stages were evaluated on \
        the CPU (the vertex stage per vertex, the fragment stage per pixel) as the oracle",
        p.program.spec.name
    );
    if port_away {
        note.push_str(
            "; wgpu's frame away from the evaluation points at naga's back end or the \
            Vulkan driver",
        );
    }
    if gl_away {
        note.push_str(
            "; OpenGL's frame away from the evaluation (of the port) means the port \
            changed the meaning, or GL's driver is off",
        );
    }
    let evaluated =
        |msg: String| Diagnostic::new(Severity::Note, Code::CheckEvaluated, msg, at(&p.path));
    result.diagnostics.push(evaluated(note));
    if let Some(why) = ev.fragment.unsupported() {
        // Those pixels are unstable, not compared; a frame of nothing else
        // verified nothing because of that, which is said here instead.
        result
            .diagnostics
            .retain(|d| !(d.code == Code::CheckUnverified && d.is_error()));
        result.diagnostics.push(evaluated(format!(
            "some pixels could not be evaluated, so the frame is not checked: {why}"
        )));
        let clean = !result.diagnostics.iter().any(Diagnostic::is_error);
        result.verdict = if port_away || gl_away || !clean {
            Verdict::Fail
        } else {
            Verdict::Unchecked
        };
    }
}

/// Judges the port's frame (and OpenGL's) against the reference, or,
/// with OpenGL as the only oracle, the port's frame against OpenGL's.
fn judge(
    gpu: &Gpu,
    p: &PreparedScene,
    o: &Options,
    port: Image,
    gl: Option<Image>,
    result: &mut CheckResult,
) -> Result<(), Vec<Diagnostic>> {
    // The quantities the device was given, against the reference's own
    // derivation of them: a fault of the host's would be in both sides.
    if let Err(e) = crate::reference::inputs::verify(&p.scene, &p.values) {
        result
            .diagnostics
            .push(Diagnostic::error(Code::CheckInputs, e, at(&p.path)));
        result.verdict = Verdict::Fail;
        return Ok(());
    }
    let t = Instant::now();
    let reference = reference(p, Profile::for_adapter(&gpu.adapter.name))?;
    let setup = t.elapsed();
    result.triangles = reference.triangles();
    let model = p.program.spec.model.as_ref().expect("judged with a model");
    result.effects = Effects::derive(model, &p.scene.material).names();
    compare_frames(
        (&reference, Oracle::Reference),
        setup,
        p,
        o,
        port,
        gl,
        result,
    );
    Ok(())
}

/// The port's frame (and OpenGL's) judged against `reference` (the CPU
/// oracle `cpu`), set up in `setup`, or, with OpenGL as the only oracle, the port's frame against
/// OpenGL's within the reference's bounds; the verdict into `result`.
fn compare_frames(
    (reference, cpu): (&Reference, Oracle),
    setup: Duration,
    p: &PreparedScene,
    o: &Options,
    port: Image,
    gl: Option<Image>,
    result: &mut CheckResult,
) {
    let mut judged: Vec<(&Image, Against)> = Vec::new();
    if o.oracle.reference() {
        judged.push((&port, Against::Reference));
        result.oracles.push(cpu);
        if let Some(g) = &gl {
            let against = match super::fixed::reordering(p) {
                Some(by) => Against::Widened(by),
                None => Against::Reference,
            };
            judged.push((g, against));
        }
    } else if let Some(g) = &gl {
        judged.push((&port, Against::Frame(g)));
    }
    if gl.is_some() {
        result.oracles.push(Oracle::Gl);
    }
    if judged.is_empty() {
        // OpenGL was the only oracle asked for, and it did not draw: the
        // reason is among the diagnostics.
        return;
    }
    let options = compare::Options {
        worst: o.worst,
        images: o.images,
    };
    let mut cmps = compare::compare_all(reference, &judged, options);
    result.timings_ms.reference = ms(setup) + share(&cmps[0], true);
    result.timings_ms.compare = share(&cmps[0], false);
    if let Some(d) = unverified(&cmps[0].pixels, &p.path) {
        result.diagnostics.push(d);
    }
    let passed = cmps.iter().all(Comparison::passed);
    let gl_cmp = (cmps.len() > 1).then(|| cmps.pop().expect("two comparisons"));
    let mut first = cmps.pop().expect("one comparison a frame");
    if let (Some(side), Some(g)) = (result.gl.as_mut(), &gl) {
        side.versus_port = Some(compare::difference(&port, g, p.scene.image.background));
        if let Some(c) = gl_cmp {
            side.pixels = Some(c.pixels);
            side.error = Some(c.error);
            side.worst = c.worst;
        }
    }
    result.pixels = first.pixels;
    result.error = first.error;
    result.worst = std::mem::take(&mut first.worst);
    result.ulp_histogram = std::mem::take(&mut first.ulp_histogram);
    result.artifacts = Some(Artifacts {
        comparison: first.images.take(),
        port: None,
        gl,
        browser: None,
        webgpu: None,
    });
    let clean = !result.diagnostics.iter().any(Diagnostic::is_error);
    result.verdict = if passed && clean {
        Verdict::Pass
    } else {
        Verdict::Fail
    };
}

/// The reference of a prepared scene for a device of `profile`, textured
/// where its model is.
pub fn reference(p: &PreparedScene, profile: Profile) -> Result<Reference, Vec<Diagnostic>> {
    let model = p.program.spec.model.as_ref().expect("a model");
    let at_scene = |msg: String| vec![Diagnostic::error(Code::CheckReference, msg, at(&p.path))];
    let values = crate::scene::overrides::apply(&p.values, &p.program.sources, &p.scene.uniforms)
        .map_err(|e| at_scene(format!("[uniforms]: {e}")))?;
    let reference = Reference::new(
        model,
        Effects::derive(model, &values.material),
        &values,
        &p.mesh,
        (p.scene.width(), p.scene.height()),
        p.scene.image.background,
        profile,
    )
    .map_err(|e| at_scene(e.to_string()))?;
    let Some(t) = &model.texture else {
        return Ok(reference);
    };
    match p
        .draw
        .textures
        .iter()
        .find(|d| d.image.sampler == t.sampler)
    {
        Some(d) => Ok(reference.with_texture(d.image.clone(), &p.mesh.texcoords)),
        None => Err(at_scene(format!(
            "the model applies texture `{}`, which the program does not sample",
            t.sampler
        ))),
    }
}

impl CheckResult {
    /// A result not yet judged (a failure until the comparison says otherwise).
    fn new(path: &Path, spec: &crate::corpus::ProgramSpec, size: [u32; 2]) -> Self {
        CheckResult {
            id: super::result_ids(&[path.to_path_buf()]).remove(0),
            scene: path.display().to_string(),
            program: spec.name.clone(),
            title: spec.heading(),
            verdict: Verdict::Fail,
            oracles: Vec::new(),
            effects: Vec::new(),
            size,
            triangles: 0,
            pixels: PixelCounts::default(),
            error: Default::default(),
            worst: Vec::new(),
            ulp_histogram: Vec::new(),
            gl: None,
            browser: None,
            browser_frame: None,
            timings_ms: Timings::default(),
            images: BTreeMap::new(),
            diagnostics: Vec::new(),
            layout: None,
            artifacts: None,
        }
    }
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
    if scene.fixed_function.is_some() {
        // A generated program that fails is this tool's fault: no
        // manifest can expect it.
        return Err(diags);
    }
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

/// A frame with covered pixels but none verified (every one unstable)
/// checked nothing: it fails rather than passes (a scene of overflowing
/// values, say).
fn unverified(p: &PixelCounts, scene: &Path) -> Option<Diagnostic> {
    (p.verified == 0 && p.unstable > 0).then(|| {
        Diagnostic::error(
            Code::CheckUnverified,
            format!(
                "nothing was verified: no covered pixel has a stable value to compare, {} \
                are unstable (hard cases, or values beyond f32's range)",
                p.unstable
            ),
            at(scene),
        )
    })
}

pub(super) fn at(path: &Path) -> Location {
    Location::file(path.display().to_string())
}

pub(super) fn ms(d: Duration) -> f64 {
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
