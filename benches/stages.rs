//! Criterion benchmarks of each stage of the data flow, one group each:
//! port + translate per corpus shader, the layout check of the corpus,
//! uniform packing of a scene, the reference per frame for each effect set,
//! and the comparison per frame (GPU image from lavapipe, made once).
//!
//! Run: `cargo bench --bench stages` (criterion's report under
//! `target/criterion/`). Frames are the per-pixel Phong sphere of
//! `scenes/sphere-phong-directional.toml` at 512x512.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use shadercheck::compare;
use shadercheck::corpus::Manifest;
use shadercheck::gpu::Gpu;
use shadercheck::jobs;
use shadercheck::port::PortOptions;
use shadercheck::program::Program;
use shadercheck::reference::{Profile, Reference};
use shadercheck::render::{self, PreparedScene};
use shadercheck::scene::effects::Effects;

fn scene(side: u32) -> (tempfile::TempDir, PreparedScene) {
    let text = std::fs::read_to_string("scenes/sphere-phong-directional.toml")
        .expect("run from the repository root")
        .replace("width = 257", &format!("width = {side}"))
        .replace("height = 257", &format!("height = {side}"));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("phong.toml");
    let manifest = std::fs::canonicalize("glsl/programs.toml").unwrap();
    std::fs::write(
        &path,
        format!("manifest = {:?}\n{text}", manifest.display().to_string()),
    )
    .unwrap();
    let p = render::prepare(Path::new(&path)).expect("the scene prepares");
    (dir, p)
}

fn port_translate(c: &mut Criterion) {
    let jobs = jobs::collect(&[PathBuf::from("glsl")]).unwrap();
    let mut g = c.benchmark_group("port+translate");
    for job in &jobs {
        g.bench_function(job.file_name(), |b| {
            b.iter(|| black_box(jobs::translate_job(job, PortOptions::default())))
        });
    }
    g.finish();
}

fn layout(c: &mut Criterion) {
    let m = Manifest::load(Path::new("glsl/programs.toml")).unwrap();
    let programs = Program::all(&m, None, PortOptions::default());
    c.bench_function("layout check (every program, no glslang)", |b| {
        b.iter(|| black_box(jobs::layout_report(&programs, false)))
    });
}

fn pack(c: &mut Criterion) {
    let (_dir, p) = scene(257);
    c.bench_function("uniform packing (phong-directional)", |b| {
        b.iter(|| {
            black_box(
                p.program
                    .uniforms(Some(&p.values), &p.scene.uniforms)
                    .unwrap(),
            )
        })
    });
}

fn reference(c: &mut Criterion) {
    let (_dir, p) = scene(512);
    let model = p.program.spec.model.as_ref().expect("a corpus program");
    let scene_fx = Effects::derive(model, &p.scene.material);
    let mut g = c.benchmark_group("reference per frame (512x512)");
    for (name, fx) in [
        ("full model", Effects::full(model)),
        ("scene effects", scene_fx.clone()),
        ("diffuse only", scene_fx.diffuse_only()),
    ] {
        g.bench_with_input(BenchmarkId::from_parameter(name), &fx, |b, fx| {
            b.iter(|| {
                let r = Reference::new(
                    model,
                    fx.clone(),
                    &p.values,
                    &p.mesh,
                    (512, 512),
                    p.scene.image.background,
                    Profile::LAVAPIPE,
                )
                .unwrap();
                black_box(r.evaluate())
            })
        });
    }
    g.finish();
}

fn comparison(c: &mut Criterion) {
    std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    let (_dir, p) = scene(512);
    let gpu = Gpu::new(None).expect("a Vulkan adapter (lavapipe: mesa-vulkan-drivers)");
    let image = render::render(&gpu, &p).unwrap();
    let model = p.program.spec.model.as_ref().expect("a corpus program");
    let r = Reference::new(
        model,
        Effects::derive(model, &p.scene.material),
        &p.values,
        &p.mesh,
        (512, 512),
        p.scene.image.background,
        Profile::LAVAPIPE,
    )
    .unwrap();
    c.bench_function("comparison per frame (reference + compare, 512x512)", |b| {
        b.iter(|| {
            black_box(compare::compare(
                &r,
                &image,
                compare::Options {
                    worst: 5,
                    images: false,
                },
            ))
        })
    });
}

criterion_group! {
    name = stages;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = port_translate, layout, pack, reference, comparison
}
criterion_main!(stages);
