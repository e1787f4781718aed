//! The text of a `check` run.

use std::fmt::Write;

use super::{render_diagnostics, wrap};
use crate::check::{CheckReport, CheckResult, Oracle, Verdict};
use crate::compare::{PixelCounts, WorstPixel};

/// The text of a `check` run: the device and the oracles, one row per
/// (program, scene), the worst pixels of each failing result, the
/// diagnostics, a final count.
pub fn check_text(r: &CheckReport) -> String {
    let mut out = String::new();
    if let Some(a) = &r.summary.adapter {
        let _ = writeln!(out, "device: {} ({}, {})", a.name, a.driver, a.driver_info);
    }
    let _ = writeln!(out, "{}", oracles_line(r));
    let _ = writeln!(
        out,
        "{:<9} {:<28} {:<32} {:>8} {:>7} {:>10}",
        "verdict", "program", "scene", "compared", "mism", "err/bound"
    );
    for res in &r.results {
        row(&mut out, res);
    }
    for res in r.results.iter().filter(|x| x.verdict == Verdict::Unchecked) {
        let _ = writeln!(out, "\nUNCHECKED {} ({})", res.scene, res.program);
        for d in &res.diagnostics {
            for line in wrap(&d.message, 96) {
                let _ = writeln!(out, "  {line}");
            }
        }
    }
    for res in r.results.iter().filter(|x| x.verdict == Verdict::Fail) {
        failure(&mut out, res);
    }
    let s = &r.summary;
    let _ = writeln!(
        out,
        "\n{} checked: {} passed, {} failed, {} expected failure{}; {} mismatched pixels",
        s.results,
        s.passed,
        s.failed,
        s.expected,
        if s.unchecked > 0 {
            format!(", {} unchecked", s.unchecked)
        } else {
            String::new()
        },
        s.mismatched_pixels
    );
    out
}

/// Which oracles judged the run.
fn oracles_line(r: &CheckReport) -> String {
    let has = |o: Oracle| r.results.iter().any(|x| x.oracles.contains(&o));
    let mut names = Vec::new();
    if has(Oracle::Reference) || r.results.is_empty() {
        names.push("the CPU reference".to_string());
    }
    if has(Oracle::Evaluation) {
        names.push("the CPU evaluation of the ported program (no model)".to_string());
    }
    if let Some(gl) = &r.summary.gl {
        names.push(format!("OpenGL {gl}"));
    }
    let mut line = format!("oracles: {}", names.join(" and "));
    if let Some(why) = &r.summary.gl_unavailable {
        line.push_str(&format!("; OpenGL did not run: {why}"));
    }
    if let Some(b) = r.browser_words() {
        line.push_str(&format!("; {b}"));
    }
    wrap(&line, 100).join("\n  ")
}

fn verdict_word(v: Verdict) -> &'static str {
    match v {
        Verdict::Pass => "pass",
        Verdict::Fail => "FAIL",
        Verdict::Expected => "expected",
        Verdict::Unchecked => "unchecked",
    }
}

/// One result's row and the line of details under it.
fn row(out: &mut String, res: &CheckResult) {
    let v = verdict_word(res.verdict);
    let p = &res.pixels;
    let numbers = format!(
        "{:>8} {:>7} {:>10.3}",
        p.compared, p.mismatched, res.error.max_ratio
    );
    let row = format!("{v:<9} {:<28} {:<32} {numbers}", res.program, res.id);
    if row.len() <= 100 {
        let _ = writeln!(out, "{row}");
    } else {
        // A long name: the names on a line, the numbers under them.
        let _ = writeln!(out, "{v:<9} {} {}", res.program, res.id);
        let _ = writeln!(out, "{:>100}", numbers);
    }
    // (A failing result's worst pixels are listed in full below.)
    let worst = res
        .worst
        .first()
        .filter(|_| res.verdict == Verdict::Pass)
        .map(|w| format!("; worst ({}, {})", w.x, w.y))
        .unwrap_or_default();
    // An unchecked result compared nothing: only OpenGL's side, if any.
    let mut parts = Vec::new();
    if res.verdict != Verdict::Unchecked {
        let tight = res
            .error
            .median_bound_over_error
            .map(|t| format!(", bound/err median {t:.3}"))
            .unwrap_or_default();
        parts.push(format!(
            "edge/amb/unst {}/{}/{}, max err {:.2e}{tight}{worst}",
            p.edge, p.ambiguous, p.unstable, res.error.max_abs
        ));
    }
    if !res.effects.is_empty() {
        parts.push(res.effects.join(" "));
    }
    parts.extend(gl_details(res));
    parts.extend(browser_details(res));
    let details = parts.join("; ");
    for line in wrap(&details, 90).iter().filter(|l| !l.is_empty()) {
        let _ = writeln!(out, "          {line}");
    }
}

