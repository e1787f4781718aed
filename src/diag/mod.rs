//! Diagnostics: plain data that every stage returns, rendered once at the edge.
//!
//! A diagnostic always names a file and a line of the *original* source.

use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term;
use serde::Serialize;

pub use crate::source::Location;
use crate::source::SourceFile;

mod code;
pub use code::{Category, Code};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Note,
    Warning,
    Error,
}

/// A secondary place that explains the primary one.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Related {
    pub location: Location,
    pub message: String,
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Diagnostic {
    pub severity: Severity,
    /// The check that raised it (shown as e.g. `port::unsupported`).
    pub code: Code,
    pub message: String,
    pub location: Location,
    /// Text attached to the primary label.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub label: String,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub related: Vec<Related>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

impl Diagnostic {
    pub fn new(
        severity: Severity,
        code: Code,
        message: impl Into<String>,
        location: Location,
    ) -> Self {
        Self {
            severity,
            code,
            message: message.into(),
            location,
            label: String::new(),
            related: Vec::new(),
            notes: Vec::new(),
        }
    }

    pub fn error(code: Code, message: impl Into<String>, location: Location) -> Self {
        Self::new(Severity::Error, code, message, location)
    }

    pub fn warning(code: Code, message: impl Into<String>, location: Location) -> Self {
        Self::new(Severity::Warning, code, message, location)
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = label.into();
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    pub fn with_related(mut self, location: Location, message: impl Into<String>) -> Self {
        self.related.push(Related {
            location,
            message: message.into(),
        });
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// The exit status of a command that ends with these diagnostics: that of
/// the worst category among the errors (bad input over findings), 0 when
/// there is no error.
pub fn exit_status(diags: &[Diagnostic]) -> i32 {
    diags
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.code.category().exit_status())
        .max()
        .unwrap_or(0)
}

/// Whether any error is bad input (the command cannot judge the target).
pub fn is_bad_input(diags: &[Diagnostic]) -> bool {
    diags
        .iter()
        .any(|d| d.is_error() && matches!(d.code.category(), Category::Input | Category::Output))
}

/// Renders diagnostics as a person reads them in a terminal (no colour: the
/// output is also what snapshots record). `sources` supplies the excerpts.
pub fn render(diags: &[Diagnostic], sources: &[&SourceFile]) -> String {
    let mut files = SimpleFiles::new();
    let mut ids: Vec<(String, usize)> = Vec::new();
    // A preprocessed source shows the files the user wrote.
    for s in sources.iter().flat_map(|s| s.originals()) {
        if !ids.iter().any(|(n, _)| *n == s.name()) {
            ids.push((s.name(), files.add(s.name(), s.text.clone())));
        }
    }
    let id_of = |name: &str| ids.iter().find(|(n, _)| n == name).map(|(_, id)| *id);
    let mut out = String::new();
    for d in diags {
        match id_of(&d.location.file).filter(|_| d.location.line > 0) {
            Some(id) => {
                let cs = to_codespan(d, id, &id_of);
                // Rendering into memory cannot fail for files we registered;
                // fall back to the plain form if it ever does.
                match term::emit_into_string(&term::Config::default(), &files, &cs) {
                    Ok(s) => out.push_str(&s),
                    Err(_) => out.push_str(&render_plain(d)),
                }
            }
            None => out.push_str(&render_plain(d)),
        }
    }
    out
}

fn severity_word(s: Severity) -> &'static str {
    match s {
        Severity::Note => "note",
        Severity::Warning => "warning",
        Severity::Error => "error",
    }
}

/// One-line form, for diagnostics without an excerpt.
pub fn render_plain(d: &Diagnostic) -> String {
    let mut s = format!(
        "{}[{}]: {}\n  --> {}\n",
        severity_word(d.severity),
        d.code,
        d.message,
        d.location
    );
    for r in &d.related {
        s.push_str(&format!("  --> {}: {}\n", r.location, r.message));
    }
    for n in &d.notes {
        s.push_str(&format!("  = {n}\n"));
    }
    s.push('\n');
    s
}

fn to_codespan(
    d: &Diagnostic,
    id: usize,
    id_of: &dyn Fn(&str) -> Option<usize>,
) -> CsDiagnostic<usize> {
    let sev = match d.severity {
        Severity::Note => codespan_reporting::diagnostic::Severity::Note,
        Severity::Warning => codespan_reporting::diagnostic::Severity::Warning,
        Severity::Error => codespan_reporting::diagnostic::Severity::Error,
    };
    let mut labels = vec![Label::primary(id, d.location.range.clone()).with_message(&d.label)];
    let mut notes = d.notes.clone();
    for r in &d.related {
        match id_of(&r.location.file).filter(|_| r.location.line > 0) {
            Some(rid) => labels
                .push(Label::secondary(rid, r.location.range.clone()).with_message(&r.message)),
            None => notes.push(format!("{}: {}", r.location, r.message)),
        }
    }
    CsDiagnostic::new(sev)
        .with_code(d.code.as_str())
        .with_message(&d.message)
        .with_labels(labels)
        .with_notes(notes)
}
