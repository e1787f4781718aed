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
        text.contains("'textureSample' must only be called from uniform control flow"),
        "{text}"
    );
    // At the GLSL call the message is about, with Tint's own line.
    assert!(text.contains("nonuniform.frag:14:18"), "{text}");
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
