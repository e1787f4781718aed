//! `check`: a scene's program ported, translated and layout-checked, drawn
//! on the GPU through wgpu, and judged pixel by pixel by two independent
//! oracles: the CPU reference of the lighting model the manifest declares,
//! and the original GLSL drawn as written on OpenGL ([`crate::gl`]). The
//! verdict of each (program, scene) is plain data; printing and writing
//! live in `report`.

mod browser;
mod fixed;
mod gl;
mod program;
mod scene;
mod targets;

use std::collections::BTreeMap;

use serde::Serialize;

use crate::compare::{self, ErrorStats, PixelCounts, WorstPixel};
use crate::diag::Diagnostic;
use crate::gpu::{AdapterSummary, Gpu, Image};
use crate::reference::Profile;
use crate::render::Faults;

pub use browser::BrowserSide;
pub use gl::GlSide;
pub use program::{evaluate as evaluate_program, Evaluated};
pub use scene::{check_scene, open_worker, reference as model_reference, Checker, GL_TIME_LIMIT};
pub use targets::{result_ids, scene_files};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Pass,
    Fail,
    /// Failed exactly as the manifest expects (a defective listing).
    Expected,
    /// No oracle could judge it (a program without a lighting model):
    /// never a pass.
    Unchecked,
}

/// What judges the port's frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Oracle {
    /// The CPU reference of the declared lighting model.
    Reference,
    /// The original GLSL on OpenGL.
    Gl,
    /// Every oracle that can run here: the reference, OpenGL where it is
    /// available, and the browser's WebGPU where chromium is found.
    #[default]
    Both,
    /// The translated WGSL drawn on the browser's WebGPU, judged with
    /// wgpu's frame by the CPU oracle.
    Browser,
    /// The ported program's own stages evaluated on the CPU: what judges a
    /// program without a lighting model where the reference is asked for
    /// (a result's oracle, never a choice of a run).
    Evaluation,
}

impl Oracle {
    /// The CPU oracle judges (the reference, or the evaluation in its
    /// place).
    pub fn reference(self) -> bool {
        self != Oracle::Gl
    }

    pub fn gl(self) -> bool {
        matches!(self, Oracle::Gl | Oracle::Both)
    }

    /// The browser's WebGPU draws the scene.
    pub fn browser(self) -> bool {
        matches!(self, Oracle::Browser | Oracle::Both)
    }

