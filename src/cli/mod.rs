//! The command line: argument parsing and the composition of library stages.
//! Exit codes: 0 success, 1 a shader (or check) has errors, 2 usage or I/O.

use std::path::PathBuf;

use clap::Parser;

use shadercheck::diag::{self, Diagnostic, Location};
use shadercheck::jobs::{self, Status};
use shadercheck::port::PortOptions;
use shadercheck::report::{self, Targets};

mod args;
mod progress;
mod targets;

pub use args::*;

pub const EXIT_OK: i32 = 0;
pub const EXIT_FINDINGS: i32 = 1;
pub const EXIT_USAGE: i32 = 2;

/// Stack for the command: glsl-lang's tree of a shader at the port's
/// nesting and operator limits is deep, and dropping it recurses.
const STACK: usize = 64 << 20;

/// Runs the command line on a thread with a stack sized for the port's
/// limits, and returns the process exit code.
pub fn run_with_stack() -> i32 {
    std::thread::Builder::new()
        .name("shadercheck".into())
        .stack_size(STACK)
        .spawn(main)
        .ok()
        .and_then(|h| h.join().ok())
        .unwrap_or(EXIT_FINDINGS)
}

/// Runs the command line and returns the process exit code.
/// A closed standard output (`shadercheck ... | head`) ends the run
/// quietly with SIGPIPE's status, as a Unix tool's would, instead of
/// `print!`'s panic. SIGPIPE itself stays ignored, so that writing to a
/// dead OpenGL worker or browser is an error the run reports, not its end.
fn quiet_on_closed_stdout() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let p = info.payload();
        let msg = p
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| p.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.starts_with("failed printing to stdout") && msg.contains("Broken pipe") {
            std::process::exit(141);
        }
        default(info)
    }));
}

pub fn main() -> i32 {
    // Mesa warns on every device when this is unset; nothing here uses it.
    // Set before any thread starts.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    quiet_on_closed_stdout();
    // The OpenGL oracle's worker process (see `gl`): not a user command.
    if std::env::args().nth(1).as_deref() == Some(shadercheck::gl::WORKER_COMMAND) {
        return shadercheck::gl::worker_main();
    }
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { EXIT_USAGE } else { EXIT_OK };
        }
    };
    match cli.command {
        Command::Translate(a) => translate(&a),
        Command::Layout(a) => layout(&a),
        Command::Ffgen(a) => ffgen(&a),
        Command::Render(a) => render(&a),
        Command::Probe(a) => probe(&a),
        Command::Check(a) => check(&a),
        Command::Stability(a) => stability(&a),
        Command::Profile(a) => profile(&a),
        Command::Tradeoff(a) => tradeoff(&a),
    }
}

/// The manifest a command reads: the one given, else the one beside or
/// above the first target that is a path, else the current folder's.
fn manifest_for(given: &Option<PathBuf>, targets: &[&std::path::Path]) -> PathBuf {
    let default = || PathBuf::from("glsl").join(shadercheck::corpus::MANIFEST_NAME);
    given.clone().unwrap_or_else(|| {
        targets
            .iter()
            .filter(|t| t.exists())
            .chain(std::iter::once(&std::path::Path::new(".")))
            .find_map(|t| shadercheck::corpus::Manifest::locate(t))
            .unwrap_or_else(default)
    })
}

fn fatal(d: &diag::Diagnostic) -> i32 {
    eprint!("{}", diag::render_plain(d));
    EXIT_USAGE
}

