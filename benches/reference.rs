//! The CPU reference against the GPU on the same frame, measured side by
//! side in one run: a 1024x1024 per-pixel Phong sphere (the scene of
//! `scenes/sphere-phong-directional.toml` at 1024 px), lavapipe's render and
//! readback against the reference (with its error bound), the full model
//! against the diffuse-only effect set on the same frame, and the whole
//! streamed check (reference + comparison), and the same reference with
//! every pixel on the scalar path (what the lane groups buy); and the
//! OpenGL oracle's frame of the same scene (the original GLSL on Mesa's
//! llvmpipe), side by side with lavapipe's.
//!
//! Run: `cargo bench --bench reference`. Medians of 15 runs after 3
//! warm-up runs; the GPU frame and the reference run in turn, pair by pair
//! (their ratio is the median of the pairs'); the device and the pipeline
//! are created before timing.

use std::path::Path;
use std::time::{Duration, Instant};

use shadercheck::compare;
use shadercheck::gpu::Gpu;
use shadercheck::reference::{Band, LaneKind, Profile, Reference};
use shadercheck::render;
use shadercheck::scene::effects::Effects;

/// Every band of the frame in each lane type against the scalar path: the
/// same values and bounds of every allowed value of every pixel.
fn lanes_agree(build: &dyn Fn() -> Reference) -> Vec<LaneKind> {
    let scalar = build().scalar_only();
    let kinds = LaneKind::available();
    for &kind in &kinds {
        let lanes = build()
            .with_lane_kind(kind)
            .expect("a lane type this CPU has");
        assert!(lanes.lanes(), "the benchmark's frame takes the lane path");
        let (mut a, mut b) = (Band::default(), Band::default());
        for band in 0..lanes.bands() {
            lanes.band(band, &mut a);
            scalar.band(band, &mut b);
            assert_eq!(a.pixels.len(), b.pixels.len());
            for (pa, pb) in a.pixels.iter().zip(&b.pixels) {
                let (xa, xb) = (a.alts_of(pa), b.alts_of(pb));
                let bits = |x: &[f64; 4]| x.map(f64::to_bits);
                assert!(
                    pa.covered == pb.covered
                        && xa.len() == xb.len()
                        && xa.iter().zip(xb).all(|(x, y)| {
                            bits(&x.value) == bits(&y.value) && bits(&x.bound) == bits(&y.bound)
                        }),
                    "{kind:?}: band {band} differs from the scalar path"
                );
            }
        }
    }
    kinds
}

fn median(mut f: impl FnMut()) -> Duration {
    for _ in 0..3 {
        f();
    }
    let mut t: Vec<Duration> = (0..15)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed()
        })
        .collect();
    t.sort();
    t[t.len() / 2]
}

/// Medians of `f` and `g` run in turn (15 pairs after 3 warm-ups), and the
/// median of their ratio pair by pair: this shared machine's speed drifts
/// by tens of percent within a minute, and alternating puts both sides of
/// a pair in the same phase.
fn paired(mut f: impl FnMut(), mut g: impl FnMut()) -> (Duration, Duration, f64) {
    let time = |h: &mut dyn FnMut()| {
        let s = Instant::now();
        h();
        s.elapsed()
    };
    for _ in 0..3 {
        f();
        g();
    }
    let pairs: Vec<(Duration, Duration)> = (0..15).map(|_| (time(&mut f), time(&mut g))).collect();
    let mid = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let secs = |k: fn(&(Duration, Duration)) -> Duration| {
        Duration::from_secs_f64(mid(pairs.iter().map(|p| k(p).as_secs_f64()).collect()))
    };
    let ratio = mid(pairs
        .iter()
        .map(|(a, b)| b.as_secs_f64() / a.as_secs_f64())
        .collect());
    (secs(|p| p.0), secs(|p| p.1), ratio)
}

/// The GL frame of `p` against the GPU frame, in turn (15 pairs after 3
/// warm-ups): the whole request's median, the worker's own draw and
/// read-back (as `gpu` times its frame), the GPU frame's median, and the
/// median of the pairs' draw ratios.
fn gl_side(gpu: &Gpu, p: &render::PreparedScene) -> (Duration, Duration, Duration, f64) {
    let exe = env!("CARGO_BIN_EXE_shadercheck").into();
    let mut worker = shadercheck::check::open_worker(exe, Duration::from_secs(60))
        .expect("an OpenGL context (scripts/setup.sh installs Mesa's EGL and GL)");
    let request = render::gl::gl_draw(p, &Default::default()).expect("the scene's GL draw");
    let mut draws = Vec::new();
    let mut pairs = Vec::new();
    for k in 0..18 {
        let s = Instant::now();
        std::hint::black_box(render::render(gpu, p).unwrap());
        let g = s.elapsed();
        let s = Instant::now();
        let frame = worker.draw(&request.draw).expect("OpenGL draws");
        let whole = s.elapsed();
        assert!(frame.linked, "{}", frame.fragment_log);
        if k >= 3 {
            draws.push(Duration::from_secs_f64(frame.draw_ms / 1e3));
            pairs.push((g, whole));
        }
    }
    let mid = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let d = |v: Vec<f64>| Duration::from_secs_f64(mid(v));
    let ratio = mid(draws
        .iter()
        .zip(&pairs)
        .map(|(dr, (g, _))| dr.as_secs_f64() / g.as_secs_f64())
        .collect());
    (
        d(pairs.iter().map(|x| x.1.as_secs_f64()).collect()),
        d(draws.iter().map(Duration::as_secs_f64).collect()),
        d(pairs.iter().map(|x| x.0.as_secs_f64()).collect()),
        ratio,
    )
}

fn ms(d: Duration) -> String {
    format!("{:8.2} ms", d.as_secs_f64() * 1e3)
}

