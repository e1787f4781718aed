//! The text form of `tradeoff`: the sweep's points, the fixed-function
//! group, and the findings.

use std::fmt::Write;

/// The trade-off table, then the findings.
pub fn tradeoff_text(r: &crate::tradeoff::TradeoffReport) -> String {
    let mut out = format!(
        "tradeoff on {} ({}); GPU time: {}\n",
        r.adapter.name, r.adapter.driver, r.timer
    );
    if !r.points.is_empty() {
        points(&mut out, r);
    }
    if !r.fixed_function.is_empty() {
        fixed_function(&mut out, &r.fixed_function);
    }
    let _ = writeln!(out, "\nfindings:");
    for f in &r.findings {
        let _ = writeln!(out, "- {f}");
    }
    out
}

/// The fixed-function group: per state, the generated program and the
/// übershader.
fn fixed_function(out: &mut String, ff: &[crate::tradeoff::FfPoint]) {
    let _ = writeln!(
        out,
        "\nfixed function: the generated program against the übershader\n{:<14} {:<10} {:>12} {:>24} {:>8} {:>9}",
        "state", "program", "IR (v + f)", "gpu ms (min-max)", "wall ms", "max diff"
    );
    for p in ff {
        let _ = writeln!(
            out,
            "{:<14} {:<10} {:>12} {:>24} {:>8.2} {:>9.1e}",
            p.scene,
            p.program,
            format!("{} + {}", p.expressions[0], p.expressions[1]),
            format!(
                "{:.2} ({:.2}-{:.2})",
                p.gpu_ms.median, p.gpu_ms.min, p.gpu_ms.max
            ),
            p.wall_ms.median,
            p.max_diff
        );
    }
}

fn points(out: &mut String, r: &crate::tradeoff::TradeoffReport) {
    let _ = writeln!(
        out,
        "{:<24} {:<28} {:>6} {:>7} {:>17} {:>8} {:>9} {:>8} {:>8} {:>8} {:>8} {:>6}  pareto",
        "group",
        "point",
        "size",
        "tris",
        "gpu ms (min-max)",
        "wall ms",
        "ref ms",
        "max err",
        "mean",
        "p99",
        "peak",
        "shift"
    );
    for p in &r.points {
        let what = match &p.spec.subject {
            crate::tradeoff::Subject::Gpu { program } => {
                format!("{program} {}", p.spec.mesh.name())
            }
            crate::tradeoff::Subject::Reference { reference } => {
                format!("reference {}", crate::tradeoff::sweep_kind(*reference))
            }
        };
        let gpu = p.gpu_ms.map_or("-".to_string(), |t| {
            format!("{:.2} ({:.2}-{:.2})", t.median, t.min, t.max)
        });
        let _ = writeln!(
            out,
            "{:<24} {:<28} {:>6} {:>7} {:>17} {:>8} {:>9.2} {:>8.5} {:>8.5} {:>8.5} {:>+8.4} {:>6.1}  {}",
            p.spec.group,
            what,
            p.spec.size,
            p.triangles,
            gpu,
            p.wall_ms.map_or("-".to_string(), |t| format!("{:.2}", t.median)),
            p.reference_ms.median,
            p.error.max,
            p.error.mean,
            p.error.p99,
            p.error.peak_error,
            p.error.peak_shift,
            if p.pareto { "*" } else { "" }
        );
    }
}
