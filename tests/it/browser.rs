//! The WGSL compiled by a browser's WebGPU (headless Chromium: Tint on
//! SwiftShader), a second compiler beside naga's own round trip. Under
//! `CI=true` a missing browser fails, never skips.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use shadercheck::browser::{self, Browser, Error, Kind};
use shadercheck::diag::Code;
use shadercheck::jobs::{self, Status};
use shadercheck::port::PortOptions;

fn chromium() -> Option<PathBuf> {
    match browser::locate() {
        Some(p) => Some(p),
        None => {
            assert!(
                std::env::var("CI").as_deref() != Ok("true"),
                "CI=true needs chromium (scripts/test.sh installs it)"
            );
            eprintln!("skipping: no chromium");
            None
        }
    }
}

/// Every folder under `root` that holds a shader.
fn shader_dirs(root: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    let shader = |p: &Path| {
        matches!(
            p.extension().and_then(|e| e.to_str()),
            Some("vert" | "frag")
        )
    };
    if entries.iter().any(|p| shader(p)) {
        out.push(root.to_path_buf());
    }
    for e in entries.iter().filter(|p| p.is_dir()) {
        shader_dirs(e, out);
    }
}

#[test]
fn every_wgsl_the_tool_writes_passes_tint() {
    let Some(exe) = chromium() else { return };
    let mut dirs = Vec::new();
    for root in ["glsl", "tests/fixtures", "examples/snapshot-tests/shaders"] {
        shader_dirs(Path::new(root), &mut dirs);
    }
    // This test's own fixture is rejected on purpose.
    dirs.retain(|d| !d.ends_with("tests/fixtures/browser"));
    let mut outcomes = Vec::new();
    for d in &dirs {
        let Ok(j) = jobs::collect(std::slice::from_ref(d)) else {
            continue;
        };
        outcomes.extend(jobs::translate_jobs(&j, PortOptions::default()));
    }
    let translated = outcomes
        .iter()
        .filter(|o| o.status == Status::Translated)
        .count();
    // Not vacuous: the corpus with its legacy, stable and variant folders,
    // the fixtures and the example crate (77 when this was written).
    assert!(translated > 60, "{translated}");
    let mut b = Browser::start(&exe, browser::TIME_LIMIT).unwrap();
    assert_eq!(b.adapter().architecture, "swiftshader", "{:?}", b.adapter());
    jobs::validate_in_browser(&mut b, &mut outcomes).unwrap();
    let rejected: Vec<String> = outcomes
        .iter()
        .filter(|o| o.diagnostics.iter().any(|d| d.code == Code::BrowserRejects))
        .map(|o| o.job.path.display().to_string())
        .collect();
    assert!(rejected.is_empty(), "Tint rejects {rejected:?}");
}

#[test]
fn tint_finds_what_naga_does_not() {
    let Some(exe) = chromium() else { return };
    let mut b = Browser::start(&exe, browser::TIME_LIMIT).unwrap();
    let good = "@fragment fn main() -> @location(0) vec4f { return vec4f(1.0); }";
    let syntax = "fn f( {}";
    let results = b.compile(&[good, syntax]).unwrap();
    assert!(results[0].is_empty(), "{:?}", results[0]);
    let e = &results[1][0];
    assert_eq!((e.kind, e.line), (Kind::Error, 1), "{e:?}");
    // One browser for many batches.
    assert!(b.compile(&[good]).unwrap()[0].is_empty());
}

