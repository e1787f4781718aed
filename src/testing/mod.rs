//! Snapshot tests of a user's shaders, one line each. The helpers return
//! text or plain data with nothing in it that changes from run to run or
//! machine to machine (no timings, no absolute paths, no adapter name),
//! for `insta` or any other snapshot tool in the user's crate:
//!
//! ```
//! # std::env::set_current_dir(env!("CARGO_MANIFEST_DIR")).unwrap();
//! let wgsl = shadercheck::testing::wgsl("examples/snapshot-tests/shaders/basic.frag");
//! assert!(wgsl.contains("@fragment"));
//! // In a test: insta::assert_snapshot!(shadercheck::testing::wgsl("shaders/basic.frag"));
//! ```
//!
//! A shader is translated as `shadercheck translate FILE` translates it:
//! in the context of its program where a `programs.toml` beside it names
//! one (bindings and locations shared with the other stage), else alone.
//! A helper that asserts panics with the diagnostics as the CLI prints
//! them.

#![deny(missing_docs)]

#[cfg(feature = "gpu")]
mod check;
mod translate;

#[cfg(feature = "gpu")]
pub use check::{check, check_summary, CheckSnapshot};
pub use translate::{diagnostics, translation, wgsl, TranslationSnapshot};
