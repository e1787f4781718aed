//! The `shadercheck` command: the CLI wires the library's stages (`cli/`);
//! the work is the library's.

// Errors are rich diagnostics, the cold path, as in the library.
#![allow(clippy::result_large_err)]

mod cli;

fn main() {
    std::process::exit(cli::run_with_stack());
}
