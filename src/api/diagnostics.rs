//! The error of the face's calls: diagnostics with the sources to render
//! their excerpts from.

use crate::diag::{Category, Diagnostic};
use crate::source::SourceFile;

/// Why a call failed: diagnostics at the lines the user wrote. `Display`
/// renders them with their excerpts, as the CLI prints them.
#[derive(Debug, Clone)]
pub struct Diagnostics {
    /// Errors first where any, each at the file and line it names.
    pub diagnostics: Vec<Diagnostic>,
    sources: Vec<SourceFile>,
}

impl Diagnostics {
    pub(crate) fn new(diagnostics: Vec<Diagnostic>) -> Self {
        Diagnostics {
            diagnostics,
            sources: Vec::new(),
        }
    }

    pub(crate) fn with_sources(diagnostics: Vec<Diagnostic>, sources: &[&SourceFile]) -> Self {
        Diagnostics {
            diagnostics,
            sources: sources.iter().map(|s| (*s).clone()).collect(),
        }
    }

    /// The category of the gravest error (bad input, a shader defect, a
    /// layout fault, ...): what decides the handling, as the CLI's exit
    /// status does.
    pub fn category(&self) -> Option<Category> {
        let errors = self.diagnostics.iter().filter(|d| d.is_error());
        errors
            .map(|d| d.code.category())
            .max_by_key(|c| c.exit_status())
    }
}

impl std::fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let sources: Vec<&SourceFile> = self.sources.iter().collect();
        f.write_str(crate::diag::render(&self.diagnostics, &sources).trim_end())
    }
}

impl std::error::Error for Diagnostics {}