/// What OpenGL's side adds to a row.
fn gl_details(res: &CheckResult) -> Option<String> {
    let g = res.gl.as_ref()?;
    if !g.drew {
        return Some("OpenGL drew nothing (see its diagnostics)".into());
    }
    let mut s = String::new();
    if let (Some(p), Some(e)) = (&g.pixels, &g.error) {
        let _ = write!(
            s,
            "OpenGL vs {}: {} mism of {}, err/bound {:.3}",
            Oracle::cpu_words(&res.oracles).trim_start_matches("the "),
            p.mismatched,
            p.compared,
            e.max_ratio
        );
    } else if res.oracles == [Oracle::Gl] {
        s.push_str("judged against OpenGL's frame (within the reference's bounds of both)");
        if res.pixels.other_choice > 0 {
            let _ = write!(
                s,
                ", {} px through another triangle, texel or branch than OpenGL's, as the \
                 rasterization rules allow",
                res.pixels.other_choice
            );
        }
    }
    if let Some(d) = &g.versus_port {
        if !s.is_empty() {
            s.push_str("; ");
        }
        let _ = write!(
            s,
            "OpenGL vs port: max diff {:.2e} ({} of {} px differ)",
            d.max_abs, d.differing, d.covered
        );
    }
    if g.written < 4 {
        let _ = write!(
            s,
            "; the original writes {} channels, OpenGL judges those",
            g.written
        );
    }
    Some(s)
}

/// What the browser's side adds to a row.
fn browser_details(res: &CheckResult) -> Option<String> {
    let b = res.browser_frame.as_ref()?;
    let d = &b.versus_port;
    Some(format!(
        "browser vs {}: {} mism of {}, err/bound {:.3}; browser vs port: max diff {:.2e} \
         ({} of {} px differ)",
        Oracle::cpu_words(&res.oracles).trim_start_matches("the "),
        b.pixels.mismatched,
        b.pixels.compared,
        b.error.max_ratio,
        d.max_abs,
        d.differing,
        d.covered
    ))
}

/// A failing result in full: its counts, worst pixels and diagnostics.
fn failure(out: &mut String, res: &CheckResult) {
    let p = &res.pixels;
    let judge = if res.oracles == [Oracle::Gl] {
        "OpenGL"
    } else {
        Oracle::cpu_words(&res.oracles)
    };
    let head = format!(
        "FAIL {} ({}): against {judge}, {} mismatched ({} coverage) of {} compared; edge {}, \
         ambiguous {}, unstable {}; effects: {}",
        res.scene,
        res.program,
        p.mismatched,
        p.coverage,
        p.compared,
        p.edge,
        p.ambiguous,
        p.unstable,
        res.effects.join(" ")
    );
    let _ = writeln!(out, "\n{}", wrap(&head, 98).join("\n  "));
    let label = if res.oracles == [Oracle::Gl] {
        "gl"
    } else {
        Oracle::cpu_words(&res.oracles).trim_start_matches("the ")
    };
    worst_pixels(out, &res.worst, "gpu", label);
    if let Some(g) = res.gl.as_ref() {
        if let Some(gp) = g.pixels.as_ref().filter(|x| x.mismatched > 0) {
            let line = format!(
                "OpenGL's frame against {}: {}",
                Oracle::cpu_words(&res.oracles),
                counts(gp)
            );
            let _ = writeln!(out, "  {}", wrap(&line, 96).join("\n    "));
            worst_pixels(out, &g.worst, "gl", "reference");
        }
    }
    if let Some(b) = res
        .browser_frame
        .as_ref()
        .filter(|b| b.pixels.mismatched > 0)
    {
        let line = format!(
            "The browser's frame ({}, profile {}) against {}: {}",
            b.adapter,
            b.profile,
            Oracle::cpu_words(&res.oracles),
            counts(&b.pixels)
        );
        let _ = writeln!(out, "  {}", wrap(&line, 96).join("\n    "));
        worst_pixels(out, &b.worst, "browser", label);
    }
    if !res.diagnostics.is_empty() {
        out.push_str(&render_diagnostics(&res.diagnostics));
    }
}

fn counts(p: &PixelCounts) -> String {
    format!(
        "{} mismatched ({} coverage) of {} compared; edge {}, ambiguous {}, unstable {}",
        p.mismatched, p.coverage, p.compared, p.edge, p.ambiguous, p.unstable
    )
}

/// The listed pixels over their bound: the judged value (`judged`), the
/// judge's (`against`), their difference and the bound.
fn worst_pixels(out: &mut String, worst: &[WorstPixel], judged: &str, against: &str) {
    for w in worst.iter().filter(|w| w.ratio > 1.0) {
        let terms = w.terms.map_or(String::new(), |t| {
            format!(
                "; n.l {:.6}, n.h {:.6}, spot {:.6}",
                t.n_dot_l, t.n_dot_h, t.spot_dot
            )
        });
        let _ = writeln!(
            out,
            "  ({}, {}) {:?}, ratio {:.3e}{terms}",
            w.x, w.y, w.class, w.ratio
        );
        let g = w.gpu.map(f64::from);
        let _ = writeln!(out, "      {judged:<9} {}", fmt_px(&g));
        let _ = writeln!(
            out,
            "      {against:<9} {}",
            w.reference.as_ref().map_or("-".into(), fmt_px)
        );
        let _ = writeln!(
            out,
            "      diff      {}",
            w.diff.as_ref().map_or("-".into(), fmt_px)
        );
        let _ = writeln!(
            out,
            "      bound     {}",
            w.bound.as_ref().map_or("-".into(), |b| format!(
                "({:.1e}, {:.1e}, {:.1e}, {:.1e})",
                b[0], b[1], b[2], b[3]
            ))
        );
    }
}

fn fmt_px(v: &[f64; 4]) -> String {
    format!("({:.6}, {:.6}, {:.6}, {:.6})", v[0], v[1], v[2], v[3])
}
