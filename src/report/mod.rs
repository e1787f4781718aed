//! Output at the edge: files written atomically, and the text and JSON forms
//! of each command's results.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::diag::{self, Diagnostic};
use crate::jobs::{ShaderOutcome, Status};
use crate::port::Rewrite;

/// Writes `bytes` to `path` through a temporary file in the same directory
/// and a rename, so that an error never leaves a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = stage(path, bytes)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// Writes several files all or none: each is staged beside its target
/// first, and only when every one is staged are they renamed into place,
/// so a failure leaves every file that was there before as it was. The
/// error names the file that could not be written.
pub fn write_all(files: &[(PathBuf, Vec<u8>)]) -> Result<(), (PathBuf, std::io::Error)> {
    let mut staged: Vec<(PathBuf, &Path)> = Vec::new();
    let unstage = |staged: &[(PathBuf, &Path)]| {
        for (tmp, _) in staged {
            let _ = std::fs::remove_file(tmp);
        }
    };
    for (path, bytes) in files {
        match stage(path, bytes) {
            Ok(tmp) => staged.push((tmp, path)),
            Err(e) => {
                unstage(&staged);
                return Err((path.clone(), e));
            }
        }
    }
    for (i, (tmp, path)) in staged.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, path) {
            unstage(&staged[i..]);
            return Err((path.to_path_buf(), e));
        }
    }
    Ok(())
}

/// Writes `bytes` to a temporary file beside `path` (its folder made if
/// needed) and returns its name.
fn stage(path: &Path, bytes: &[u8]) -> std::io::Result<PathBuf> {
    if path.is_dir() {
        return Err(std::io::Error::other("a folder is in the way"));
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    match result {
        Ok(()) => Ok(tmp),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Writes a check result's images and per-pixel table under
/// `dir/<id>/`, all or none, and names them in the result.
pub fn write_check_images(dir: &Path, r: &mut crate::check::CheckResult) -> Result<(), Diagnostic> {
    let Some(a) = r.artifacts.take() else {
        return Ok(());
    };
    let sub = dir.join(&r.id);
    let png = crate::compare::png;
    let mut files: Vec<(&str, &str, Vec<u8>)> = Vec::new();
    if let Some(img) = &a.comparison {
        let (hw, hh, heat) = img.heatmap_with_legend();
        files.extend([
            ("gpu", "gpu.png", png(img.width, img.height, &img.gpu)),
            (
                "reference",
                "reference.png",
                png(img.width, img.height, &img.reference),
            ),
            ("heatmap", "heatmap.png", png(hw, hh, &heat)),
            ("mask", "mask.png", png(img.width, img.height, &img.mask)),
        ]);
        if let Some(t) = &img.table {
            let js = html::pixels_js(&r.id, img.width, img.height, t);
            files.push(("pixels", "pixels.js", js.into_bytes()));
        }
    }
    if let Some(port) = &a.port {
        files.push(("gpu", "gpu.png", crate::render::png_bytes(port)));
    }
    if let Some(gl) = &a.gl {
        files.push(("gl", "gl.png", crate::render::png_bytes(gl)));
    }
    if let Some(b) = &a.browser {
        files.push(("browser", "browser.png", crate::render::png_bytes(b)));
    }
    if let Some(d) = &a.webgpu {
        files.push(("webgpu", "draw.js", webgpu::draw_js(&r.id, d).into_bytes()));
    }
    let staged: Vec<(PathBuf, Vec<u8>)> = files
        .iter()
        .map(|(_, f, b)| (sub.join(f), b.clone()))
        .collect();
    write_all(&staged).map_err(|(p, e)| {
        Diagnostic::error(
            crate::diag::Code::OutputIo,
            format!("cannot write: {e}"),
            crate::diag::Location::file(p.display().to_string()),
        )
    })?;
    for ((name, _, _), (path, _)) in files.iter().zip(&staged) {
        r.images
            .insert(name.to_string(), path.display().to_string());
    }
    Ok(())
}

/// Which outputs `translate` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Targets {
    pub wgsl: bool,
    pub spirv: bool,
}

/// The header of a generated WGSL file: where it came from, and the
/// command that wrote it, as it was run (`command`).
pub fn wgsl_file_text(source: &str, command: &str, wgsl: &str) -> String {
    format!(
        "// Generated by `shadercheck translate` from {source}. Do not edit:\n// regenerate \
            with `{command}`.\n\n{wgsl}"
    )
}

/// The files one translated shader produces: (path, bytes). `command` is
/// the command line that writes them, for the WGSL header.
pub fn outputs(
    o: &ShaderOutcome,
    dir: &Path,
    t: Targets,
    command: &str,
) -> Vec<(PathBuf, Vec<u8>)> {
    let Some(tr) = &o.translation else {
        return Vec::new();
    };
    let name = o.job.file_name();
    let source = o.job.path.display().to_string().replace('\\', "/");
    let mut files = Vec::new();
    if t.wgsl {
        files.push((
            dir.join(format!("{name}.wgsl")),
            wgsl_file_text(&source, command, &tr.wgsl).into_bytes(),
        ));
    }
    if t.spirv {
        files.push((
            dir.join(format!("{name}.spv")),
            crate::translate::spirv_bytes(&tr.spirv),
        ));
    }
    files
}

/// A command line as a shell reads it back: `shadercheck` and the
/// arguments, each quoted where it holds anything but plain path
/// characters.
pub fn command_line(args: &[String]) -> String {
    let plain = |a: &str| {
        !a.is_empty()
            && a.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    };
    std::iter::once("shadercheck".to_string())
        .chain(args.iter().map(|a| {
            if plain(a) {
                a.clone()
            } else {
                format!("'{}'", a.replace('\'', "'\\''"))
            }
        }))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Plain-data summary of one shader's translation (the JSON form).
#[derive(Debug, Serialize)]
pub struct ShaderSummary<'a> {
    pub file: String,
    pub stage: crate::Stage,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub program: Option<String>,
    pub status: Status,
    pub outputs: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rewrites: Option<&'a [Rewrite]>,
    pub diagnostics: &'a [Diagnostic],
}

#[derive(Debug, Serialize)]
pub struct Totals {
    pub translated: usize,
    pub expected_failures: usize,
    pub failed: usize,
}

pub fn totals(outcomes: &[ShaderOutcome]) -> Totals {
    let count = |s| outcomes.iter().filter(|o| o.status == s).count();
    Totals {
        translated: count(Status::Translated),
        expected_failures: count(Status::ExpectedFailure),
        failed: count(Status::Failed),
    }
}

pub fn summary<'a>(o: &'a ShaderOutcome, written: &[PathBuf], explain: bool) -> ShaderSummary<'a> {
    ShaderSummary {
        file: o.job.path.display().to_string(),
        stage: o.job.stage,
        program: o.job.program().map(|p| p.name.clone()),
        status: o.status,
        outputs: written.iter().map(|p| p.display().to_string()).collect(),
        rewrites: if explain {
            o.ported.as_ref().map(|p| p.rewrites.as_slice())
        } else {
            None
        },
        diagnostics: &o.diagnostics,
    }
}