fn translate(a: &TranslateArgs) -> i32 {
    if let Some(d) = a.out_dir.as_ref().filter(|d| d.exists() && !d.is_dir()) {
        return fatal(&Diagnostic::error(
            shadercheck::diag::Code::OutputIo,
            "--out-dir names a file, not a folder",
            Location::file(d.display().to_string()),
        ));
    }
    let jobs = match jobs::collect(&a.paths) {
        Ok(j) => j,
        Err(d) => return fatal(&d),
    };
    let opts = PortOptions {
        flatten_io_blocks: !a.no_flatten,
        preprocess: a.preprocess.options(),
        ..PortOptions::default()
    };
    let mut outcomes = jobs::translate_jobs(&jobs, opts);
    let browser = match a.validate {
        Some(Validate::Browser) => match browse(&mut outcomes) {
            Ok(b) => Some(b),
            Err(code) => return code,
        },
        None => None,
    };
    let targets = Targets {
        wgsl: a.to != To::Spirv,
        spirv: a.to != To::Wgsl,
    };
    let command = report::command_line(&std::env::args().skip(1).collect::<Vec<_>>());
    let mut written = Vec::new();
    for o in &outcomes {
        let mut files = Vec::new();
        if let Some(dir) = &a.out_dir {
            for (path, bytes) in report::outputs(o, dir, targets, &command) {
                if let Err(e) = report::write_atomic(&path, &bytes) {
                    return fatal(&diag::Diagnostic::error(
                        shadercheck::diag::Code::OutputIo,
                        format!("cannot write: {e}"),
                        diag::Location::file(path.display().to_string()),
                    ));
                }
                files.push(path);
            }
        }
        written.push(files);
    }
    let accepted = match a.oracle {
        Some(TranslateOracle::Gl) => match acceptance(&outcomes, &a.preprocess.options()) {
            Ok(r) => Some(r),
            Err(code) => return code,
        },
        None => None,
    };
    match a.format {
        Format::Text => {
            print!("{}", report::translate_text(&outcomes, &written, a.explain));
            if let Some(b) = &browser {
                println!("{}", report::browser_line(b, &outcomes));
            }
            if let Some(r) = &accepted {
                print!("{}", report::acceptance_text(r));
            }
        }
        Format::Json => {
            let shaders: Vec<_> = outcomes
                .iter()
                .zip(&written)
                .map(|(o, w)| report::summary(o, w, a.explain))
                .collect();
            let mut doc =
                serde_json::json!({ "shaders": shaders, "totals": report::totals(&outcomes) });
            if let Some(r) = &accepted {
                doc["opengl"] = serde_json::to_value(r).expect("plain data serialises");
            }
            if let Some(b) = &browser {
                doc["browser"] = serde_json::to_value(b).expect("plain data serialises");
            }
            println!(
                "{}",
                serde_json::to_string_pretty(&doc).expect("plain data serialises")
            );
        }
    }
    // A shader that could not be read (not UTF-8, say) is bad input (2),
    // one that does not translate a finding (1).
    let failed: Vec<Diagnostic> = outcomes
        .iter()
        .filter(|o| o.status == Status::Failed)
        .flat_map(|o| o.diagnostics.iter().cloned())
        .collect();
    let disagree = accepted.as_ref().is_some_and(|r| r.failed());
    match (
        outcomes.iter().any(|o| o.status == Status::Failed),
        diag::exit_status(&failed),
    ) {
        (false, _) if disagree => EXIT_FINDINGS,
        (false, _) => EXIT_OK,
        (true, EXIT_USAGE) => EXIT_USAGE,
        (true, _) => EXIT_FINDINGS,
    }
}

fn layout(a: &LayoutArgs) -> i32 {
    let programs = match targets::layout_targets(
        a,
        PortOptions {
            preprocess: a.preprocess.options(),
            ..PortOptions::default()
        },
    ) {
        Ok(p) => p,
        Err(d) => return fatal(&d),
    };
    let use_glslang = !a.no_glslang && shadercheck::layout::glslang::available();
    let report = jobs::layout_report(&programs, use_glslang);
    match (a.emit, a.format) {
        (Some(Emit::Rust), _) => print!("{}", shadercheck::layout::emit::emit_rust(&report)),
        (None, Format::Text) => print!("{}", report::layout_text(&report)),
        (None, Format::Json) => println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("plain data serialises")
        ),
    }
    if report.has_errors() {
        EXIT_FINDINGS
    } else {
        EXIT_OK
    }
}

fn ffgen(a: &FfgenArgs) -> i32 {
    if a.out_dir.exists() && !a.out_dir.is_dir() {
        return fatal(&Diagnostic::error(
            shadercheck::diag::Code::OutputIo,
            "--out-dir names a file, not a folder",
            Location::file(a.out_dir.display().to_string()),
        ));
    }
    let command = report::command_line(&std::env::args().skip(1).collect::<Vec<_>>());
    let rust = a.emit == Some(Emit::Rust);
    let r = match shadercheck::ffgen::ffgen(&a.scene, &a.out_dir, rust, &command) {
        Ok(r) => r,
        Err(d) => {
            eprint!("{}", report::render_diagnostics(&d));
            return if diag::is_bad_input(&d) {
                EXIT_USAGE
            } else {
                EXIT_FINDINGS
            };
        }
    };
    if let Err((path, e)) = report::write_all(&r.files) {
        return fatal(&Diagnostic::error(
            shadercheck::diag::Code::OutputIo,
            format!("cannot write: {e}"),
            Location::file(path.display().to_string()),
        ));
    }
    print!("{}", report::ffgen_text(&r, a.explain));
    if r.layout.has_errors() {
        EXIT_FINDINGS
    } else {
        EXIT_OK
    }
}

