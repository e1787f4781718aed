//! The data model of a ported shader: plain data the later stages read.

use std::collections::BTreeMap;
use std::ops::Range;

use serde::Serialize;

use super::scan::Packing;
use crate::diag::{Diagnostic, Location};
use crate::source::{SourceFile, SourceMap};
use crate::types::GlslType;
use crate::Stage;

/// Switches of the port. Everything is on by default; turning a rewrite off
/// exists to show what naga does without it (regression tests).
#[derive(Debug, Clone)]
pub struct PortOptions {
    pub flatten_io_blocks: bool,
    /// Samples in non-uniform control flow made explicit level-0 samples,
    /// which WGSL allows there ([`crate::port::uniformity`]); off only to
    /// show what a browser says of the original's.
    pub explicit_nonuniform_samples: bool,
    /// Include path and predefined macros of the preprocessor, which runs
    /// before the port.
    pub preprocess: crate::preprocess::Options,
    /// A deliberate fault, for the tests that prove `check` catches one.
    #[doc(hidden)]
    pub fault: Option<PortFault>,
}

impl Default for PortOptions {
    fn default() -> Self {
        Self {
            flatten_io_blocks: true,
            explicit_nonuniform_samples: true,
            preprocess: Default::default(),
            fault: None,
        }
    }
}

/// A wrong rewrite the port can be told to make, so that a test can show
/// the oracles see it.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PortFault {
    /// A `float` element of a split per-light array (`gl_LightSource[i]
    /// .spotExponent` stored in a `vec4`) is read one component over: `.y`.
    ShiftSplitElement,
    /// The first `cross(a, b)` of the shader is ported as `-cross(a, b)`: a
    /// sign error in a normal-mapping shader's bitangent.
    NegateCross,
}

/// Bindings and varying locations shared by the stages of one program.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct LinkPlan {
    /// Uniform block name to binding (set 0).
    pub bindings: BTreeMap<String, u32>,
    /// Varying key (`Data.normal` for a block member, else the name) to location.
    pub locations: BTreeMap<String, u32>,
    /// Fragment input key to the vertex output key it reads (from the manifest).
    pub renames: BTreeMap<String, String>,
    /// The fixed-function state the program reads (both stages).
    #[serde(skip_serializing_if = "super::fixed::FixedUse::is_empty")]
    pub fixed: super::fixed::FixedUse,
}

/// What names a uniform block, from the port through reflection to the
/// layout tables (each carries it, none copies it field by field).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct BlockId {
    pub name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instance: Option<String>,
    /// Set 0.
    pub binding: u32,
    /// True for the block the port made of a stage's loose uniforms.
    pub gathered: bool,
}

/// A uniform block of the ported shader: what the GL application fills.
#[derive(Debug, Clone, Serialize)]
pub struct PortedBlock {
    #[serde(flatten)]
    pub id: BlockId,
    pub packing: Packing,
    pub members: Vec<PortedMember>,
    pub location: Location,
}

#[derive(Debug, Clone, Serialize)]
pub struct PortedMember {
    /// Name as the user wrote it.
    pub name: String,
    /// Name in the ported GLSL (and so in naga's IR and the WGSL).
    pub internal: String,
    pub ty: GlslType,
    pub location: Location,
    /// The value a loose uniform's initializer gives it (flat).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub default: Option<Vec<f64>>,
}

/// A stage input or output with its assigned location.
#[derive(Debug, Clone, Serialize)]
pub struct PortedVar {
    /// Matching key across stages: `Block.member` or the variable name.
    pub key: String,
    /// As written: `DataOut.normal` or `position`.
    pub name: String,
    /// Name in the ported GLSL.
    pub internal: String,
    pub ty: GlslType,
    pub location: u32,
    pub qualifiers: Vec<String>,
    pub source: Location,
}

/// A combined sampler split into a texture and a sampler (Vulkan GLSL).
#[derive(Debug, Clone, Serialize)]
pub struct PortedTexture {
    /// As written: `tex`, or an element `tex[1]`.
    pub name: String,
    /// The texture's and the sampler's names in the ported GLSL.
    pub texture: String,
    pub sampler: String,
    /// `texture2D`, and the combined type as written (`sampler2D`).
    pub ty: String,
    pub combined: String,
    /// A depth-comparison sampler.
    pub shadow: bool,
    pub texture_binding: u32,
    pub sampler_binding: u32,
    /// The GL texture unit the declaration names (`layout(binding = N)`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unit: Option<u32>,
    pub location: Location,
}

/// One rewrite, for `translate --explain`.
#[derive(Debug, Clone, Serialize)]
pub struct Rewrite {
    pub line: usize,
    /// The file the line is in, when it is not the shader itself (an
    /// included file).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    pub what: String,
}

#[derive(Debug, Clone)]
pub struct Ported {
    pub stage: Stage,
    pub source: SourceFile,
    /// The GLSL 450 handed to naga.
    pub text: String,
    pub map: SourceMap,
    pub rewrites: Vec<Rewrite>,
    pub blocks: Vec<PortedBlock>,
    pub textures: Vec<PortedTexture>,
    pub inputs: Vec<PortedVar>,
    pub outputs: Vec<PortedVar>,
    pub warnings: Vec<Diagnostic>,
}

impl Ported {
    /// The original location of a byte range of the ported text.
    pub fn original_location(&self, range: Range<usize>) -> Location {
        Location::new(&self.source, self.map.range_to_original(range))
    }
}

/// Name of the block that gathers a stage's loose uniforms.
pub fn gathered_block_name(stage: Stage) -> &'static str {
    match stage {
        Stage::Vertex => "VertexUniforms",
        Stage::Fragment => "FragmentUniforms",
    }
}