/// The text form of `translate`'s results.
pub fn translate_text(
    outcomes: &[ShaderOutcome],
    written: &[Vec<PathBuf>],
    explain: bool,
) -> String {
    let mut s = String::new();
    for (o, files) in outcomes.iter().zip(written) {
        let file = o.job.path.display();
        let program = o
            .job
            .program()
            .map(|p| format!(" (program {})", p.name))
            .unwrap_or_default();
        match o.status {
            Status::Translated => {
                let to: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
                let arrow = if to.is_empty() {
                    String::new()
                } else {
                    format!(" -> {}", to.join(", "))
                };
                s.push_str(&format!("translated  {file}{program}{arrow}\n"));
            }
            Status::ExpectedFailure => {
                let why = o
                    .job
                    .expectation()
                    .map(|e| e.reason.clone())
                    .unwrap_or_default();
                s.push_str(&format!(
                    "expected    {file}{program}: known defect of the listing: {why}\n"
                ));
            }
            Status::Failed => s.push_str(&format!("FAILED      {file}{program}\n")),
        }
        if explain {
            if let Some(p) = &o.ported {
                for r in &p.rewrites {
                    match &r.file {
                        Some(f) => s.push_str(&format!("    {f}:{}: {}\n", r.line, r.what)),
                        None => s.push_str(&format!("    {file}:{}: {}\n", r.line, r.what)),
                    }
                }
            }
        }
        if !o.diagnostics.is_empty() {
            let sources: Vec<_> = o.source.iter().collect();
            for line in diag::render(&o.diagnostics, &sources).lines() {
                s.push_str(if line.is_empty() { "" } else { "    " });
                s.push_str(line);
                s.push('\n');
            }
        }
    }
    let t = totals(outcomes);
    s.push_str(&format!(
        "{} translated, {} expected failure{}, {} failed\n",
        t.translated,
        t.expected_failures,
        if t.expected_failures == 1 { "" } else { "s" },
        t.failed
    ));
    s
}

