//! The porting pass: legacy GLSL (1.10 to 4.20) to the Vulkan-flavoured
//! GLSL 450 that naga's GLSL front end accepts.
//!
//! It works on glsl-lang's syntax tree ([`mod@scan`]) and splices edits into the
//! original text ([`edit`]), so every line of the result maps back to the line
//! the user wrote. What it rewrites, and why (see `naga-glsl.md`):
//!
//! - `#version` 1.10-4.20 to 450 (naga accepts only 440-460);
//! - `set = 0, binding = N` on every uniform block, the same N for a block
//!   name in both stages of a program;
//! - `location`s on every stage input and output, matched by name between the
//!   vertex outputs and the fragment inputs of a program (naga silently gives
//!   all of them location 0);
//! - I/O blocks flattened into separate located variables, because naga adds
//!   the members of an instance-named block to the global scope (`normal`
//!   then silently means `DataOut.normal`);
//! - loose uniforms of a stage gathered into one std140 block;
//! - uniform block members renamed where their name collides with another
//!   global (the same naga scoping bug);
//! - `attribute`, `varying`, `gl_FragColor`, `gl_FragData[i]`.

//!
//! The data model of a ported shader is in `model.rs`, the link planner
//! (bindings and locations shared by a program's stages) in `plan.rs`, and
//! the rewrite passes in `rewrite/`, one file per kind of rewrite.

mod calls;
pub mod edit;
pub mod fixed;
mod implicit;
pub mod limits;
mod model;
mod plan;
mod profile;
mod rewrite;
pub mod scan;
mod scope;
pub mod uniformity;

use crate::diag::Diagnostic;
use crate::source::SourceFile;
use crate::Stage;
pub use model::{
    gathered_block_name, BlockId, LinkPlan, PortFault, PortOptions, Ported, PortedBlock,
    PortedMember, PortedTexture, PortedVar, Rewrite,
};
pub use plan::{plan_program, plan_standalone, sampler_key, texture_key};
pub use rewrite::port;
pub use scan::{scan, Packing};

/// Scans and ports a shader on its own.
pub fn port_standalone(
    src: &SourceFile,
    stage: Stage,
    opts: PortOptions,
) -> Result<Ported, Vec<Diagnostic>> {
    let s = scan(src, stage)?;
    let plan = plan_standalone(&s, stage);
    port(src, stage, &s, &plan, opts)
}
