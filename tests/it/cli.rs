//! The `shadercheck` binary: exit codes, outputs written atomically, JSON.

use crate::common;

use std::path::Path;
use std::process::{Command, Output};

fn shadercheck(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(args)
        .output()
        .expect("run shadercheck")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn corpus_translates_with_exit_0() {
    let o = shadercheck(&["translate", "glsl"]);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("11 translated, 1 expected failure, 0 failed"),
        "{out}"
    );
    assert!(out.contains("3.2-blinn-phong-gouraud.vert:32:35"), "{out}");
}

#[test]
fn shader_errors_exit_1() {
    let o = shadercheck(&["translate", "tests/fixtures/bad/syntax.frag"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stdout(&o).contains("tests/fixtures/bad/syntax.frag:6:1"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn missing_file_and_bad_usage_exit_2() {
    let o = shadercheck(&["translate", "no/such.vert"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no/such.vert"), "{}", stderr(&o));
    let o = shadercheck(&["translate", "README.md"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("README.md"));
    let o = shadercheck(&["translate", "glsl", "--to", "hlsl"]);
    assert_eq!(o.status.code(), Some(2));
    let o = shadercheck(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn outputs_are_written_only_for_shaders_that_translate() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = shadercheck(&[
        "translate",
        "glsl/3.3-phong.vert",
        "tests/fixtures/bad/syntax.frag",
        "--to",
        "both",
        "--out-dir",
        out,
    ]);
    assert_eq!(o.status.code(), Some(1));
    let mut names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    // No temporary left behind, nothing for the shader that failed.
    assert_eq!(names, ["3.3-phong.vert.spv", "3.3-phong.vert.wgsl"]);
    let spv = std::fs::read(Path::new(out).join("3.3-phong.vert.spv")).unwrap();
    assert_eq!(&spv[..4], &0x0723_0203u32.to_le_bytes(), "SPIR-V magic");
}

#[test]
fn json_output_is_machine_readable() {
    let o = shadercheck(&["translate", "glsl", "--format", "json", "--explain"]);
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("valid JSON");
    assert_eq!(v["totals"]["translated"], 11);
    assert_eq!(v["totals"]["expected_failures"], 1);
    let shaders = v["shaders"].as_array().unwrap();
    let s32 = shaders
        .iter()
        .find(|s| {
            s["file"]
                .as_str()
                .unwrap()
                .ends_with("3.2-blinn-phong-gouraud.vert")
        })
        .unwrap();
    assert_eq!(s32["status"], "expected-failure");
    assert_eq!(s32["diagnostics"][0]["location"]["line"], 32);
    assert!(!s32["rewrites"].as_array().unwrap().is_empty());
}

#[test]
fn explain_lists_rewrites_at_original_lines() {
    let o = shadercheck(&["translate", "glsl/3.3-phong.frag", "--explain"]);
    let out = stdout(&o);
    assert!(
        out.contains("glsl/3.3-phong.frag:12: I/O block member `DataIn.eye` flattened"),
        "{out}"
    );
}

/// Bad input exits 2 and names the file, whatever the command: each of
/// these exited 0 or 1 before, or said "no such file" of a file that exists.
#[test]
fn bad_input_exits_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    let s = |p: &Path| p.to_str().unwrap().to_string();
    // A shader that is not UTF-8 outside a comment (inside one, GLSL
    // compilers take any byte, and so does the port: see `port::`).
    std::fs::write(
        p("latin1.vert"),
        b"#version 330\n// caf\xe9\nvoid main() { float caf\xe9 = 1.0; }\n",
    )
    .unwrap();
    let o = shadercheck(&["translate", &s(&p("latin1.vert"))]);
    assert_eq!(o.status.code(), Some(2), "{}", stdout(&o));
    assert!(stdout(&o).contains("latin1.vert:3:24"), "{}", stdout(&o));
    // A directory without shaders.
    std::fs::create_dir(p("empty")).unwrap();
    let o = shadercheck(&["translate", &s(&p("empty"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no shaders"), "{}", stderr(&o));
    // An empty manifest.
    std::fs::write(p("programs.toml"), "").unwrap();
    let o = shadercheck(&["layout", "--manifest", &s(&p("programs.toml"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("declares no `[[program]]`"),
        "{}",
        stderr(&o)
    );
    // A device and a symlink loop are not "no such file".
    let o = shadercheck(&["translate", "/dev/null"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
    std::os::unix::fs::symlink(p("loop"), p("loop")).unwrap();
    let o = shadercheck(&["translate", &s(&p("loop"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!stderr(&o).contains("no such file"), "{}", stderr(&o));
    // --out-dir naming a file.
    std::fs::write(p("file"), "x").unwrap();
    let o = shadercheck(&["translate", "glsl", "--out-dir", &s(&p("file"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("names a file, not a folder"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn render_writes_all_its_outputs_or_none() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("ok.png");
    let fresh = dir.path().join("fresh.png");
    // A file of the user's where the image would go: a failed command
    // leaves it as it was.
    std::fs::write(&png, b"the user's").unwrap();
    let o = shadercheck(&[
        "render",
        "--scene",
        "scenes/sphere-phong-directional.toml",
        "--out",
        fresh.to_str().unwrap(),
        "--raw",
        "/dev/null/out.pfm",
    ]);
    if std::env::var("CI").as_deref() != Ok("true") && stderr(&o).contains("no Vulkan adapter") {
        return;
    }
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!fresh.exists(), "fresh.png was left behind");
    let o = shadercheck(&[
        "render",
        "--scene",
        "scenes/sphere-phong-directional.toml",
        "--out",
        png.to_str().unwrap(),
        "--raw",
        // The parent is a file: this output cannot be written.
        "/dev/null/out.pfm",
    ]);
    if std::env::var("CI").as_deref() != Ok("true") && stderr(&o).contains("no Vulkan adapter") {
        return;
    }
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read(&png).unwrap(), b"the user's");
}

#[test]
fn every_command_runs_from_a_folder_outside_the_repository() {
    // The manifest of a target is found beside or above it, and the
    // tradeoff sweep's corpus is built into the binary.
    let elsewhere = tempfile::tempdir().unwrap();
    let repo = std::env::current_dir().unwrap();
    let at = |p: &str| repo.join(p).display().to_string();
    let run = |args: &[String]| {
        Command::new(env!("CARGO_BIN_EXE_shadercheck"))
            .args(args)
            .current_dir(elsewhere.path())
            .output()
            .unwrap()
    };
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let mut cases = vec![
        s(&["translate", &at("tests/fixtures/pair")]),
        s(&[
            "layout",
            &at("tests/fixtures/pair/lit.vert"),
            &at("tests/fixtures/pair/lit.frag"),
        ]),
        s(&["layout", &at("glsl/stable"), "--no-glslang"]),
    ];
    if common::gpu().is_some() {
        cases.extend([
            s(&[
                "check",
                &at("scenes/sphere-point-light.toml"),
                "--no-images",
            ]),
            s(&["stability", &at("glsl/stable")]),
            s(&["tradeoff", "--group", "spot cutoff", "--runs", "1"]),
        ]);
    }
    for args in cases {
        let out = run(&args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn the_readme_s_five_minute_example_runs_as_written_from_its_own_folder() {
    // The README's manifest and scene are the files of examples/snapshot-tests/shaders/.
    let readme = std::fs::read_to_string("README.md").unwrap();
    for name in ["programs.toml", "lambert.toml"] {
        let file = std::fs::read_to_string(Path::new("examples/snapshot-tests/shaders").join(name))
            .unwrap();
        assert!(
            readme.contains(&format!("```toml\n{file}```")),
            "README's {name} differs"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    for e in std::fs::read_dir("examples/snapshot-tests/shaders")
        .unwrap()
        .flatten()
    {
        std::fs::copy(e.path(), dir.path().join(e.file_name())).unwrap();
    }
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_shadercheck"))
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap()
    };
    let mut steps = vec![
        vec![
            "translate",
            "basic.vert",
            "basic.frag",
            "--out-dir",
            "out",
            "--explain",
        ],
        vec!["layout", "basic.vert", "basic.frag"],
    ];
    if common::gpu().is_some() {
        steps.push(vec![
            "render",
            "--scene",
            "lambert.toml",
            "--out",
            "lambert.png",
        ]);
        steps.push(vec!["check", "lambert.toml", "--out-dir", "report"]);
    }
    for args in steps {
        let out = run(&args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{args:?}: {}{}",
            stdout(&out),
            stderr(&out)
        );
    }
}

/// `tradeoff --runs` outside 1..=1000 is a usage error (exit 2) before any
/// allocation or GPU, not a run of one or an abort allocating 32 GiB.
#[test]
fn tradeoff_runs_out_of_range_is_a_usage_error() {
    for runs in ["0", "1001", "4294967296"] {
        let o = shadercheck(&["tradeoff", "--runs", runs]);
        assert_eq!(o.status.code(), Some(2), "{runs}: {}", stderr(&o));
        assert!(stderr(&o).contains("--runs"), "{}", stderr(&o));
    }
}

/// Paths that are not UTF-8 are paths: `layout` and `check` take them as
/// `translate` and `render` do.
#[test]
fn check_and_layout_take_targets_that_are_not_utf8() {
    use std::ffi::OsStr;
    use std::os::unix::ffi::OsStrExt;
    let dir = tempfile::tempdir().unwrap();
    let name = |n: &[u8]| dir.path().join(OsStr::from_bytes(n));
    let (v, f) = (name(b"caf\xe9.vert"), name(b"caf\xe9.frag"));
    std::fs::copy("glsl/3.3-phong.vert", &v).unwrap();
    std::fs::copy("glsl/3.3-phong.frag", &f).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .arg("layout")
        .args([&v, &f])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("Materials"), "{}", stdout(&o));
    if common::gpu().is_none() {
        return;
    }
    let (_d, scene) = common::scene_variant(
        "scenes/sphere-phong-directional.toml",
        &[
            ("width = 257", "width = 33"),
            ("height = 257", "height = 33"),
        ],
    );
    let odd = name(b"sc\xe8ne.toml");
    std::fs::copy(&scene, &odd).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(["check", "--no-images"])
        .arg(&odd)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
}

/// Every command that needs a GPU exits 3 with what to install where
/// Vulkan has no driver (the loader pointed at none).
#[test]
fn every_gpu_command_exits_3_without_a_vulkan_driver() {
    for args in [
        &[
            "check",
            "scenes/sphere-phong-directional.toml",
            "--no-images",
        ][..],
        &["check", "--probe", "glsl/3.3-phong.frag", "--no-images"],
        &[
            "probe",
            "--cases",
            "tests/fixtures/probes/phong-fragment.toml",
        ],
        &["stability"],
        &["profile"],
        &["tradeoff", "--runs", "1"],
        &["render", "--scene", "scenes/sphere-phong-directional.toml"],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
            .args(args)
            .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
            .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(3), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("mesa-vulkan-drivers"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
}

/// `profile` names the adapter and profile, and gives every function's
/// measurement, as text and as JSON; exit 0 where all are within bounds.
#[test]
fn profile_prints_every_function_s_error_for_the_adapter() {
    let Some(gpu) = common::gpu() else { return };
    let profile = shadercheck::interp::Profile::for_adapter(&gpu.adapter.name).name;
    let o = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .arg("profile")
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{out}{}", stderr(&o));
    assert!(out.contains(&gpu.adapter.name), "{out}");
    assert!(
        out.contains(&format!(
            "the {profile} profile\nevery value within its bound\n"
        )),
        "{out}"
    );
    for f in [
        "pow",
        "acos",
        "exp2",
        "log2",
        "inversesqrt",
        "normalize",
        "length",
    ] {
        assert!(
            out.lines().any(|l| l.starts_with(&format!("{f} "))),
            "{f}: {out}"
        );
    }
    let o = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(["profile", "--format", "json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["profile"]["name"], profile);
    let fs = v["functions"].as_array().unwrap();
    assert_eq!(fs.len(), 7);
    assert!(fs.iter().all(|f| f["worst_ratio"].as_f64().unwrap() <= 1.0));
}

#[test]
fn a_closed_standard_output_ends_the_run_quietly() {
    // `shadercheck translate ... | head -0`: the reader is gone before the
    // first line is written.
    let mut child = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(["translate", "glsl", "glsl/legacy", "--explain"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(141), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
