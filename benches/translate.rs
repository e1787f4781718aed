//! Translate throughput on the corpus: shadercheck (port + naga parse,
//! validate, WGSL, SPIR-V, WGSL round trip) against Khronos' glslangValidator
//! compiling the same files to SPIR-V, measured in the same run.
//!
//! Run: `cargo bench --bench translate`. glslangValidator runs as one
//! process per file (it has no library interface here), so its time includes
//! a process start; the `glslangValidator --version` case measures that
//! start alone, so the compile work can be told apart from it.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use criterion::{criterion_group, Criterion};
use shadercheck::jobs::{self, ShaderJob};
use shadercheck::port::PortOptions;

fn corpus() -> Vec<ShaderJob> {
    jobs::collect(&[PathBuf::from("glsl")]).expect("run from the repository root")
}

fn glslang(args: &[&str]) {
    let out = Command::new("glslangValidator")
        .args(args)
        .output()
        .expect("glslangValidator is installed");
    black_box(out.status);
}

fn bench(c: &mut Criterion) {
    let jobs = corpus();
    let n = jobs.len();
    let mut g = c.benchmark_group("translate-corpus");
    g.measurement_time(Duration::from_secs(5));
    g.bench_function(format!("shadercheck/{n}-shaders"), |b| {
        // As `shadercheck translate glsl` does: every program built once.
        b.iter(|| black_box(jobs::translate_jobs(&jobs, PortOptions::default())))
    });
    let tmp = std::env::temp_dir().join("shadercheck-bench.spv");
    let tmp = tmp.to_str().expect("utf-8 temp path");
    let files: Vec<String> = jobs.iter().map(|j| j.path.display().to_string()).collect();
    // A process per file takes tens of milliseconds: fewer samples suffice.
    g.sample_size(20);
    g.bench_function(format!("glslangValidator/{n}-shaders"), |b| {
        b.iter(|| {
            for f in &files {
                glslang(&["-V", "-R", "--amb", "--aml", "-o", tmp, f]);
            }
        })
    });
    g.bench_function(format!("glslangValidator-process-start/{n}-runs"), |b| {
        b.iter(|| {
            for _ in 0..n {
                glslang(&["--version"]);
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);

/// Median of a finished benchmark, from criterion's saved estimates.
fn median_ns(id: &str) -> Option<f64> {
    let path = Path::new("target/criterion")
        .join("translate-corpus")
        .join(id)
        .join("new/estimates.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    v["median"]["point_estimate"].as_f64()
}

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    let n = corpus().len();
    let ours = median_ns(&format!("shadercheck_{n}-shaders"));
    let theirs = median_ns(&format!("glslangValidator_{n}-shaders"));
    let start = median_ns(&format!("glslangValidator-process-start_{n}-runs"));
    if let (Some(o), Some(t), Some(s)) = (ours, theirs, start) {
        let ms = |x: f64| x / 1e6;
        println!("\nsummary ({n} corpus shaders, medians):");
        println!(
            "  shadercheck port+translate   {:8.2} ms  ({:.3} ms/shader)",
            ms(o),
            ms(o) / n as f64
        );
        println!(
            "  glslangValidator -V          {:8.2} ms  ({:.3} ms/shader)",
            ms(t),
            ms(t) / n as f64
        );
        println!("  glslangValidator start only  {:8.2} ms", ms(s));
        println!("  ratio glslang / shadercheck  {:8.2}x", t / o);
        println!(
            "  ratio (glslang - start) / shadercheck {:8.2}x",
            (t - s) / o
        );
    }
}
