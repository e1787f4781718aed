//! The fixed-function group: what a program generated for the state (only
//! the effects the scene calls for) buys over the übershader a hand port
//! writes (every feature behind a uniform switch), drawn on the same frame
//! and timed the same way. Both programs pass `check` on these scenes
//! against their evaluation and Mesa's own pipeline (`tests/it/ff.rs`).

use std::path::Path;

use serde::Serialize;

use crate::diag::{Code, Diagnostic, Location};
use crate::gpu::Gpu;
use crate::render::{self, Faults, PreparedScene};

use super::measure::{self, Timing};

/// The group's states, built in: lighting alone, two lights with fog, and
/// an unlit alpha test with fog.
const SCENES: [(&str, &str); 4] = [
    (
        "directional",
        include_str!("../../scenes/ff/directional.toml"),
    ),
    (
        "two-lights",
        include_str!("../../scenes/ff/two-lights.toml"),
    ),
    ("fog-exp2", include_str!("../../scenes/ff/fog-exp2.toml")),
    (
        "alpha-pass",
        include_str!("../../scenes/ff/alpha-pass.toml"),
    ),
];

/// One program on one state.
#[derive(Debug, Clone, Serialize)]
pub struct FfPoint {
    pub scene: String,
    /// `generated` or `ubershader`.
    pub program: String,
    /// The naga IR's expressions, vertex and fragment stage.
    pub expressions: [usize; 2],
    pub gpu_ms: Timing,
    pub wall_ms: Timing,
    /// The largest difference of any channel from the generated program's
    /// frame (0 for the generated program itself).
    pub max_diff: f64,
}

/// Both programs on each built-in state, `runs` timed frames each.
pub fn run(gpu: &Gpu, dir: &Path, runs: usize) -> Result<Vec<FfPoint>, Vec<Diagnostic>> {
    let mut out = Vec::new();
    for (name, text) in SCENES {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, denser(text)).map_err(|e| {
            vec![Diagnostic::error(
                Code::OutputIo,
                format!("cannot write: {e}"),
                Location::file(path.display().to_string()),
            )]
        })?;
        let programs = [None, Some(crate::program::fixed::UBERSHADER)];
        let prepared = programs
            .iter()
            .map(|p| render::prepare_as(&path, &Faults::default(), *p))
            .collect::<Result<Vec<_>, _>>()?;
        let timed = time_interleaved(gpu, &prepared, runs)?;
        let generated = &timed[0].2;
        for ((program, p), (gpu_ms, wall_ms, img)) in programs.iter().zip(&prepared).zip(&timed) {
            out.push(FfPoint {
                scene: name.to_string(),
                program: program.unwrap_or("generated").to_string(),
                expressions: [
                    expressions(&p.program.vertex.translation.module),
                    expressions(&p.program.fragment.translation.module),
                ],
                gpu_ms: *gpu_ms,
                wall_ms: *wall_ms,
                max_diff: max_diff(generated, img),
            });
        }
    }
    Ok(out)
}

/// The state's scene at a size where the programs' cost shows: a 512
/// pixel frame of a sphere of 131,584 vertices (the lighting is per
/// vertex).
fn denser(text: &str) -> String {
    text.replace("width = 129", "width = 512")
        .replace("height = 129", "height = 512")
        .replace("segments = 48", "segments = 512")
        .replace("rings = 24", "rings = 256")
}

/// Each program's frame `runs` times, the programs taking turns run by
/// run, so that the machine's drift over the measurement falls on all
/// alike: per program its pass time (timestamp queries, else wall), its
/// wall time and its last frame.
fn time_interleaved(
    gpu: &Gpu,
    prepared: &[PreparedScene],
    runs: usize,
) -> Result<Vec<(Timing, Timing, crate::gpu::Image)>, Vec<Diagnostic>> {
    let gpu_err = |p: &PreparedScene| {
        let at = Location::file(p.path.display().to_string());
        move |e: crate::gpu::GpuError| vec![Diagnostic::error(Code::GpuRender, e.to_string(), at)]
    };
    let mut last = Vec::new();
    for p in prepared {
        gpu.warm(&p.draw);
        last.push(render::render(gpu, p).map_err(gpu_err(p))?);
    }
    let mut stamps = vec![Vec::new(); prepared.len()];
    let mut walls = vec![Vec::new(); prepared.len()];
    for _ in 0..runs.max(1) {
        for (i, p) in prepared.iter().enumerate() {
            let (t, img) = measure::time(0, 1, || render::render(gpu, p));
            let img = img.map_err(gpu_err(p))?;
            stamps[i].extend(img.gpu_ms);
            walls[i].push(t.median);
            last[i] = img;
        }
    }
    Ok(last
        .into_iter()
        .zip(stamps.into_iter().zip(walls))
        .map(|(img, (s, w))| {
            let wall = Timing::of(w);
            let pass = (s.len() == wall.runs).then(|| Timing::of(s));
            (pass.unwrap_or(wall), wall, img)
        })
        .collect())
}

fn expressions(m: &naga::Module) -> usize {
    m.functions
        .iter()
        .map(|(_, f)| f.expressions.len())
        .sum::<usize>()
        + m.entry_points
            .iter()
            .map(|e| e.function.expressions.len())
            .sum::<usize>()
}

fn max_diff(a: &crate::gpu::Image, b: &crate::gpu::Image) -> f64 {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .flat_map(|(p, q)| p.iter().zip(q).map(|(x, y)| f64::from((x - y).abs())))
        .fold(0.0, f64::max)
}
