//! The text form of the `layout` command's report.

use super::render_diagnostics;
use crate::diag;

fn opt(v: Option<u32>) -> String {
    v.map_or("-".into(), |x| x.to_string())
}

/// The text form of `layout`: per program, per block, one row per member.
pub fn layout_text(r: &crate::layout::LayoutReport) -> String {
    let mut s = String::new();
    for p in &r.programs {
        s.push_str(&match (p.vertex.is_empty(), p.fragment.is_empty()) {
            (false, true) => format!("shader {} (vertex, alone: no interface check)\n", p.vertex),
            (true, false) => format!(
                "shader {} (fragment, alone: no interface check)\n",
                p.fragment
            ),
            _ => format!("program {}: {} + {}\n", p.name, p.vertex, p.fragment),
        });
        for b in &p.blocks {
            let stages: Vec<&str> = b.stages.iter().map(|st| st.name()).collect();
            let what = if b.id.gathered {
                " (gathered loose uniforms)"
            } else {
                ""
            };
            s.push_str(&format!(
                "  block {}{what}: binding {}, {} ({})\n",
                b.id.name,
                b.id.binding,
                stages.join(" + "),
                b.declared.join(", ")
            ));
            s.push_str(&format!(
                "    size: std140 {}, WGSL binding {}, naga IR {}, glslang {}\n",
                b.std140_size,
                opt(b.wgsl_size),
                opt(b.naga_size),
                opt(b.glslang_size)
            ));
            let mut rows = vec![[
                "offset".to_string(),
                "size".into(),
                "type".into(),
                "member".into(),
                "naga".into(),
                "wgsl".into(),
                "glslang".into(),
                "".into(),
            ]];
            for m in &b.members {
                let name = match &m.internal {
                    Some(i) => format!("{} (as {i})", m.name),
                    None => m.name.clone(),
                };
                rows.push([
                    m.std140.offset.to_string(),
                    m.std140.layout.size.to_string(),
                    m.ty.clone(),
                    name,
                    opt(m.naga.map(|x| x.offset)),
                    opt(m.wgsl.map(|x| x.offset)),
                    opt(m.glslang),
                    if m.agrees {
                        "ok".into()
                    } else {
                        "MISMATCH".into()
                    },
                ]);
            }
            s.push_str(&table(&rows, "    "));
        }
        if !p.resources.is_empty() {
            s.push_str("  textures and samplers (split from combined samplers)\n");
            let mut rows = vec![[
                "binding".to_string(),
                "declared".into(),
                "as".into(),
                "naga IR".into(),
                "stages".into(),
                "".into(),
            ]];
            for r in &p.resources {
                let stages: Vec<&str> = r.stages.iter().map(|st| st.name()).collect();
                let unit = r.unit.map_or(String::new(), |u| format!(" (GL unit {u})"));
                rows.push([
                    format!("{} + {}", r.texture_binding, r.sampler_binding),
                    format!("{} {}{unit}", r.combined, r.name),
                    format!("{} + {}", r.texture, r.sampler),
                    format!(
                        "{} + {}",
                        r.ir_texture.as_deref().unwrap_or("-"),
                        r.ir_sampler.as_deref().unwrap_or("-")
                    ),
                    stages.join(" + "),
                    if r.agrees {
                        "ok".into()
                    } else {
                        "MISMATCH".into()
                    },
                ]);
            }
            s.push_str(&table(&rows, "    "));
        }
        if !p.interface.is_empty() || !p.unused_outputs.is_empty() {
            s.push_str("  interface (fragment input <- vertex output)\n");
            let mut rows = vec![[
                "location".to_string(),
                "input".into(),
                "type".into(),
                "written by".into(),
                "".into(),
            ]];
            for i in &p.interface {
                rows.push([
                    i.location.to_string(),
                    i.input.clone(),
                    i.ty.clone(),
                    match (&i.output, i.output_location) {
                        (Some(o), Some(l)) => format!("{o} (location {l})"),
                        _ => "nothing".into(),
                    },
                    if i.ok { "ok".into() } else { "ERROR".into() },
                ]);
            }
            for o in &p.unused_outputs {
                rows.push([
                    String::new(),
                    String::new(),
                    String::new(),
                    o.clone(),
                    "unused".into(),
                ]);
            }
            s.push_str(&table(&rows, "    "));
        }
        if !p.diagnostics.is_empty() {
            s.push_str(&indent(&render_diagnostics(&p.diagnostics), "  "));
        }
        s.push('\n');
    }
    if !r.corpus.is_empty() {
        s.push_str("across the corpus\n");
        s.push_str(&indent(&render_diagnostics(&r.corpus), "  "));
    }
    let count = |sev| r.diagnostics().filter(|d| d.severity == sev).count();
    let plural = |n: usize, w: &str| format!("{n} {w}{}", if n == 1 { "" } else { "s" });
    s.push_str(&format!(
        "{}, {}, {}\n",
        plural(r.programs.len(), "program"),
        plural(count(diag::Severity::Error), "error"),
        plural(count(diag::Severity::Warning), "warning")
    ));
    s
}

fn indent(text: &str, by: &str) -> String {
    text.lines()
        .map(|l| {
            if l.is_empty() {
                "\n".to_string()
            } else {
                format!("{by}{l}\n")
            }
        })
        .collect()
}

/// Left-aligned text columns (numbers right-aligned).
fn table<const N: usize>(rows: &[[String; N]], prefix: &str) -> String {
    let mut widths = [0; N];
    for r in rows {
        for (w, c) in widths.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let mut s = String::new();
    for r in rows {
        let mut line = prefix.to_string();
        for (i, (c, w)) in r.iter().zip(widths).enumerate() {
            let numeric = !c.is_empty() && c.chars().all(|ch| ch.is_ascii_digit() || ch == '-');
            if numeric {
                line.push_str(&format!("{c:>w$}"));
            } else {
                line.push_str(&format!("{c:<w$}"));
            }
            if i + 1 < N {
                line.push_str("  ");
            }
        }
        s.push_str(line.trim_end());
        s.push('\n');
    }
    s
}
