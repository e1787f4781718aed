//! The browsable report of a `check --probe` run: one static page, a row
//! per stage, and for each stage its worst and mismatched cases with their
//! inputs and the three values: the evaluation of the port's IR (with the
//! bound an f32 device may be off by), the device's and OpenGL's.

use std::fmt::Write;

use super::html::{esc, STYLE};
use crate::sweep::{Sample, StageResult, SweepReport, Tally, Verdict};

fn verdict(v: Verdict) -> &'static str {
    match v {
        Verdict::Pass => "pass",
        Verdict::Fail => "fail",
        Verdict::Unchecked => "unchecked",
    }
}

fn ratio(t: Option<&Tally>) -> String {
    match t.and_then(|t| t.worst.as_ref()) {
        None => "-".into(),
        Some(w) if w.ratio.is_finite() => format!("{:.3}", w.ratio),
        Some(_) => "inf".into(),
    }
}

/// A side's value of a kept case; `None` means it drew nothing there,
/// unless `known` is false: that side's value is not kept (it did not
/// judge the stage, or a vertex stage's other side, whose outputs are
/// read back per location).
fn value(v: Option<f32>, known: bool) -> String {
    match (v, known) {
        (Some(v), _) => format!("{v:e}"),
        (None, true) => "nothing drawn".into(),
        (None, false) => "&ndash;".into(),
    }
}

/// Text cells, left-aligned beside the numbers.
const MORE_STYLE: &str = "td.t { text-align: left; }";

fn summary_row(out: &mut String, i: usize, s: &StageResult) {
    let t = &s.tally;
    let gl = match (&s.gl, &s.gl_reason) {
        (Some(g), _) => format!("{} passed, {} mismatched", g.passed, g.mismatched),
        (None, Some(why)) => format!("not judged: {why}"),
        (None, None) => "-".into(),
    };
    let _ = write!(
        out,
        "<tr class=\"{v}\"><td><a href=\"#s{i}\">{}</a></td><td>{:?}</td><td>{v}</td><td>{}</td>\
         <td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"t\">{}</td><td>{}</td></tr>",
        esc(&s.file),
        s.stage,
        s.cases,
        t.passed,
        t.mismatched,
        t.unstable,
        t.ambiguous,
        ratio(Some(t)),
        esc(&gl),
        ratio(s.gl.as_ref()),
        v = verdict(s.verdict),
    );
}

/// One kept case: who drew which value, against the evaluation. `other`:
/// whether the other side's value is kept in the sample.
fn sample_row(out: &mut String, side: &str, s: &Sample, other: bool) {
    let inputs: Vec<String> = s
        .inputs
        .iter()
        .map(|i| format!("{} = {:?}", i.name, i.value))
        .collect();
    let (device, gl) = match side {
        "device" => (value(s.device, true), value(s.other, other)),
        _ => (value(s.other, other), value(s.device, true)),
    };
    let ratio = if s.ratio.is_finite() {
        format!("{:.3}", s.ratio)
    } else {
        "inf".into()
    };
    let _ = write!(
        out,
        "<tr><td>{side}</td><td>{}</td><td>{}</td><td class=\"t\">{}</td>\
         <td>{:.9e} &plusmn; {:.2e}</td><td>{device}</td><td>{gl}</td><td>{ratio}</td>\
         <td>{}</td></tr>",
        s.case,
        s.component.map_or("all".into(), |c| c.to_string()),
        esc(&inputs.join(", ")),
        s.expected,
        s.bound,
        esc(&s.why),
    );
}

fn stage_section(out: &mut String, i: usize, s: &StageResult) {
    let _ = write!(
        out,
        "<section id=\"s{i}\"><h2>{} ({:?}): {}</h2>",
        esc(&s.file),
        s.stage,
        verdict(s.verdict)
    );
    if let Some(why) = &s.reason {
        let _ = write!(out, "<p>{}</p>", esc(why));
    }
    let sides = [("device", Some(&s.tally)), ("OpenGL", s.gl.as_ref())];
    let kept: Vec<(&str, &Sample)> = sides
        .iter()
        .filter_map(|(side, t)| t.map(|t| (*side, t)))
        .flat_map(|(side, t)| t.mismatches.iter().chain(&t.worst).map(move |m| (side, m)))
        .collect();
    if kept.is_empty() {
        out.push_str(if s.tally.passed > 0 {
            "<p>No output component compared: only whether each case's point was drawn.</p>\
             </section>"
        } else {
            "<p>No case judged.</p></section>"
        });
        return;
    }
    // The fragment sweep keeps the other side's value in each sample.
    let other = s.gl.is_some() && s.stage == crate::Stage::Fragment;
    out.push_str(
        "<table><tr><th>judged</th><th>case</th><th>component</th><th>inputs</th>\
         <th>evaluation &plusmn; bound</th><th>device</th><th>OpenGL</th>\
         <th>error / bound</th><th>why</th></tr>",
    );
    for (side, m) in kept {
        sample_row(out, side, m, other);
    }
    out.push_str("</table></section>");
}

/// The page of a probe run: failing stages first, then unchecked, then
/// passes.
pub fn sweep_html(r: &SweepReport) -> String {
    let mut stages: Vec<&StageResult> = r.shaders.iter().collect();
    stages.sort_by_key(|s| match s.verdict {
        Verdict::Fail => 0,
        Verdict::Unchecked => 1,
        Verdict::Pass => 2,
    });
    let count = |v: Verdict| r.shaders.iter().filter(|s| s.verdict == v).count();
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>shadercheck check --probe</title><style>{STYLE}{MORE_STYLE}</style></head><body>\
         <h1>shadercheck check --probe</h1><p id=\"totals\">{} stages: {} passed, {} failed, \
         {} unchecked; {} cases a stage, seed {} (repeat with <code>--seed {}</code>). \
         Device: {}. OpenGL: {}.</p>",
        r.shaders.len(),
        count(Verdict::Pass),
        count(Verdict::Fail),
        count(Verdict::Unchecked),
        r.cases_per_stage,
        r.seed,
        r.seed,
        esc(&r.adapter),
        esc(r
            .gl_unavailable
            .as_deref()
            .map_or("judged where it could", |w| w)),
    );
    out.push_str(
        "<table><tr><th>shader</th><th>stage</th><th>verdict</th><th>cases</th>\
         <th>device passed</th><th>mismatched</th><th>unstable</th><th>ambiguous</th>\
         <th>worst error / bound</th><th>OpenGL</th><th>OpenGL worst</th></tr>",
    );
    for (i, s) in stages.iter().enumerate() {
        summary_row(&mut out, i, s);
    }
    out.push_str("</table>");
    for (i, s) in stages.iter().enumerate() {
        stage_section(&mut out, i, s);
    }
    out.push_str("</body></html>\n");
    out
}
