//! The arguments of every command, as clap reads them.

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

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
    /// Check uniform-block layouts (std140 vs naga vs WGSL vs glslang) and
    /// the interface between the stages of each program.
    Layout(LayoutArgs),
    /// Render a scene on the GPU (wgpu, headless) and write an image.
    Render(RenderArgs),
    /// Run one stage of a program on a table of exact inputs (a probe).
    Probe(ProbeArgs),
    /// Render scenes on the GPU and compare every pixel with the CPU
    /// reference of the program's lighting model.
    Check(CheckArgs),
    /// Probe every program's hard cases (precision notes) on the GPU and
    /// classify each as stable, unstable or undefined by the specification.
    Stability(StabilityArgs),
    /// Measure the device's pow, acos, exp2, log2, inversesqrt, normalize
    /// and length over their hard ranges against the error profile the
    /// bounds assume for it.
    Profile(ProfileArgs),
    /// Generate the minimal WGSL program of a scene's fixed-function state
    /// (`[fixed_function]`), with its uniform layout.
    Ffgen(FfgenArgs),
    /// Measure what accuracy costs in time: a sweep of shading frequency,
    /// tessellation, image size and reference kinds against the ideal image.
    Tradeoff(TradeoffArgs),
}

#[derive(Debug, clap::Args)]
pub struct FfgenArgs {
    /// A scene with a `[fixed_function]` table (its lights and material
    /// are GL's `glLight` and `glMaterial` state).
    pub scene: PathBuf,
    /// Where to write the GLSL, the WGSL and (`--emit rust`) the host structs.
    #[arg(long, default_value = "out/ffgen")]
    pub out_dir: PathBuf,
    /// Also write the uniform blocks' host-side Rust structs.
    #[arg(long, value_enum)]
    pub emit: Option<Emit>,
    /// List each part of the code and the state that enabled it.
    #[arg(long)]
    pub explain: bool,
}

#[derive(Debug, clap::Args)]
pub struct TradeoffArgs {
    /// Base scene of the directional-light points (default: the built-in
    /// `scenes/sphere-phong-directional.toml`).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The manifest of the sweep's programs (default: the corpus built
    /// into the binary).
    #[arg(long)]
    pub manifest: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Write the error-against-time plot (SVG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Timed runs per point (1 to 1000), after a warm-up run.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub runs: u32,
    /// Only the points of these groups (`shading x tessellation`, `image
    /// size`, `teapot`, `reference`, `spot cutoff`, `fixed function`).
    #[arg(long)]
    pub group: Vec<String>,
    /// Adapter to use, by case-insensitive substring of its name.
    #[arg(long)]
    pub adapter: Option<String>,
}

#[derive(Debug, clap::Args)]
pub struct ProfileArgs {
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Adapter to use, by case-insensitive substring of its name.
    #[arg(long)]
    pub adapter: Option<String>,
}

#[derive(Debug, clap::Args)]
pub struct StabilityArgs {
    /// Program names, or folders of shaders (every program with a shader
    /// there). Default: every program of the manifest.
    pub targets: Vec<String>,
    /// The manifest that names programs (default: the `programs.toml`
    /// beside or above the first target, or of the current folder, or
    /// its `glsl/programs.toml`).
    #[arg(long)]
    pub manifest: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Adapter to use, by case-insensitive substring of its name.
    #[arg(long)]
    pub adapter: Option<String>,
}

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Scene files, folders of them, or program names (every scene of
    /// `scenes/` that names the program). Default: every scene of `scenes/`.
    pub targets: Vec<PathBuf>,
    /// Where the images (GPU, reference, heatmap, mask) and the HTML
    /// report (`index.html`) are written; with `--probe`, the report.
    #[arg(long, default_value = "target/shadercheck-check")]
    pub out_dir: PathBuf,
    /// Write no images and no HTML report.
    #[arg(long)]
    pub no_images: bool,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// How many of the worst pixels to list per result.
    #[arg(long, default_value_t = 5)]
    pub worst: usize,
    /// Adapter to use, by case-insensitive substring of its name.
    #[arg(long)]
    pub adapter: Option<String>,
    /// The folder of scenes that program names and the default refer to.
    #[arg(long, default_value = "scenes")]
    pub scenes: PathBuf,
    /// Check the scenes with this program of their manifest instead of the
    /// one each names (e.g. a stable variant: same lighting model).
    #[arg(long)]
    pub program: Option<String>,
    /// What judges the port's frame: the CPU reference of the declared
    /// lighting model, the original GLSL drawn on OpenGL, the WGSL drawn in
    /// the browser's WebGPU (judged by the reference too), or all of them
    /// (`both`, also `all`: each where it can run here).
    #[arg(long, value_enum, default_value_t = OracleArg::Both)]
    pub oracle: OracleArg,
    /// Require the browser's WebGPU (headless Chromium) to compile each
    /// program's WGSL: without it the run ends (exit 3). Without this, it
    /// compiles them wherever chromium is found.
    #[arg(long, value_enum)]
    pub validate: Option<Validate>,
    /// Check shaders without a scene: the targets are shader files and
    /// folders; each fragment stage runs on generated cases, judged by the
    /// CPU evaluation of its IR.
    #[arg(long)]
    pub probe: bool,
    /// Generated cases per stage (with --probe).
    #[arg(long, default_value_t = shadercheck::sweep::DEFAULT_CASES, requires = "probe")]
    pub cases: usize,
    /// The seed of the generated cases (with --probe; default: from the
    /// clock, printed so that a run can be repeated).
    #[arg(long, requires = "probe")]
    pub seed: Option<u64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OracleArg {
    Reference,
    Gl,
    #[value(alias = "all")]
    Both,
    Browser,
}

/// Another compiler of the WGSL a translate run writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Validate {
    /// Chromium's WebGPU (Tint), headless.
    Browser,
}

/// What else judges a translate run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TranslateOracle {
    Gl,
}

