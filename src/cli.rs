//! The command line: argument parsing and the composition of library stages.
//! Exit codes: 0 success, 1 a shader (or check) has errors, 2 usage or I/O.

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

use crate::diag;
use crate::jobs::{self, Status};
use crate::port::PortOptions;
use crate::report::{self, Targets};

pub const EXIT_OK: i32 = 0;
pub const EXIT_FINDINGS: i32 = 1;
pub const EXIT_USAGE: i32 = 2;

#[derive(Debug, Parser)]
#[command(
    name = "shadercheck",
    version,
    about = "Port legacy GLSL to WGSL/SPIR-V with naga and prove the port right"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Text,
    Json,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum To {
    Wgsl,
    Spirv,
    Both,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Port legacy GLSL and translate it to WGSL and SPIR-V with naga.
    Translate(TranslateArgs),
}

#[derive(Debug, clap::Args)]
pub struct TranslateArgs {
    /// Shader files (.vert, .frag) or directories of them. A directory's
    /// `programs.toml` pairs its shaders into programs.
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// Which outputs to write (with --out-dir).
    #[arg(long, value_enum, default_value_t = To::Wgsl)]
    pub to: To,
    /// Directory for the outputs; without it nothing is written.
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// List every rewrite of the porting pass with the line it came from.
    #[arg(long)]
    pub explain: bool,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Keep I/O blocks as blocks (shows naga's block-member scoping bug).
    #[arg(long, hide = true)]
    pub no_flatten: bool,
}

/// Runs the command line and returns the process exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { EXIT_USAGE } else { EXIT_OK };
        }
    };
    match cli.command {
        Command::Translate(a) => translate(&a),
    }
}

fn fatal(d: &diag::Diagnostic) -> i32 {
    eprint!("{}", diag::render_plain(d));
    EXIT_USAGE
}

fn translate(a: &TranslateArgs) -> i32 {
    let jobs = match jobs::collect(&a.paths) {
        Ok(j) => j,
        Err(d) => return fatal(&d),
    };
    let opts = PortOptions {
        flatten_io_blocks: !a.no_flatten,
    };
    let outcomes: Vec<_> = jobs.iter().map(|j| jobs::translate_job(j, opts)).collect();
    let targets = Targets {
        wgsl: a.to != To::Spirv,
        spirv: a.to != To::Wgsl,
    };
    let mut written = Vec::new();
    for o in &outcomes {
        let mut files = Vec::new();
        if let Some(dir) = &a.out_dir {
            for (path, bytes) in report::outputs(o, dir, targets) {
                if let Err(e) = report::write_atomic(&path, &bytes) {
                    return fatal(&diag::Diagnostic::error(
                        "output::io",
                        format!("cannot write: {e}"),
                        diag::Location::file(path.display().to_string()),
                    ));
                }
                files.push(path);
            }
        }
        written.push(files);
    }
    match a.format {
        Format::Text => print!("{}", report::translate_text(&outcomes, &written, a.explain)),
        Format::Json => {
            let shaders: Vec<_> = outcomes
                .iter()
                .zip(&written)
                .map(|(o, w)| report::summary(o, w, a.explain))
                .collect();
            let doc =
                serde_json::json!({ "shaders": shaders, "totals": report::totals(&outcomes) });
            println!(
                "{}",
                serde_json::to_string_pretty(&doc).expect("plain data serialises")
            );
        }
    }
    if outcomes.iter().any(|o| o.status == Status::Failed) {
        EXIT_FINDINGS
    } else {
        EXIT_OK
    }
}