/// Renders diagnostics, reading the files they name for their excerpts.
pub fn render_diagnostics(diags: &[Diagnostic]) -> String {
    let mut names: Vec<&str> = diags
        .iter()
        .flat_map(|d| std::iter::once(&d.location).chain(d.related.iter().map(|r| &r.location)))
        .filter(|l| l.line > 0)
        .map(|l| l.file.as_str())
        .collect();
    names.sort();
    names.dedup();
    let sources: Vec<crate::source::SourceFile> = names
        .iter()
        .filter_map(|n| crate::source::SourceFile::read(Path::new(n)).ok())
        .collect();
    let refs: Vec<_> = sources.iter().collect();
    diag::render(diags, &refs)
}

mod acceptance;
mod check;
pub mod html;
mod layout;
mod sweep;
mod sweep_html;
mod tradeoff;
mod webgpu;

pub use acceptance::acceptance_text;
pub use layout::layout_text;
pub use tradeoff::tradeoff_text;

/// The browser's line of a translate run: which browser and adapter
/// compiled the WGSL, and how many modules it rejected.
#[cfg(feature = "browser")]
pub fn browser_line(b: &crate::browser::Adapter, outcomes: &[ShaderOutcome]) -> String {
    let rejected = outcomes
        .iter()
        .filter(|o| {
            o.diagnostics
                .iter()
                .any(|d| d.code == diag::Code::BrowserRejects)
        })
        .count();
    let compiled = outcomes.iter().filter(|o| o.translation.is_some()).count();
    format!(
        "browser: {} (WebGPU adapter {} {}) compiled {compiled} WGSL module{}, rejected {rejected}",
        b.browser,
        b.vendor,
        b.architecture,
        if compiled == 1 { "" } else { "s" }
    )
}
pub use check::check_text;
pub use sweep::sweep_text;
pub use sweep_html::sweep_html;
pub use webgpu::webgpu_html;

/// What `render` reports, as JSON (fields in alphabetical order, as they
/// always printed) or as one line of text.
#[derive(Debug, Clone, Serialize)]
pub struct RenderSummary {
    pub adapter: crate::gpu::AdapterSummary,
    pub height: u32,
    pub non_finite_pixels: usize,
    pub outputs: Vec<String>,
    pub program: String,
    pub scene: String,
    pub width: u32,
}

/// One line for a rendered scene.
pub fn render_text(r: &RenderSummary) -> String {
    format!(
        "rendered {} (program {}) on {} ({}): {}x{}, {} non-finite pixels{}\n",
        r.scene,
        r.program,
        r.adapter.name,
        r.adapter.driver_info,
        r.width,
        r.height,
        r.non_finite_pixels,
        if r.outputs.is_empty() {
            String::new()
        } else {
            format!(" -> {}", r.outputs.join(", "))
        }
    )
}