#[test]
fn a_module_tint_rejects_fails_translate_at_its_glsl_call() {
    if chromium().is_none() {
        return;
    }
    let out = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args([
            "translate",
            "tests/fixtures/browser/nonuniform.frag",
            "--validate",
            "browser",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("error[browser::rejects]"), "{text}");
    assert!(
        text.contains("'dpdx' must only be called from uniform control flow"),
        "{text}"
    );
    // At the GLSL call the message is about, with Tint's own line.
    assert!(text.contains("nonuniform.frag:14:23"), "{text}");
    assert!(text.contains("= WGSL "), "{text}");
    assert!(text.contains("rejected 1"), "{text}");
    // Without the browser the same shader is translated.
    let plain = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(["translate", "tests/fixtures/browser/nonuniform.frag"])
        .output()
        .unwrap();
    assert_eq!(plain.status.code(), Some(0));
}

#[test]
fn no_browser_is_one_clear_line_and_exit_3() {
    let dir = tempfile::tempdir().unwrap();
    let dead = dir.path().join("dead-browser");
    std::fs::write(&dead, "#!/bin/sh\nexit 0\n").unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&dead, std::fs::Permissions::from_mode(0o755)).unwrap();
    for (exe, says) in [
        (dir.path().join("none"), "did not start"),
        (dead, "closed its pipe"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
            .env("SHADERCHECK_CHROMIUM", &exe)
            .args(["translate", "glsl/3.3-phong.frag", "--validate", "browser"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with("error[browser]") && err.contains(says),
            "{err}"
        );
    }
}

#[test]
fn a_browser_that_hangs_is_stopped_at_the_time_limit() {
    let dir = tempfile::tempdir().unwrap();
    let hung = dir.path().join("hung-browser");
    std::fs::write(&hung, "#!/bin/sh\nexec sleep 30\n").unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&hung, std::fs::Permissions::from_mode(0o755)).unwrap();
    let t = std::time::Instant::now();
    let r = Browser::start(&hung, Duration::from_secs(1));
    assert!(matches!(r, Err(Error::TimedOut(_))), "{:?}", r.err());
    assert!(t.elapsed() < Duration::from_secs(20));
}

#[test]
fn check_fails_a_program_tint_rejects_whatever_its_pixels() {
    if chromium().is_none() || crate::common::gpu().is_none() {
        return;
    }
    let run = |extra: &[&str]| {
        let mut args = vec![
            "check",
            "tests/fixtures/browser/nonuniform.toml",
            "--no-images",
            "--format",
            "json",
        ];
        args.extend(extra);
        let out = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
            .args(&args)
            .output()
            .unwrap();
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        (out.status.code(), v)
    };
    for extra in [&[][..], &["--validate", "browser"][..]] {
        let (code, v) = run(extra);
        let r = &v["results"][0];
        assert_eq!(code, Some(1), "{v}");
        assert_eq!(r["verdict"], "fail");
        // Every pixel is as the device draws it: the browser alone fails it.
        assert_eq!(r["pixels"]["mismatched"], 0, "{r}");
        assert!(
            r["browser"].as_str().unwrap().contains("swiftshader"),
            "{r}"
        );
        let d = r["diagnostics"].to_string();
        assert!(
            d.contains("browser::rejects") && d.contains("uniform control flow"),
            "{d}"
        );
    }
}

/// `check --oracle browser` over the corpus and the programs without a
/// model: every scene drawn in the browser and judged by the CPU oracle of
/// SwiftShader's profile, and passed.
#[test]
fn the_browser_draws_every_corpus_scene_within_the_bound() {
    use shadercheck::check::{scene_files, Checker, Options, Oracle, Verdict};
    let (Some(exe), Some(gpu)) = (chromium(), crate::common::gpu()) else {
        return;
    };
    let b = Browser::start(&exe, browser::TIME_LIMIT).unwrap();
    let mut checker = Checker::new(gpu).with_browser(b);
    let o = Options {
        oracle: Oracle::Browser,
        worst: 3,
        ..Options::default()
    };
    let mut scenes = scene_files(&[], Path::new("scenes")).unwrap();
    scenes.extend(
        ["facing", "textured", "named"]
            .map(|n| PathBuf::from(format!("tests/fixtures/own/{n}.toml"))),
    );
    let mut edge = 0;
    for s in &scenes {
        let r = checker.check(s, &o).unwrap();
        let side = r
            .browser_frame
            .as_ref()
            .unwrap_or_else(|| panic!("{}: not drawn: {:?}", s.display(), r.diagnostics));
        assert_eq!(
            r.verdict,
            Verdict::Pass,
            "{}: {:?}",
            s.display(),
            side.worst
        );
        assert!(r.oracles.contains(&Oracle::Browser), "{:?}", r.oracles);
        assert!(
            side.pixels.compared > 1000,
            "{}: {:?}",
            s.display(),
            side.pixels
        );
        assert_eq!(side.pixels.mismatched, 0);
        assert_eq!(side.profile, "swiftshader");
        // Its own bound: SwiftShader's frame is not wgpu's bit for bit.
        assert!(side.versus_port.differing > 0, "{}", s.display());
        edge += side.pixels.edge;
    }
    assert!(edge > 0);
}

/// The browser's frame is judged, not waved through: the bytes of one
/// uniform member moved (a layout fault both devices are handed) fail it.
#[test]
fn a_fault_in_what_the_browser_is_given_fails_its_frame() {
    use shadercheck::check::{Checker, Options, Oracle, Verdict};
    use shadercheck::render::Faults;
    let (Some(exe), Some(gpu)) = (chromium(), crate::common::gpu()) else {
        return;
    };
    let b = Browser::start(&exe, browser::TIME_LIMIT).unwrap();
    let mut checker = Checker::new(gpu).with_browser(b);
    let o = Options {
        oracle: Oracle::Browser,
        faults: Faults {
            misplace: Some(("Materials.diffuse".into(), 4)),
            ..Faults::default()
        },
        ..Options::default()
    };
    let r = checker
        .check(Path::new("scenes/sphere-directional-diffuse.toml"), &o)
        .unwrap();
    assert_eq!(r.verdict, Verdict::Fail);
    let side = r.browser_frame.as_ref().unwrap();
    assert!(side.pixels.mismatched > 1000, "{:?}", side.pixels);
    assert!(
        r.diagnostics
            .iter()
            .any(|d| d.code == Code::BrowserMismatch),
        "{:?}",
        r.diagnostics
    );
}

#[test]
fn check_oracle_browser_without_a_browser_is_one_line_and_exit_3() {
    if crate::common::gpu().is_none() {
        return;
    }
    let out = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .env("SHADERCHECK_CHROMIUM", "/nonexistent/chromium")
        .args([
            "check",
            "scenes/sphere-directional-diffuse.toml",
            "--oracle",
            "browser",
            "--no-images",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error[browser]"), "{err}");
}

/// `check --out-dir` writes `webgpu.html`; opened in a WebGPU browser it
/// draws each scene itself, and its canvas shows at a lit pixel what the
/// run's GPU image shows there (to a level of 8 bits: SwiftShader is not
/// lavapipe), not the background.
#[test]
fn webgpu_html_draws_each_scene_in_the_browser_that_opens_it() {
    let (Some(exe), Some(_)) = (chromium(), crate::common::gpu()) else {
        return;
    };
    let out = tempfile::tempdir().unwrap();
    let scene = "scenes/sphere-phong-textured.toml";
    let run = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(["check", scene, "--oracle", "reference", "--out-dir"])
        .arg(out.path())
        .output()
        .unwrap();
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stdout)
    );
    let id = "sphere-phong-textured";
    assert!(out.path().join(id).join("draw.js").is_file());
    let mut b = Browser::start(&exe, browser::TIME_LIMIT).unwrap();
    b.open(&out.path().join("webgpu.html")).unwrap();
    let t = std::time::Instant::now();
    while b.evaluate("document.body.dataset.done || ''").unwrap() == "" {
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "the page did not finish"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    assert_eq!(b.evaluate("document.body.dataset.done").unwrap(), "1");
    let js = format!("document.getElementById('c-{id}').dataset.drawn");
    assert_eq!(
        b.evaluate(&js).unwrap(),
        "1",
        "{}",
        b.evaluate(&format!("document.getElementById('e-{id}').textContent"))
            .unwrap()
    );
    let gpu = image::open(out.path().join(id).join("gpu.png"))
        .unwrap()
        .to_rgb8();
    let (x, y) = (gpu.width() / 2, gpu.height() / 2);
    let js = format!(
        "Array.from(document.getElementById('c-{id}').getContext('2d').getImageData({x}, {y}, 1, 1).data)"
    );
    let canvas: Vec<u8> = serde_json::from_value(b.evaluate(&js).unwrap()).unwrap();
    let want = gpu.get_pixel(x, y).0;
    assert_ne!(want, [0, 0, 0], "the control: the centre is lit");
    for c in 0..3 {
        assert!(
            canvas[c].abs_diff(want[c]) <= 1,
            "canvas {canvas:?}, gpu.png {want:?}"
        );
    }
}

/// The uniformity fixtures, one of each kind of sample in non-uniform
/// control flow, as the port leaves them (`explicit` off) and as it ports
/// them: Tint's verdict on each fragment stage.
fn tint_on_uniformity_fixtures(b: &mut Browser, explicit: bool) -> Vec<(String, Vec<String>)> {
    let jobs = jobs::collect(&[PathBuf::from("tests/fixtures/uniformity")]).unwrap();
    let opts = PortOptions {
        explicit_nonuniform_samples: explicit,
        ..PortOptions::default()
    };
    let mut outcomes = jobs::translate_jobs(&jobs, opts);
    assert!(outcomes.iter().all(|o| o.status == Status::Translated));
    jobs::validate_in_browser(b, &mut outcomes).unwrap();
    outcomes
        .iter()
        .filter(|o| o.job.path.extension().is_some_and(|e| e == "frag"))
        .map(|o| {
            let name = o
                .job
                .path
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned();
            let rejects = o
                .diagnostics
                .iter()
                .filter(|d| d.code == Code::BrowserRejects)
                .map(|d| d.message.clone())
                .collect();
            (name, rejects)
        })
        .collect()
}

/// Tint rejects the original's samples in a branch, two loops and a
/// called function (a sample after `discard` is allowed: WGSL's `discard`
/// demotes the invocation and keeps the control flow uniform); the port's
/// hoisted, explicit-gradient and level-0 samples pass, each with the
/// port's warning at its GLSL call.
#[test]
fn the_port_makes_samples_in_non_uniform_control_flow_pass_tint() {
    let Some(exe) = chromium() else { return };
    let mut b = Browser::start(&exe, browser::TIME_LIMIT).unwrap();
    let before = tint_on_uniformity_fixtures(&mut b, false);
    for (name, rejects) in &before {
        let want = name != "discard.frag";
        assert_eq!(!rejects.is_empty(), want, "{name}: {rejects:?}");
        assert!(
            rejects.iter().all(
                |m| m.contains("'textureSample' must only be called from uniform control flow")
            ),
            "{name}: {rejects:?}"
        );
    }
    let after = tint_on_uniformity_fixtures(&mut b, true);
    assert!(after.iter().all(|(_, r)| r.is_empty()), "{after:?}");
    let out = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(["translate", "tests/fixtures/uniformity", "--explain"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}");
    for at in [
        "branch.frag:12:18",
        "loop.frag:14:23",
        "function.frag:11:12",
        "gradient.frag:15:23",
    ] {
        assert!(text.contains(at), "no warning at {at}: {text}");
    }
    assert_eq!(
        text.matches("warning[port::nonuniform]").count(),
        4,
        "{text}"
    );
    // The gradient fixture's coordinate is a variable declared before its
    // loop: its derivatives are taken there, in uniform control flow.
    let grad = "gradient.frag:15: `texture` -> `textureGrad(..., dFdx(p), dFdy(p))`, the \
        derivatives taken before line 14";
    assert!(text.contains(grad), "{text}");
    // The branch's sample reads only inputs: hoisted before the `if`, the
    // sample the original takes. The loop's and the function's read a
    // counter declared in the loop and a parameter: level 0.
    let hoisted =
        "branch.frag:12: `texture` hoisted out of non-uniform control flow, before line 11";
    assert!(text.contains(hoisted), "{text}");
    assert_eq!(
        text.matches("-> `textureLod(..., 0.0)`").count(),
        2,
        "{text}"
    );
}

/// Each uniformity fixture's scene passes `check` with every oracle: the
/// evaluation of the port, OpenGL drawing the original as written, and the
/// browser drawing the rewritten WGSL.
#[test]
fn the_ported_uniformity_fixtures_pass_check_on_every_oracle() {
    if chromium().is_none() || crate::common::gpu().is_none() || !crate::common::require_gl() {
        return;
    }
    let scenes = [
        "in-branch",
        "in-loop",
        "after-discard",
        "in-function",
        "in-gradient",
    ]
    .map(|s| format!("tests/fixtures/uniformity/{s}.toml"));
    let out = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .arg("check")
        .args(&scenes)
        .args(["--no-images", "--format", "json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(out.status.code(), Some(0), "{v:#}");
    for r in v["results"].as_array().unwrap() {
        assert_eq!(r["verdict"], "pass", "{r:#}");
        let oracles = r["oracles"].as_array().unwrap();
        for o in ["evaluation", "gl", "browser"] {
            assert!(oracles.iter().any(|x| x == o), "{}: {oracles:?}", r["id"]);
        }
        assert!(r["pixels"]["compared"].as_u64().unwrap() > 300, "{r:#}");
        assert_eq!(r["gl"]["pixels"]["mismatched"], 0, "{r:#}");
        assert_eq!(r["browser_frame"]["pixels"]["mismatched"], 0, "{r:#}");
    }
}