fn render(a: &RenderArgs) -> i32 {
    let prepared = match shadercheck::render::prepare(&a.scene) {
        Ok(p) => p,
        Err(diags) => return report_failure(&diags),
    };
    let gpu = match open_gpu(a.adapter.as_deref()) {
        Ok(g) => g,
        Err(code) => return code,
    };
    let img = match shadercheck::render::render(&gpu, &prepared) {
        Ok(i) => i,
        Err(e) => {
            eprintln!("error[gpu]: {}: {e}", a.scene.display());
            return EXIT_FINDINGS;
        }
    };
    let non_finite = img
        .pixels
        .iter()
        .filter(|p| p.iter().any(|c| !c.is_finite()))
        .count();
    let mut outputs: Vec<(std::path::PathBuf, Vec<u8>)> = Vec::new();
    if let Some(p) = &a.out {
        outputs.push((p.clone(), shadercheck::render::png_bytes(&img)));
    }
    if let Some(p) = &a.raw {
        outputs.push((p.clone(), shadercheck::render::pfm_bytes(&img)));
        outputs.push((
            shadercheck::render::alpha_path(p),
            shadercheck::render::pfm_alpha_bytes(&img),
        ));
    }
    // All outputs or none: every one is staged before any replaces what
    // was there, so a failure keeps the user's files as they were.
    if let Err((path, e)) = report::write_all(&outputs) {
        return fatal(&Diagnostic::error(
            shadercheck::diag::Code::OutputIo,
            format!("cannot write: {e}"),
            Location::file(path.display().to_string()),
        ));
    }
    let written: Vec<String> = outputs
        .iter()
        .map(|(p, _)| p.display().to_string())
        .collect();
    let summary = report::RenderSummary {
        adapter: gpu.adapter.clone(),
        height: img.height,
        non_finite_pixels: non_finite,
        outputs: written,
        program: prepared.program.spec.name.clone(),
        scene: a.scene.display().to_string(),
        width: img.width,
    };
    match a.format {
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&summary).expect("plain data serialises")
        ),
        Format::Text => print!("{}", report::render_text(&summary)),
    }
    EXIT_OK
}

/// Prints diagnostics and returns the exit status their categories give:
/// bad input 2, a shader or GPU failure 1.
fn report_failure(diags: &[Diagnostic]) -> i32 {
    eprint!("{}", report::render_diagnostics(diags));
    match diag::exit_status(diags) {
        0 => EXIT_FINDINGS,
        code => code,
    }
}

fn open_gpu(adapter: Option<&str>) -> Result<shadercheck::gpu::Gpu, i32> {
    shadercheck::gpu::Gpu::new(adapter).map_err(|e| {
        eprintln!("error[gpu]: {e}");
        if matches!(e, shadercheck::gpu::GpuError::UnknownAdapter { .. }) {
            EXIT_USAGE
        } else {
            EXIT_NO_GPU
        }
    })
}

fn probe(a: &ProbeArgs) -> i32 {
    let gpu = match open_gpu(a.adapter.as_deref()) {
        Ok(g) => g,
        Err(code) => return code,
    };
    let manifest = manifest_for(&a.manifest, &[a.cases.as_path()]);
    let r = match shadercheck::cases::run(&gpu, &a.cases, &manifest) {
        Ok(r) => r,
        Err(diags) => return report_failure(&diags),
    };
    match a.format {
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&r).expect("plain data serialises")
        ),
        Format::Text => print!("{}", report::probe_text(&r)),
    }
    EXIT_OK
}

