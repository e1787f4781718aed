//! Tint's messages about a translation as diagnostics: at the GLSL
//! declaration (the function or block) the WGSL line belongs to, with
//! Tint's own line and excerpt.

use std::path::Path;

use crate::diag::{Code, Diagnostic, Location, Severity};
use crate::port::Ported;

use super::{Adapter, Kind, Message};

/// Tint's messages about `wgsl` (the translation of `ported`, read from
/// `file`) as diagnostics: each error or warning one, the information
/// after it (where a non-uniform value comes from) its notes.
pub fn diagnostics(
    ported: Option<&Ported>,
    wgsl: &str,
    file: &Path,
    messages: &[Message],
    adapter: &Adapter,
) -> Vec<Diagnostic> {
    let mut out: Vec<Diagnostic> = Vec::new();
    for m in messages {
        let at = format!(
            "WGSL {}:{}: {}{}",
            m.line,
            m.column,
            m.message,
            excerpt(wgsl, m.line)
        );
        let (severity, code) = match m.kind {
            Kind::Error => (Severity::Error, Code::BrowserRejects),
            Kind::Warning => (Severity::Warning, Code::BrowserWarns),
            Kind::Info => {
                if let Some(last) = out.pop() {
                    out.push(last.with_note(at));
                }
                continue;
            }
        };
        let location = ported
            .and_then(|p| crate::translate::declaration_of(p, wgsl, offset(wgsl, m.line, m.column)))
            .unwrap_or_else(|| Location::file(file.display().to_string()));
        let what = if severity == Severity::Error {
            "rejects"
        } else {
            "warns about"
        };
        out.push(
            Diagnostic::new(
                severity,
                code,
                format!(
                    "the browser's WebGPU (Tint in {}, {} {}) {what} the emitted WGSL: {}",
                    adapter.browser, adapter.vendor, adapter.architecture, m.message
                ),
                location,
            )
            .with_note(at),
        );
    }
    out
}

/// The byte offset of a 1-based line and column (in UTF-16 units, as the
/// browser counts; the WGSL naga writes is ASCII).
fn offset(text: &str, line: u32, column: u32) -> usize {
    let start: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1) as usize)
        .map(str::len)
        .sum();
    (start + column.saturating_sub(1) as usize).min(text.len())
}

fn excerpt(text: &str, line: u32) -> String {
    text.lines()
        .nth(line.saturating_sub(1) as usize)
        .map(|l| format!("\n    {}", l.trim()))
        .unwrap_or_default()
}
