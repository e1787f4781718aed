//! `tradeoff` on lavapipe: a reduced sweep through the library and the CLI.

use crate::common;

use std::process::Command;

use shadercheck::tradeoff::{self, MeshChoice, PointSpec, Subject};

fn opts() -> tradeoff::Options {
    tradeoff::Options {
        scene: None,
        manifest: Some("glsl/programs.toml".into()),
        runs: 1,
        fixed_function: false,
    }
}

fn gpu_point(program: &str, segments: u32) -> PointSpec {
    PointSpec {
        group: "shading x tessellation",
        label: format!("{program} {segments}"),
        subject: Subject::Gpu {
            program: program.to_string(),
        },
        base: tradeoff::Base::Directional,
        mesh: MeshChoice::Sphere { segments },
        size: 256,
    }
}

/// The ray-cast ideal and a finely tessellated per-pixel frame agree, and
/// coarse Gouraud is far from both: the ideal measures the technique.
#[test]
fn the_ideal_sphere_agrees_with_fine_per_pixel_shading() {
    let Some(gpu) = common::gpu() else { return };
    let points = [
        gpu_point("phong-directional", 128),
        gpu_point("blinn-phong-gouraud-fixed", 16),
        gpu_point("phong-directional", 64),
    ];
    let r = tradeoff::run(gpu, &points, &opts(), |_| {}).unwrap();
    let (fine, coarse, half) = (&r.points[0].error, &r.points[1].error, &r.points[2].error);
    eprintln!(
        "p99: 128 segments {:e}, 64 {:e}; Gouraud 16 {:e}",
        fine.p99, half.p99, coarse.p99
    );
    // A per-pixel sphere's error against the ideal is its tessellation's:
    // the flat triangle lies within R (theta/2)^2 / 2 of the sphere, and the
    // interpolated normal is the flat point's direction, so both fall with
    // the square of the angle a triangle spans. Halving it must cut the
    // error by about 4; by more than 2 at least (a first-order method, or
    // a floor of the device's own rounding, would not).
    assert!(fine.p99 * 2.0 < half.p99, "{fine:?} {half:?}");
    // And the finer sphere differs from the ideal by less than one step of
    // an 8-bit display anywhere.
    assert!(fine.peak_error.abs() < 1.0 / 255.0, "{fine:?}");
    assert!(fine.compared > 10_000, "{fine:?}");
    // Coarse Gouraud is far from both: its highlight is lost between the
    // vertices (the ideal's peak is missing, a large negative error), so it
    // is worse than the coarser per-pixel sphere by far.
    assert!(
        coarse.p99 > 10.0 * half.p99 && coarse.peak_error < -0.1,
        "{coarse:?}"
    );
    assert!(r.points.iter().all(|p| p.gpu_ms.is_some()));
    // The fine point's p99 error is below the coarse one's (asserted
    // above), so no point beats it in both time and error: it must be on
    // the front, whatever the timings.
    assert_eq!(r.points[0].spec.group, r.points[1].spec.group);
    assert!(r.points[0].pareto, "{:?}", r.points[0]);
}

/// The command prints what the library measures: the same points, run
/// here with the command's defaults, give the same errors (lavapipe draws
/// the same frame each time; the times are the benchmark's business).
#[test]
fn the_command_prints_json_and_writes_the_plot() {
    let Some(gpu) = common::gpu() else { return };
    let spot: Vec<PointSpec> = tradeoff::default_sweep()
        .into_iter()
        .filter(|p| p.group == "spot cutoff")
        .collect();
    let defaults = tradeoff::Options {
        scene: None,
        manifest: None,
        runs: 1,
        fixed_function: false,
    };
    let library = tradeoff::run(gpu, &spot, &defaults, |_| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let plot = dir.path().join("plot.svg");
    let out = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args([
            "tradeoff",
            "--group",
            "spot cutoff",
            "--runs",
            "1",
            "--format",
            "json",
            "--plot",
        ])
        .arg(&plot)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["adapter"]["name"].is_string());
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 2);
    assert_eq!(points[0]["program"], "spotlight");
    assert_eq!(points[1]["program"], "spotlight-cosine");
    assert_eq!(library.points.len(), 2);
    for (p, q) in points.iter().zip(&library.points) {
        assert_eq!(p["label"], q.spec.label.as_str(), "{p}");
        assert!(p["gpu_ms"]["median"].is_f64(), "{p}");
        let error = &p["error"];
        assert_eq!(error["p99"].as_f64(), Some(q.error.p99), "{p}");
        assert_eq!(
            error["peak_error"].as_f64(),
            Some(q.error.peak_error),
            "{p}"
        );
        // Not vacuous: the spot's edge is drawn and measured.
        assert!(q.error.p99 > 0.0 && q.error.compared > 10_000, "{q:?}");
    }
    assert!(!v["findings"].as_array().unwrap().is_empty());
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("spotlight-cosine"),
        "{}",
        &svg[..200]
    );
}

#[test]
fn bad_arguments_are_usage_errors() {
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_shadercheck"))
            .arg("tradeoff")
            .args(args)
            .output()
            .unwrap()
    };
    let o = run(&["--group", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("groups: shading x tessellation"));
    let o = run(&["--plot", "plot.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("SVG"));
    let o = run(&["--scene", "no/such/scene.toml", "--group", "spot cutoff"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The fixed-function group: on each built-in state the generated program
/// and the übershader draw the same frame (both pass `check` against Mesa:
/// `ff::the_ubershader_passes_where_it_draws`), and the generated one is
/// the smaller program. Times are printed, not asserted.
#[test]
fn the_fixed_function_group_compares_the_generated_program_with_the_ubershader() {
    let Some(gpu) = common::gpu() else { return };
    let o = tradeoff::Options {
        fixed_function: true,
        ..opts()
    };
    let r = tradeoff::run(gpu, &[], &o, |_| {}).unwrap();
    assert_eq!(r.fixed_function.len(), 8);
    for pair in r.fixed_function.chunks(2) {
        let (generated, uber) = (&pair[0], &pair[1]);
        assert_eq!(
            (generated.program.as_str(), uber.program.as_str()),
            ("generated", "ubershader")
        );
        let total = |p: &tradeoff::FfPoint| p.expressions[0] + p.expressions[1];
        assert!(total(generated) < total(uber), "{generated:?} {uber:?}");
        // The same frame: both within their bounds of one evaluation, a few
        // ULPs apart where they round otherwise.
        assert!(uber.max_diff < 1e-4, "{uber:?}");
    }
    for f in r
        .findings
        .iter()
        .filter(|f| f.starts_with("fixed function"))
    {
        println!("{f}");
    }
}
