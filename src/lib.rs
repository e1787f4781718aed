//! shadercheck: port legacy GLSL to WGSL and SPIR-V with naga, check its
//! uniform layouts, and prove the port right on a real GPU.
//!
//! The data flow, one module per stage: [`preprocess`] (includes and
//! macros, every byte's origin kept) -> [`port`] (legacy GLSL to GLSL 450
//! with a source map) -> [`mod@translate`] (naga: parse, validate, WGSL and
//! SPIR-V out, the WGSL read back) -> [`program`] (both stages, linked and
//! reflected) -> [`layout`] (std140 against what the WGSL reads); with the
//! `gpu` feature, `render` (wgpu) and `check` (the frame against the CPU
//! `reference` and against the original GLSL on OpenGL) -> `report`.
//! [`corpus`] reads the manifest that pairs shaders into programs and
//! [`diag`] carries every diagnostic to the file and line the user wrote.
//!
//! The calls a program or a test makes are at the top: [`translate()`]
//! and [`translate_program`] for shaders in files or in memory, and, with
//! the `gpu` feature, `Checker` for scenes and [`testing`] for snapshot
//! tests.
//!
//! ```
//! use shadercheck::{translate, Shader, Stage, TranslateOptions};
//!
//! let legacy = "#version 120\n\
//!               varying vec3 normal;\n\
//!               void main() { gl_FragColor = vec4(normalize(normal), 1.0); }\n";
//! let shader = Shader::new("normal.frag", Stage::Fragment, legacy);
//! let out = translate(&shader, &TranslateOptions::default()).unwrap();
//! assert!(out.wgsl.contains("@fragment"));
//! // Every rewrite is listed with the line it came from.
//! assert!(out.rewrites.iter().any(|r| r.line == 2 && r.what.contains("`varying` -> `in`")));
//!
//! // A shader that does not translate says where, at the line written.
//! let broken = Shader::new("broken.frag", Stage::Fragment, "#version 120\nvoid main() { x = 1.0; }\n");
//! let err = translate(&broken, &TranslateOptions::default()).unwrap_err();
//! assert!(err.to_string().contains("broken.frag:2"));
//! ```

// Errors are rich diagnostics (message, location, notes); they are the cold
// path, so their size does not matter and boxing them would only add noise.
#![allow(clippy::result_large_err)]

mod api;
pub use api::{
    translate, translate_program, Diagnostics, ProgramTranslation, Shader, TranslateOptions,
    Translated,
};
#[cfg(feature = "gpu")]
pub use api::{CheckResult, Checker, Verdict};

#[cfg(feature = "gpu")]
pub mod acceptance;
#[cfg(feature = "browser")]
pub mod browser;
#[cfg(feature = "gpu")]
pub mod calibrate;
#[cfg(feature = "gpu")]
pub mod cases;
#[cfg(feature = "gpu")]
pub mod check;
#[cfg(feature = "gpu")]
pub mod compare;
pub mod corpus;
pub mod diag;
pub mod ff;
pub mod ffgen;
#[cfg(feature = "gpu")]
pub mod gl;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod interface;
#[cfg(feature = "gpu")]
pub mod interp;
pub mod jobs;
pub mod layout;
pub mod model;
pub mod pack;
pub mod port;
pub mod preprocess;
#[cfg(feature = "gpu")]
pub mod probe;
pub mod program;
#[cfg(feature = "gpu")]
pub mod reference;
pub mod reflect;
#[cfg(feature = "gpu")]
pub mod render;
#[cfg(feature = "gpu")]
pub mod report;
pub mod rules;
pub mod scene;
pub mod source;
#[cfg(feature = "gpu")]
pub mod stability;
#[cfg(feature = "gpu")]
pub mod sweep;
pub mod testing;
#[cfg(feature = "gpu")]
pub mod tradeoff;
pub mod translate;
pub mod types;

use serde::Serialize;
use std::path::Path;

/// A pipeline stage of the corpus.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Vertex,
    Fragment,
}

impl Stage {
    /// The stage a file's extension names (`.vert`, `.frag`, and the common `.vs`/`.fs`).
    pub fn from_path(path: &Path) -> Option<Stage> {
        match path.extension()?.to_str()? {
            "vert" | "vs" | "vsh" | "vertexshader" => Some(Stage::Vertex),
            "frag" | "fs" | "fsh" | "fragmentshader" => Some(Stage::Fragment),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Stage::Vertex => "vertex",
            Stage::Fragment => "fragment",
        }
    }

    pub fn naga(self) -> naga::ShaderStage {
        match self {
            Stage::Vertex => naga::ShaderStage::Vertex,
            Stage::Fragment => naga::ShaderStage::Fragment,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Stage;
    use std::path::Path;

    #[test]
    fn the_stage_comes_from_the_extensions_tutorial_code_uses() {
        let stage = |p: &str| Stage::from_path(Path::new(p));
        for p in ["a.vert", "a.vs", "a.vsh", "Simple.vertexshader"] {
            assert_eq!(stage(p), Some(Stage::Vertex), "{p}");
        }
        for p in ["a.frag", "a.fs", "a.fsh", "Simple.fragmentshader"] {
            assert_eq!(stage(p), Some(Stage::Fragment), "{p}");
        }
        assert_eq!(stage("a.glsl"), None);
        assert_eq!(stage("a.gs"), None);
    }
}