fn check(a: &CheckArgs) -> i32 {
    if a.probe {
        return sweep(a);
    }
    if a.out_dir.is_file() {
        return fatal(&Diagnostic::error(
            shadercheck::diag::Code::OutputIo,
            "--out-dir names a file, not a folder",
            Location::file(a.out_dir.display().to_string()),
        ));
    }
    let scenes = match shadercheck::check::scene_files(&a.targets, &a.scenes) {
        Ok(s) => s,
        Err(d) => return fatal(&d),
    };
    let gpu = match open_gpu(a.adapter.as_deref()) {
        Ok(g) => g,
        Err(code) => return code,
    };
    let opts = shadercheck::check::Options {
        worst: a.worst,
        images: !a.no_images,
        faults: Default::default(),
        program: a.program.clone(),
        oracle: a.oracle.into(),
    };
    let mut checker = match checker(&gpu, opts.oracle) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let browser_required = a.validate.is_some() || a.oracle == args::OracleArg::Browser;
    match check_browser(browser_required) {
        Ok(Some(b)) => checker = checker.with_browser(b),
        Ok(None) => {}
        Err(code) => return code,
    }
    let mut bar = progress::progress("check", scenes.len());
    let mut results = Vec::new();
    let mut bad = Vec::new();
    let ids = shadercheck::check::result_ids(&scenes);
    for (s, id) in scenes.iter().zip(ids) {
        bar.start(&s.display().to_string());
        match checker.check(s, &opts) {
            Ok(mut r) => {
                r.id = id;
                if let Err(d) = report::write_check_images(&a.out_dir, &mut r) {
                    return fatal(&d);
                }
                results.push(r)
            }
            Err(d) => bad.extend(d),
        }
    }
    bar.finish();
    let mut report = shadercheck::check::CheckReport::new(results, &gpu);
    report.summary.gl_unavailable = checker.gl_unavailable().map(str::to_string);
    if !a.no_images {
        let pages = [
            ("index.html", report::html::index_html(&report)),
            ("webgpu.html", report::webgpu_html(&report)),
        ];
        for (name, text) in pages {
            let page = a.out_dir.join(name);
            if let Err(e) = report::write_atomic(&page, text.as_bytes()) {
                return fatal(&Diagnostic::error(
                    shadercheck::diag::Code::OutputIo,
                    format!("cannot write: {e}"),
                    Location::file(page.display().to_string()),
                ));
            }
        }
    }
    match a.format {
        Format::Text => print!("{}", report::check_text(&report)),
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("plain data serialises")
        ),
    }
    if !bad.is_empty() {
        eprint!("{}", report::render_diagnostics(&bad));
        return EXIT_USAGE;
    }
    if report.ok() {
        EXIT_OK
    } else {
        EXIT_FINDINGS
    }
}

/// `check --probe`: the targets are shaders, swept with generated cases.
fn sweep(a: &CheckArgs) -> i32 {
    if a.targets.is_empty() {
        eprintln!("error: --probe needs shader files or folders to check");
        return EXIT_USAGE;
    }
    if a.cases == 0 {
        eprintln!("error: --cases must be at least 1");
        return EXIT_USAGE;
    }
    let gpu = match open_gpu(a.adapter.as_deref()) {
        Ok(g) => g,
        Err(code) => return code,
    };
    let opts = shadercheck::sweep::Options {
        cases: a.cases,
        seed: a.seed.unwrap_or_else(shadercheck::sweep::fresh_seed),
        port: Default::default(),
        misplace: None,
    };
    let paths: Vec<PathBuf> = a.targets.clone();
    let mut worker = None;
    let gl = if a.oracle.gl() {
        let exe = std::env::current_exe().unwrap_or_else(|_| "shadercheck".into());
        match shadercheck::check::open_worker(exe, shadercheck::check::GL_TIME_LIMIT) {
            Ok(w) => Ok(worker.insert(w)),
            Err(why) if a.oracle == OracleArg::Gl => {
                eprintln!(
                    "error[gl]: the OpenGL oracle cannot run: {why}\n  = help: {}",
                    shadercheck::gl::NEEDS
                );
                return EXIT_NO_GPU;
            }
            Err(why) => {
                eprintln!(
                    "note[gl]: the OpenGL oracle did not run ({why}); the device alone is judged"
                );
                Err(why.to_string())
            }
        }
    } else {
        Err("not asked for (--oracle reference)".to_string())
    };
    let r = match shadercheck::sweep::run(&gpu, gl, &paths, &opts) {
        Ok(r) => r,
        Err(d) => return fatal(&d),
    };
    if !a.no_images {
        let page = a.out_dir.join("index.html");
        let written = std::fs::create_dir_all(&a.out_dir)
            .and_then(|()| report::write_atomic(&page, report::sweep_html(&r).as_bytes()));
        if let Err(e) = written {
            return fatal(&Diagnostic::error(
                shadercheck::diag::Code::OutputIo,
                format!("cannot write: {e}"),
                Location::file(page.display().to_string()),
            ));
        }
    }
    emit(a.format, &r, report::sweep_text, r.ok())
}

