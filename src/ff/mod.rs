//! Fixed-function state to a minimal program: the state a scene enables
//! (`[fixed_function]`) reduces to a [`Key`], and the key generates GLSL
//! 1.30 over GL's built-in state with only the enabled parts
//! ([`generate`]). `program::fixed` makes that a program as the others
//! (ported, translated, its blocks fed from GL's state), `ffgen` writes
//! its files, and `check` draws it and judges it against the CPU and
//! against Mesa's own fixed-function pipeline from the same state with no
//! shader.

mod glsl;
mod key;
pub mod uber;

pub use glsl::{generate, Generated, Part};
pub use key::{Key, LightKey, Lighting, MAX_LIGHTS};