    /// The CPU oracle of a result in words: the reference, or the
    /// evaluation where it judged.
    pub fn cpu_words(oracles: &[Oracle]) -> &'static str {
        if oracles.contains(&Oracle::Evaluation) {
            "the evaluation"
        } else {
            "the reference"
        }
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Timings {
    /// Render and readback of the frame (device and pipeline creation excluded).
    pub gpu: f64,
    /// The CPU reference of the same frame (set-up, and its share of the
    /// streamed band pass).
    pub reference: f64,
    /// The comparison's share of the streamed band pass.
    pub compare: f64,
    /// OpenGL's clear, draw and readback of the frame, timed as `gpu` is
    /// (compiling and linking excluded); 0 where GL did not draw.
    pub gl: f64,
}

/// The result of one (program, scene).
#[derive(Debug, Clone, Serialize)]
pub struct CheckResult {
    /// The result's name among the results of a run: its folder under the
    /// output folder and its anchor in the report (letters, digits, `.`,
    /// `_` and `-` only; see [`result_ids`]).
    pub id: String,
    pub scene: String,
    pub program: String,
    /// The program's section of the notes and title, from the manifest.
    pub title: String,
    pub verdict: Verdict,
    /// The oracles that judged this result, in order.
    pub oracles: Vec<Oracle>,
    pub effects: Vec<String>,
    pub size: [u32; 2],
    pub triangles: usize,
    /// The port's frame against its judge: the reference where it ran,
    /// else OpenGL's frame.
    pub pixels: PixelCounts,
    pub error: ErrorStats,
    pub worst: Vec<WorstPixel>,
    pub ulp_histogram: Vec<(String, u64)>,
    /// OpenGL's side, where it ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gl: Option<GlSide>,
    /// The browser and WebGPU adapter that compiled the program's WGSL,
    /// where one did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub browser: Option<String>,
    /// The browser's frame and its judgement, where it drew.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub browser_frame: Option<BrowserSide>,
    pub timings_ms: Timings,
    /// Image name (`gpu`, `reference`, `heatmap`, `mask`, `gl`) to path.
    pub images: BTreeMap<String, String>,
    pub diagnostics: Vec<Diagnostic>,
    /// The program's uniform layouts and stage interface.
    pub layout: Option<crate::layout::ProgramLayout>,
    /// The images and per-pixel table, until `report` writes them.
    #[serde(skip)]
    pub artifacts: Option<Artifacts>,
}

/// What a result's images are made from, for `report` to write.
#[derive(Debug, Clone, Default)]
pub struct Artifacts {
    /// The comparison's images (port, reference, heatmap, mask) and
    /// per-pixel table, where a reference judged the frame.
    pub comparison: Option<compare::Images>,
    /// The port's frame, where there is no comparison to show it.
    pub port: Option<Image>,
    /// OpenGL's frame.
    pub gl: Option<Image>,
    /// The browser's frame.
    pub browser: Option<Image>,
    /// The draw as WebGPU takes it, for the report's `webgpu.html`.
    pub webgpu: Option<crate::gpu::webgpu::Description>,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct Summary {
    pub results: usize,
    pub passed: usize,
    pub failed: usize,
    pub expected: usize,
    pub unchecked: usize,
    pub mismatched_pixels: u64,
    pub adapter: Option<AdapterSummary>,
    pub profile: Option<Profile>,
    /// OpenGL's `GL_VERSION` and `GL_RENDERER`, where it ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gl: Option<String>,
    /// Why the OpenGL oracle did not run, where it was asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gl_unavailable: Option<String>,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct CheckReport {
    pub results: Vec<CheckResult>,
    pub summary: Summary,
}

impl CheckReport {
    pub fn new(results: Vec<CheckResult>, gpu: &Gpu) -> Self {
        let count = |v: Verdict| results.iter().filter(|r| r.verdict == v).count();
        let gl = results
            .iter()
            .filter_map(|r| r.gl.as_ref())
            .find(|g| !g.version.is_empty())
            .map(|g| format!("{} ({})", g.version, g.renderer));
        let summary = Summary {
            results: results.len(),
            passed: count(Verdict::Pass),
            failed: count(Verdict::Fail),
            expected: count(Verdict::Expected),
            unchecked: count(Verdict::Unchecked),
            mismatched_pixels: results.iter().map(|r| r.pixels.mismatched).sum(),
            adapter: Some(gpu.adapter.clone()),
            profile: Some(Profile::for_adapter(&gpu.adapter.name)),
            gl,
            gl_unavailable: None,
        };
        Self { results, summary }
    }

    /// What the browser did with the run's WGSL, and which browser:
    /// `compiled by ...`, or `compiled and drawn by ...` where it drew.
    pub fn browser_words(&self) -> Option<String> {
        let b = self.results.iter().find_map(|r| r.browser.as_ref())?;
        let drew = self.results.iter().any(|r| r.browser_frame.is_some());
        let what = if drew {
            "compiled and drawn"
        } else {
            "compiled"
        };
        Some(format!("WGSL {what} by {b}"))
    }

    pub fn ok(&self) -> bool {
        self.summary.failed == 0 && self.summary.unchecked == 0
    }
}

/// Options of a run.
#[derive(Debug, Clone, Default)]
pub struct Options {
    pub worst: usize,
    /// Make the images (GPU, reference, heatmap, mask, GL) and the
    /// per-pixel table, for `report` to write.
    pub images: bool,
    pub faults: Faults,
    /// Check every scene with this program of its manifest instead of the
    /// one it names (a variant with the same lighting model).
    pub program: Option<String>,
    pub oracle: Oracle,
}