/// Prints a result as text or JSON; its exit status from `ok`.
fn emit<T: serde::Serialize>(format: Format, r: &T, text: fn(&T) -> String, ok: bool) -> i32 {
    match format {
        Format::Text => print!("{}", text(r)),
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(r).expect("plain data serialises")
        ),
    }
    if ok {
        EXIT_OK
    } else {
        EXIT_FINDINGS
    }
}

/// Every translated shader compiled on OpenGL too. Where OpenGL cannot
/// run, one line says why and the run ends (exit 3): it was the oracle
/// asked for.
/// Every translation compiled by the browser's WebGPU, in one headless
/// session; where no browser can run, one line says why (exit 3: it was
/// asked for).
fn browse(outcomes: &mut [jobs::ShaderOutcome]) -> Result<shadercheck::browser::Adapter, i32> {
    use shadercheck::browser::{self, Browser, Error};
    let started = browser::locate()
        .ok_or(Error::NotFound)
        .and_then(|exe| Browser::start(&exe, browser::TIME_LIMIT));
    let judged = started.and_then(|mut b| {
        jobs::validate_in_browser(&mut b, outcomes)?;
        Ok(b.adapter().clone())
    });
    judged.map_err(|why| {
        eprintln!("error[browser]: the browser's WebGPU cannot judge: {why}");
        EXIT_NO_GPU
    })
}

/// The browser of a `check` run: wherever chromium is found, or required
/// (`--validate browser` or `--oracle browser`: without it the run ends,
/// exit 3). Found and
/// failing to start when not required, one line says why and the run goes
/// on without it.
fn check_browser(required: bool) -> Result<Option<shadercheck::browser::Browser>, i32> {
    use shadercheck::browser::{self, Browser, Error};
    let exe = match browser::locate() {
        Some(exe) => exe,
        None if !required => return Ok(None),
        None => {
            eprintln!(
                "error[browser]: the browser's WebGPU cannot judge: {}",
                Error::NotFound
            );
            return Err(EXIT_NO_GPU);
        }
    };
    match Browser::start(&exe, browser::TIME_LIMIT) {
        Ok(b) => Ok(Some(b)),
        Err(why) if required => {
            eprintln!("error[browser]: the browser's WebGPU cannot judge: {why}");
            Err(EXIT_NO_GPU)
        }
        Err(why) => {
            eprintln!("note[browser]: the browser's WebGPU does not judge this run: {why}");
            Ok(None)
        }
    }
}

fn acceptance(
    outcomes: &[jobs::ShaderOutcome],
    opts: &shadercheck::preprocess::Options,
) -> Result<shadercheck::acceptance::AcceptanceReport, i32> {
    let exe = std::env::current_exe().unwrap_or_else(|_| "shadercheck".into());
    match shadercheck::check::open_worker(exe, shadercheck::check::GL_TIME_LIMIT) {
        Ok(mut w) => Ok(shadercheck::acceptance::cross_check(&mut w, outcomes, opts)),
        Err(why) => {
            eprintln!(
                "error[gl]: the OpenGL oracle cannot run: {why}\n  = help: {}",
                shadercheck::gl::NEEDS
            );
            Err(EXIT_NO_GPU)
        }
    }
}

/// The checker of a run: with OpenGL where the oracle asks for it. Where
/// it cannot run, one line says why; with OpenGL the only oracle asked
/// for, that ends the run (exit 3).
fn checker(
    gpu: &shadercheck::gpu::Gpu,
    oracle: shadercheck::check::Oracle,
) -> Result<shadercheck::check::Checker<'_>, i32> {
    use shadercheck::check::{Checker, Oracle, GL_TIME_LIMIT};
    if !oracle.gl() {
        return Ok(Checker::new(gpu));
    }
    let exe = std::env::current_exe().unwrap_or_else(|_| "shadercheck".into());
    let c = Checker::with_gl(gpu, exe, GL_TIME_LIMIT);
    match (c.gl_unavailable(), oracle) {
        (Some(why), Oracle::Gl) => {
            eprintln!(
                "error[gl]: the OpenGL oracle cannot run: {why}\n  = help: {}",
                shadercheck::gl::NEEDS
            );
            Err(EXIT_NO_GPU)
        }
        (Some(why), _) => {
            eprintln!(
                "note[gl]: the OpenGL oracle did not run ({why}); the reference judges alone"
            );
            Ok(c)
        }
        (None, _) => Ok(c),
    }
}

