//! shadercheck: port legacy GLSL to WGSL and SPIR-V with naga, check its
//! uniform layouts, and prove the port right on a real GPU.
//!
//! The data flow, one module per stage:
//! [`port`] (legacy GLSL -> GLSL 450 + source map) -> [`translate`] (naga:
//! parse, validate, WGSL/SPIR-V out, WGSL round trip). [`corpus`] reads the
//! manifest that pairs shaders into programs; [`diag`] and [`source`] carry
//! diagnostics back to the file and line the user wrote.

// Errors are rich diagnostics (message, location, notes); they are the cold
// path, so their size does not matter and boxing them would only add noise.
#![allow(clippy::result_large_err)]

pub mod acceptance;
pub mod calibrate;
pub mod cases;
pub mod check;
pub mod cli;
pub mod compare;
pub mod corpus;
pub mod diag;
pub mod gl;
pub mod gpu;
pub mod interface;
pub mod interp;
pub mod jobs;
pub mod layout;
pub mod pack;
pub mod port;
pub mod preprocess;
pub mod probe;
pub mod program;
pub mod reference;
pub mod reflect;
pub mod render;
pub mod report;
pub mod rules;
pub mod scene;
pub mod source;
pub mod stability;
pub mod sweep;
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
