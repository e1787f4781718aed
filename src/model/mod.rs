//! The vocabulary shared by the manifest, the scenes and the reference:
//! the lighting model a program declares, and the scene quantities a
//! uniform reads. It imports nothing of the crate.

mod lighting;
pub mod quantity;

pub use lighting::{
    AlphaOut, Ambient, CutoffTest, GlModel, Guard, LightKind, LightingModel, Shading, SpecularForm,
    SpecularGate, Term, TextureMode, TextureModel,
};