fn stability(a: &StabilityArgs) -> i32 {
    let paths: Vec<&std::path::Path> = a.targets.iter().map(std::path::Path::new).collect();
    let manifest = manifest_for(&a.manifest, &paths);
    let m = match shadercheck::corpus::Manifest::load(&manifest) {
        Ok(m) => m,
        Err(d) => return fatal(&d),
    };
    let names = match shadercheck::stability::select(&m, &a.targets, &manifest) {
        Ok(n) => n,
        Err(d) => return fatal(&d),
    };
    let gpu = match open_gpu(a.adapter.as_deref()) {
        Ok(g) => g,
        Err(code) => return code,
    };
    let r = match shadercheck::stability::run(&gpu, &m, &names) {
        Ok(r) => r,
        Err(diags) => return report_failure(&diags),
    };
    emit(a.format, &r, report::stability_text, r.ok())
}

fn profile(a: &ProfileArgs) -> i32 {
    let gpu = match open_gpu(a.adapter.as_deref()) {
        Ok(g) => g,
        Err(code) => return code,
    };
    match shadercheck::calibrate::measure(&gpu, None) {
        Ok(r) => emit(a.format, &r, report::profile_text, r.ok()),
        Err(diags) => report_failure(&diags),
    }
}

/// The trade-off group of generated fixed-function programs against the
/// übershader.
const FIXED_FUNCTION: &str = "fixed function";

fn tradeoff(a: &TradeoffArgs) -> i32 {
    let all = shadercheck::tradeoff::default_sweep();
    let points: Vec<_> = all
        .iter()
        .filter(|p| a.group.is_empty() || a.group.iter().any(|g| g == p.group))
        .cloned()
        .collect();
    let fixed_function = a.group.is_empty() || a.group.iter().any(|g| g == FIXED_FUNCTION);
    if points.is_empty() && !fixed_function {
        let mut groups: Vec<&str> = all.iter().map(|p| p.group).collect();
        groups.dedup();
        groups.push(FIXED_FUNCTION);
        return fatal(
            &Diagnostic::error(
                shadercheck::diag::Code::InputProgram,
                format!("no point of the sweep is in group {:?}", a.group),
                Location::file("--group"),
            )
            .with_note(format!("groups: {}", groups.join(", "))),
        );
    }
    if let Some(p) = &a.plot {
        if p.extension().and_then(|e| e.to_str()) != Some("svg") {
            return fatal(&Diagnostic::error(
                shadercheck::diag::Code::OutputIo,
                "the plot is written as SVG: name a `.svg` file",
                Location::file(p.display().to_string()),
            ));
        }
    }
    let gpu = match open_gpu(a.adapter.as_deref()) {
        Ok(g) => g,
        Err(code) => return code,
    };
    let opts = shadercheck::tradeoff::Options {
        scene: a.scene.clone(),
        manifest: a.manifest.clone(),
        runs: a.runs as usize,
        fixed_function,
    };
    let mut bar = progress::progress("tradeoff", points.len());
    let r = shadercheck::tradeoff::run(&gpu, &points, &opts, |p| {
        bar.start(&format!("{}: {}", p.group, p.label));
    });
    bar.finish();
    let r = match r {
        Ok(r) => r,
        Err(diags) => return report_failure(&diags),
    };
    if let Some(path) = &a.plot {
        let title = format!("what accuracy costs in time, on {}", r.adapter.name);
        let svg = match shadercheck::tradeoff::plot_svg(&r.points, &title) {
            Ok(s) => s,
            Err(e) => {
                return fatal(&Diagnostic::error(
                    shadercheck::diag::Code::OutputIo,
                    format!("cannot draw the plot: {e}"),
                    Location::file(path.display().to_string()),
                ))
            }
        };
        if let Err(e) = report::write_atomic(path, svg.as_bytes()) {
            return fatal(&Diagnostic::error(
                shadercheck::diag::Code::OutputIo,
                format!("cannot write: {e}"),
                Location::file(path.display().to_string()),
            ));
        }
    }
    match a.format {
        Format::Text => print!("{}", report::tradeoff_text(&r)),
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&r).expect("plain data serialises")
        ),
    }
    EXIT_OK
}
