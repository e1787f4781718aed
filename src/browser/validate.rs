//! Translations judged by the browser's compiler: a module Tint rejects
//! fails its shader, with Tint's messages as diagnostics at the GLSL
//! declaration (the function or block) the WGSL line belongs to.

use crate::diag::{Code, Diagnostic, Location, Severity};
use crate::jobs::{ShaderOutcome, Status};

use super::{Adapter, Browser, Error, Kind, Message};

/// Compiles every translated outcome's WGSL in one batch. A module with an
/// error fails its outcome; warnings are kept as warnings.
pub fn validate(browser: &mut Browser, outcomes: &mut [ShaderOutcome]) -> Result<(), Error> {
    let judged: Vec<usize> = outcomes
        .iter()
        .enumerate()
        .filter(|(_, o)| o.status == Status::Translated && o.translation.is_some())
        .map(|(i, _)| i)
        .collect();
    let modules: Vec<&str> = judged
        .iter()
        .filter_map(|&i| outcomes[i].translation.as_ref().map(|t| t.wgsl.as_str()))
        .collect();
    let results = browser.compile(&modules)?;
    let adapter = browser.adapter().clone();
    for (&i, messages) in judged.iter().zip(results) {
        let o = &mut outcomes[i];
        let diags = diagnostics(o, &messages, &adapter);
        if diags.iter().any(Diagnostic::is_error) {
            o.status = Status::Failed;
        }
        o.diagnostics.extend(diags);
    }
    Ok(())
}

/// Tint's messages as diagnostics: each error or warning one, the
/// information after it (where the non-uniform value comes from) its
/// notes.
fn diagnostics(o: &ShaderOutcome, messages: &[Message], adapter: &Adapter) -> Vec<Diagnostic> {
    let Some(t) = &o.translation else {
        return Vec::new();
    };
    let wgsl = &t.wgsl;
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
        let location = o
            .ported
            .as_ref()
            .and_then(|p| crate::translate::declaration_of(p, wgsl, offset(wgsl, m.line, m.column)))
            .unwrap_or_else(|| Location::file(o.job.path.display().to_string()));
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
