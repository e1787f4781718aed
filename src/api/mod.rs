//! The library's face: what a program or a test calls, over the stages
//! the CLI wires together.

#![deny(missing_docs)]

#[cfg(feature = "gpu")]
mod check;
mod diagnostics;
mod translate;

#[cfg(feature = "gpu")]
pub use crate::check::{CheckResult, Verdict};
#[cfg(feature = "gpu")]
pub use check::Checker;
pub use diagnostics::Diagnostics;
pub use translate::{
    translate, translate_program, ProgramTranslation, Shader, TranslateOptions, Translated,
};