fn main() {
    std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    let side = 1024;
    let text = std::fs::read_to_string("scenes/sphere-phong-directional.toml")
        .expect("run from the repository root")
        .replace("width = 257", &format!("width = {side}"))
        .replace("height = 257", &format!("height = {side}"));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("phong-1024.toml");
    let manifest = std::fs::canonicalize("glsl/programs.toml").unwrap();
    std::fs::write(
        &path,
        format!("manifest = {:?}\n{text}", manifest.display().to_string()),
    )
    .unwrap();
    let p = render::prepare(Path::new(&path)).expect("the scene prepares");
    let gpu = Gpu::new(None).expect("a Vulkan adapter");
    gpu.warm(&p.draw);
    let spec = &p.program.spec;
    let full = Effects::derive(spec.model.as_ref().unwrap(), &p.scene.material);
    let build = |fx: Effects| {
        Reference::new(
            spec.model.as_ref().unwrap(),
            fx,
            &p.values,
            &p.mesh,
            (side, side),
            p.scene.image.background,
            Profile::LAVAPIPE,
        )
        .unwrap()
    };
    // `SHADERCHECK_PROFILE=reference` runs the reference alone (for a
    // profiler), nothing is timed; `reference-scalar` its scalar path,
    // `reference-diffuse` the diffuse-only effect set, `setup` its set-up
    // alone; `lanes` checks the lane types and times nothing.
    let profile = std::env::var("SHADERCHECK_PROFILE");
    if profile.as_deref() == Ok("setup") {
        for _ in 0..200 {
            std::hint::black_box(build(full.clone()));
        }
        return;
    }
    if let Ok(which @ ("reference" | "reference-scalar" | "reference-diffuse")) = profile.as_deref()
    {
        let r = match which {
            "reference-diffuse" => build(full.diffuse_only()),
            "reference-scalar" => build(full.clone()).scalar_only(),
            _ => build(full.clone()),
        };
        for _ in 0..40 {
            std::hint::black_box(r.evaluate());
        }
        return;
    }
    // What is timed is first shown right, in the optimised build users
    // run (the test suite's is not): every lane type this CPU has lights
    // the frame as the scalar path does, bit for bit. `lanes` stops there
    // (the main job's check of the release build).
    let kinds = lanes_agree(&|| build(full.clone()));
    if profile.as_deref() == Ok("lanes") {
        println!("lane types {kinds:?}: every pixel bit for bit the scalar path's");
        return;
    }
    let (gl_t, gl_draw_t, gl_gpu_t, gl_ratio) = gl_side(&gpu, &p);
    let (gpu_t, full_t, ratio) = paired(
        || {
            std::hint::black_box(render::render(&gpu, &p).unwrap());
        },
        || {
            std::hint::black_box(build(full.clone()).evaluate());
        },
    );
    let scalar_t = median(|| {
        std::hint::black_box(build(full.clone()).scalar_only().evaluate());
    });
    let setup_t = median(|| {
        std::hint::black_box(build(full.clone()));
    });
    let diffuse_t = median(|| {
        std::hint::black_box(build(full.diffuse_only()).evaluate());
    });
    // The same program's own stages evaluated per pixel by `interp` (the
    // oracle of a program no model describes): a few runs, it is slow.
    let evaluated =
        shadercheck::check::evaluate_program(&p, Profile::LAVAPIPE).expect("the program evaluates");
    let mut runs: Vec<Duration> = (0..4)
        .map(|_| {
            let s = Instant::now();
            std::hint::black_box(evaluated.reference.evaluate());
            s.elapsed()
        })
        .collect();
    runs.remove(0);
    runs.sort();
    let interp_t = runs[1];
    let image = render::render(&gpu, &p).unwrap();
    let r = build(full.clone());
    let check_t = median(|| {
        std::hint::black_box(compare::compare(
            &r,
            &image,
            compare::Options {
                worst: 5,
                images: false,
            },
        ));
    });
    println!(
        "reference benchmark: {side}x{side} per-pixel Phong sphere, {} triangles",
        r.triangles()
    );
    println!("device: {} ({})", gpu.adapter.name, gpu.adapter.driver_info);
    println!("threads: {}", rayon::current_num_threads());
    println!("lane types {kinds:?}: every pixel bit for bit the scalar path's");
    println!("gpu render + readback           {}", ms(gpu_t));
    println!(
        "reference, full model ({})   {}",
        full.names().join(" "),
        ms(full_t)
    );
    println!(
        "  of which set-up (vertices, triangles, bins)  {}",
        ms(setup_t)
    );
    println!("reference, scalar path only      {}", ms(scalar_t));
    println!("OpenGL (llvmpipe), paired with the gpu frame:");
    println!("  gpu render + readback          {}", ms(gl_gpu_t));
    println!("  OpenGL draw + readback         {}", ms(gl_draw_t));
    println!(
        "  OpenGL request (compile, link, inputs, draw, readback, pixels to this process) {}",
        ms(gl_t)
    );
    println!("  OpenGL draw / gpu: {gl_ratio:.2}x (median of the 15 pairs)");
    println!("reference, diffuse only          {}", ms(diffuse_t));
    println!("reference + comparison (check)   {}", ms(check_t));
    println!(
        "the program evaluated by interp  {} (median of 3), {:.1}x the reference's full model",
        ms(interp_t),
        interp_t.as_secs_f64() / full_t.as_secs_f64()
    );
    println!(
        "reference / gpu: {ratio:.2}x (median of the 15 pairs; {:.2}x of the medians); \
         diffuse-only / full: {:.2}x",
        full_t.as_secs_f64() / gpu_t.as_secs_f64(),
        diffuse_t.as_secs_f64() / full_t.as_secs_f64()
    );
}