/// The cases of a probe run, inputs and outputs.
pub fn probe_text(r: &crate::cases::ProbeReport) -> String {
    use std::fmt::Write;
    let mut out = format!(
        "probe {} {} shader on {} ({} cases)\n",
        r.program,
        r.stage.name(),
        r.adapter.name,
        r.rows.len()
    );
    let fmt = |v: &[f32]| {
        format!(
            "[{}]",
            v.iter()
                .map(|x| format!("{x:.7}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    for (i, row) in r.rows.iter().enumerate() {
        let ins: Vec<String> = row
            .inputs
            .iter()
            .map(|(k, v)| format!("{k} = {}", fmt(v)))
            .collect();
        let outs: Vec<String> = row
            .outputs
            .iter()
            .map(|(k, v)| format!("{k} = {}", v.as_deref().map_or("clipped".to_string(), fmt)))
            .collect();
        let _ = writeln!(
            out,
            "  case {i}: {}\n    -> {}",
            ins.join(", "),
            outs.join(", ")
        );
    }
    out
}

/// The stability table: one row per (program, stage, case).
/// One line per function: how many values, the largest error against
/// its bound, and where; then the largest absolute and relative errors.
pub fn profile_text(r: &crate::calibrate::Calibration) -> String {
    use std::fmt::Write;
    let over = r.functions.iter().filter(|f| f.worst_ratio > 1.0).count();
    let head = format!(
        "function errors on {} ({}) against the {} profile",
        r.adapter.name, r.adapter.driver, r.profile.name
    );
    let verdict = if over == 0 {
        "every value within its bound".to_string()
    } else {
        format!("{over} function(s) past their bound: the profile is wrong for this device")
    };
    let mut out = wrap(&head, 100).join("\n") + "\n" + &verdict + "\n";
    let _ = writeln!(
        out,
        "{:<12} {:>6} {:>10} {:>10} {:>10}  worst at",
        "function", "values", "err/bound", "max abs", "max rel"
    );
    for f in &r.functions {
        let input: Vec<String> = f.worst_input.iter().map(|x| format!("{x:e}")).collect();
        let _ = writeln!(
            out,
            "{:<12} {:>6} {:>10.3} {:>10.2e} {:>10.2e}  ({}): device {:e}, f64 {:e}, bound {:.2e}",
            f.function,
            f.values,
            f.worst_ratio,
            f.max_abs,
            f.max_rel,
            input.join(", "),
            f.device,
            f.exact,
            f.bound
        );
    }
    out
}

pub fn stability_text(r: &crate::stability::StabilityReport) -> String {
    use std::fmt::Write;
    let head = format!(
        "stability on {} ({}): {} stable, {} undefined by the specification, {} unstable",
        r.adapter.name, r.adapter.driver, r.counts.stable, r.counts.undefined, r.counts.unstable
    );
    let mut out = wrap(&head, 100).join("\n") + "\n";
    let _ = writeln!(
        out,
        "{:<32} {:<5} {:<28} {:<10} {:>9} {:>10}",
        "program", "stage", "case", "class", "bound", "err/bound"
    );
    for row in &r.rows {
        let bound = row.bound.iter().copied().fold(0.0, f64::max);
        let class = format!("{:?}", row.class).to_lowercase();
        let ratio = row.ratio.map_or("-".to_string(), |q| format!("{q:.3}"));
        let _ = writeln!(
            out,
            "{:<32} {:<5} {:<28} {:<10} {:>9.2e} {:>10}",
            row.program,
            &row.stage.name()[..4],
            row.case,
            class,
            bound,
            ratio
        );
        if row.class == crate::stability::Class::Stable {
            continue;
        }
        // The values of a row that is not stable, an output a line.
        let mut at = 0;
        for (name, n) in &row.outputs {
            let part = |v: &[String]| format!("[{}]", v.join(", "));
            let g: Vec<String> = row
                .gpu
                .iter()
                .skip(at)
                .take(*n)
                .map(|x| format!("{x:.4}"))
                .collect();
            let e: Vec<String> = row
                .reference
                .iter()
                .skip(at)
                .take(*n)
                .map(|x| format!("{x:.4}"))
                .collect();
            let _ = writeln!(out, "    {name}: gpu {} reference {}", part(&g), part(&e));
            at += n;
        }
        for line in wrap(&row.reason, 94) {
            let _ = writeln!(out, "    {line}");
        }
    }
    for s in &r.skipped {
        for line in wrap(&format!("skipped {}: {}", s.program, s.reason), 100) {
            let _ = writeln!(out, "{line}");
        }
    }
    out
}

/// `text` in lines of at most `width` characters, broken at spaces.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split_whitespace() {
        let line = lines.last_mut().expect("one line at least");
        if !line.is_empty() && line.len() + 1 + word.len() > width {
            lines.push(word.to_string());
        } else {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
    }
    lines
}

/// The text form of `ffgen`: the program, the files written, each part
/// of the code and the state that enabled it (`explain`), and the
/// uniform blocks' layout.
pub fn ffgen_text(r: &crate::ffgen::FfGen, explain: bool) -> String {
    let mut s = format!("program {} (fixed-function key)\n", r.name);
    for (path, _) in &r.files {
        s.push_str(&format!("  wrote {}\n", path.display()));
    }
    if explain {
        s.push_str("parts:\n");
        for p in &r.parts {
            s.push_str(&format!(
                "  {:<8} {}  <- {}\n",
                p.stage.name(),
                p.what,
                p.because
            ));
        }
    }
    s.push_str(&layout_text(&r.layout));
    s
}

#[cfg(test)]
mod tests;
