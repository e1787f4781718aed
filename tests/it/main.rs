//! The integration tests, one binary (each module was a test binary of its
//! own; one link instead of seventeen).

#[macro_use]
mod common;

mod bounds;
mod browser;
mod check;
mod cli;
mod diagnostics;
mod evaluated;
mod ff;
mod fuzz;
mod gl;
mod gpu;
mod layout;
mod layout_emit;
mod metamorphic;
mod modules;
mod port;
mod preprocess;
mod properties;
mod reference;
mod report;
mod scenes;
mod stability;
mod sweep;
mod tradeoff;
mod translate_corpus;