impl OracleArg {
    pub fn gl(self) -> bool {
        matches!(self, OracleArg::Gl | OracleArg::Both)
    }
}

impl From<OracleArg> for shadercheck::check::Oracle {
    fn from(o: OracleArg) -> Self {
        match o {
            OracleArg::Reference => shadercheck::check::Oracle::Reference,
            OracleArg::Gl => shadercheck::check::Oracle::Gl,
            OracleArg::Both => shadercheck::check::Oracle::Both,
            OracleArg::Browser => shadercheck::check::Oracle::Browser,
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct ProbeArgs {
    /// The case table (TOML): program, stage, scene, and `[[case]]` entries.
    #[arg(long)]
    pub cases: PathBuf,
    /// The manifest that names programs (default: the `programs.toml`
    /// beside or above the first target, or of the current folder, or
    /// its `glsl/programs.toml`).
    #[arg(long)]
    pub manifest: Option<PathBuf>,
    #[arg(long)]
    pub adapter: Option<String>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

pub const EXIT_NO_GPU: i32 = 3;

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// The scene file (TOML).
    #[arg(long)]
    pub scene: PathBuf,
    /// PNG to write (RGB, opaque as a GL window shows it, values clamped to
    /// [0, 1]; NaN/Inf in magenta).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The float data as a Portable FloatMap (.pfm: RGB f32, rows bottom to
    /// top), with the alpha channel beside it in `NAME.alpha.pfm`.
    #[arg(long)]
    pub raw: Option<PathBuf>,
    /// Adapter to use, by case-insensitive substring of its name
    /// (default: `WGPU_ADAPTER_NAME`, else wgpu's default).
    #[arg(long)]
    pub adapter: Option<String>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Emit {
    Rust,
}

#[derive(Debug, clap::Args)]
pub struct LayoutArgs {
    /// Program names (from the manifest), manifest directories, or one
    /// vertex and one fragment shader file. Default: every program of the manifest.
    pub targets: Vec<PathBuf>,
    /// The manifest that names programs.
    /// The manifest that names programs (default: the `programs.toml`
    /// beside or above the first target, or of the current folder, or
    /// its `glsl/programs.toml`).
    #[arg(long)]
    pub manifest: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Print host-side Rust structs for every block instead of the report.
    #[arg(long, value_enum)]
    pub emit: Option<Emit>,
    /// Do not compare with glslangValidator even when it is installed.
    #[arg(long)]
    pub no_glslang: bool,
    #[command(flatten)]
    pub preprocess: PreprocessArgs,
}

/// The preprocessor's options, as `glslangValidator` and C compilers
/// spell them.
#[derive(Debug, Clone, clap::Args)]
pub struct PreprocessArgs {
    /// A folder searched for `#include` (after the including file's own).
    #[arg(short = 'I', long = "include", value_name = "DIR")]
    pub include: Vec<PathBuf>,
    /// Define a macro before the first line: NAME (as 1) or NAME=VALUE.
    #[arg(short = 'D', long = "define", value_name = "NAME[=VALUE]",
          value_parser = shadercheck::preprocess::Options::define)]
    pub defines: Vec<(String, String)>,
}

impl PreprocessArgs {
    pub fn options(&self) -> shadercheck::preprocess::Options {
        shadercheck::preprocess::Options {
            include: self.include.clone(),
            defines: self.defines.clone(),
        }
    }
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
    /// Also compile each shader as written on OpenGL (Mesa through EGL)
    /// and report where it and shadercheck disagree.
    #[arg(long, value_enum)]
    pub oracle: Option<TranslateOracle>,
    /// Also compile each WGSL output with a browser's WebGPU (headless
    /// Chromium: Tint, which checks what naga does not, uniformity first);
    /// a module it rejects fails.
    #[arg(long, value_enum)]
    pub validate: Option<Validate>,
    /// Keep I/O blocks as blocks (shows naga's block-member scoping bug).
    #[arg(long, hide = true)]
    pub no_flatten: bool,
    #[command(flatten)]
    pub preprocess: PreprocessArgs,
}
