//! The text of a translate run's OpenGL cross-check.

use std::fmt::Write;

use crate::acceptance::{AcceptanceReport, Disagreement, GlVerdict};

use super::render_diagnostics;

pub fn acceptance_text(r: &AcceptanceReport) -> String {
    let mut s = String::new();
    let count = |v: GlVerdict| r.shaders.iter().filter(|a| a.gl == v).count();
    let kind = |k: Disagreement| {
        r.disagreements()
            .filter(|a| a.disagreement == Some(k))
            .count()
    };
    let _ = writeln!(s, "\nOpenGL: {}", r.version);
    for a in r.disagreements() {
        let what = match a.disagreement {
            Some(Disagreement::GlRejects) => "OpenGL rejects, translated",
            _ => "OpenGL compiles, refused",
        };
        let _ = writeln!(s, "{what:<28}{}", a.file.display());
        for line in render_diagnostics(&a.diagnostics).lines() {
            s.push_str(if line.is_empty() { "" } else { "    " });
            s.push_str(line);
            s.push('\n');
        }
    }
    for a in r.shaders.iter().filter(|a| a.gl == GlVerdict::NotRun) {
        for d in &a.diagnostics {
            let _ = writeln!(s, "{:<28}{}", "OpenGL did not run", d.message);
        }
    }
    let _ = writeln!(
        s,
        "OpenGL compiled {} of {} shaders, rejected {}, did not run {}; {} rejected by OpenGL \
         but translated, {} compiled by OpenGL but refused",
        count(GlVerdict::Compiled),
        r.shaders.len(),
        count(GlVerdict::Rejected),
        count(GlVerdict::NotRun),
        kind(Disagreement::GlRejects),
        kind(Disagreement::GlAccepts),
    );
    s
}
