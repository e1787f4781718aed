//! The text form of a `check --probe` run: a line per stage, then what
//! each failure and each unchecked stage means.

use std::fmt::Write;

use crate::sweep::{Sample, SweepReport, Verdict};

/// A reason on one line (a device error spans several).
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn verdict(v: Verdict) -> &'static str {
    match v {
        Verdict::Pass => "pass",
        Verdict::Fail => "FAIL",
        Verdict::Unchecked => "unchecked",
    }
}

fn sample(s: &Sample) -> String {
    let inputs: Vec<String> = s
        .inputs
        .iter()
        .map(|i| format!("{} = {:?}", i.name, i.value))
        .collect();
    let device = s
        .device
        .map_or("nothing (discarded)".to_string(), |d| format!("{d:e}"));
    let at = s.component.map_or(String::new(), |c| format!(" [{c}]"));
    format!(
        "case {}{at}: expected {:e} within {:e}, device {device} ({}); inputs {}",
        s.case,
        s.expected,
        s.bound,
        s.why,
        if inputs.is_empty() {
            "none".into()
        } else {
            inputs.join(", ")
        }
    )
}

fn ratio(t: Option<&crate::sweep::Tally>) -> String {
    match t.and_then(|t| t.worst.as_ref()) {
        None => "-".into(),
        Some(w) if w.ratio.is_finite() => format!("{:.3}", w.ratio),
        Some(_) => "inf".into(),
    }
}

pub fn sweep_text(r: &SweepReport) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "device: {}; {} cases per stage, seed {} (repeat with --seed {})",
        r.adapter, r.cases_per_stage, r.seed, r.seed
    );
    if let Some(why) = &r.gl_unavailable {
        let _ = writeln!(
            out,
            "OpenGL: did not run ({why}); the device alone is judged"
        );
    }
    let _ = writeln!(
        out,
        "{:<9} {:<44} {:>5} {:>6} {:>4} {:>6} {:>4} {:>5} {:>5} {:>9} {:>9}",
        "verdict",
        "shader",
        "cases",
        "wgpu",
        "mism",
        "gl",
        "mism",
        "unst",
        "ambig",
        "err/bd",
        "gl err/bd"
    );
    for s in &r.shaders {
        let t = &s.tally;
        let (gp, gm) =
            s.gl.as_ref()
                .map_or(("-".to_string(), "-".to_string()), |g| {
                    (g.passed.to_string(), g.mismatched.to_string())
                });
        let _ = writeln!(
            out,
            "{:<9} {:<44} {:>5} {:>6} {:>4} {:>6} {:>4} {:>5} {:>5} {:>9} {:>9}",
            verdict(s.verdict),
            s.file,
            s.cases,
            t.passed,
            t.mismatched,
            gp,
            gm,
            t.unstable,
            t.ambiguous,
            ratio(Some(t)),
            ratio(s.gl.as_ref())
        );
    }
    for s in r.shaders.iter().filter(|s| s.verdict == Verdict::Fail) {
        let _ = writeln!(
            out,
            "\nFAIL {}: {}",
            s.file,
            s.reason.as_deref().unwrap_or("")
        );
        for m in &s.tally.mismatches {
            let _ = writeln!(out, "  wgpu {}", sample(m));
        }
        for m in s.gl.iter().flat_map(|g| &g.mismatches) {
            let _ = writeln!(out, "  gl   {}", sample(m));
        }
    }
    let unchecked: Vec<_> = r
        .shaders
        .iter()
        .filter(|s| s.verdict == Verdict::Unchecked)
        .collect();
    if !unchecked.is_empty() {
        let _ = writeln!(out, "\nunchecked, never passed:");
        for s in unchecked {
            let _ = writeln!(
                out,
                "  {}: {}",
                s.file,
                one_line(s.reason.as_deref().unwrap_or("-"))
            );
        }
    }
    let unjudged: Vec<_> = r
        .shaders
        .iter()
        .filter(|s| s.verdict != Verdict::Unchecked && s.gl.is_none() && r.gl_unavailable.is_none())
        .collect();
    if !unjudged.is_empty() {
        let _ = writeln!(
            out,
            "\nOpenGL did not judge {} of the checked stages (the device alone did):",
            unjudged.len()
        );
        let mut reasons: Vec<(String, Vec<&str>)> = Vec::new();
        for s in unjudged {
            let why = one_line(s.gl_reason.as_deref().unwrap_or("-"));
            match reasons.iter_mut().find(|(r, _)| *r == why) {
                Some((_, files)) => files.push(&s.file),
                None => reasons.push((why, vec![&s.file])),
            }
        }
        for (why, files) in reasons {
            let more = files.len().saturating_sub(3);
            let shown = files[..files.len().min(3)].join(", ");
            let tail = if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            };
            let _ = writeln!(out, "  [{}] {why}: {shown}{tail}", files.len());
        }
    }
    let count = |v| r.shaders.iter().filter(|s| s.verdict == v).count();
    let _ = writeln!(
        out,
        "\n{} stages: {} pass, {} fail, {} unchecked",
        r.shaders.len(),
        count(Verdict::Pass),
        count(Verdict::Fail),
        count(Verdict::Unchecked)
    );
    out
}
