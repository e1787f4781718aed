//! Fixed-function scenes (`scenes/ff/`): the program `ffgen` generates
//! for each state, drawn on the device and judged by the CPU (the GL 2.1
//! reference where the state is lighting alone, else the program's own
//! evaluation) and by Mesa's own fixed-function pipeline drawn from the
//! same state with no shader.

use std::path::{Path, PathBuf};

use shadercheck::check::{Options, Oracle, Verdict};
use shadercheck::render::{Faults, FfFault};

use crate::common::gl_checker;

fn scenes() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir("scenes/ff")
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

fn options(faults: Faults) -> Options {
    Options {
        worst: 5,
        images: false,
        faults,
        program: None,
        oracle: Oracle::Both,
    }
}

#[test]
fn every_fixed_function_scene_passes_its_evaluation_and_mesa_s_pipeline() {
    let Some(mut c) = gl_checker() else { return };
    let all = scenes();
    assert!(all.len() >= 23, "{all:?}");
    let mut by_reference = 0;
    for scene in &all {
        let r = c.check(scene, &options(Faults::default())).unwrap();
        let name = scene.display();
        assert_eq!(r.verdict, Verdict::Pass, "{name}: {:#?}", r.diagnostics);
        assert_eq!(r.pixels.mismatched, 0, "{name}: {:?}", r.pixels);
        assert!(r.pixels.verified > 2_000, "{name}: {:?}", r.pixels);
        assert!(r.oracles.contains(&Oracle::Gl), "{name}: {:?}", r.oracles);
        by_reference += usize::from(r.oracles.contains(&Oracle::Reference));
        let gl = r.gl.as_ref().unwrap().pixels.unwrap();
        assert_eq!(gl.mismatched, 0, "{name}: {gl:?}");
        assert!(gl.verified > 2_000, "{name}: {gl:?}");
    }
    // Lighting alone is judged by the GL 2.1 equations, not only by the
    // generated program's own evaluation.
    assert!(by_reference >= 3, "{by_reference}");
}

#[test]
fn a_generator_that_leaves_out_a_light_fails_against_mesa() {
    let Some(mut c) = gl_checker() else { return };
    let scene = Path::new("scenes/ff/two-lights.toml");
    let faults = Faults {
        fixed_function: Some(FfFault::DropLastLight),
        ..Faults::default()
    };
    let r = c.check(scene, &options(faults)).unwrap();
    assert_eq!(r.verdict, Verdict::Fail);
    // The device runs what the evaluation evaluates: they agree.
    assert_eq!(r.pixels.mismatched, 0, "{:?}", r.pixels);
    let gl = r.gl.as_ref().unwrap().pixels.unwrap();
    println!(
        "light dropped: {} of {} pixels off on Mesa",
        gl.mismatched, gl.compared
    );
    assert!(gl.mismatched > 500, "{gl:?}");
}

#[test]
fn fog_off_by_one_percent_fails_against_mesa_at_every_fog_mode() {
    let Some(mut c) = gl_checker() else { return };
    for scene in ["fog-linear", "fog-exp", "fog-exp2"] {
        let path = PathBuf::from(format!("scenes/ff/{scene}.toml"));
        let faults = Faults {
            fixed_function: Some(FfFault::ScaleFog(1.01)),
            ..Faults::default()
        };
        let r = c.check(&path, &options(faults)).unwrap();
        assert_eq!(r.verdict, Verdict::Fail, "{scene}");
        // The evaluation reads the bytes the device reads: they agree;
        // Mesa's fog, from the scene's own state, does not.
        assert_eq!(r.pixels.mismatched, 0, "{scene}: {:?}", r.pixels);
        let gl = r.gl.as_ref().unwrap().pixels.unwrap();
        println!(
            "{scene}: fog x1.01, {} of {} pixels off on Mesa",
            gl.mismatched, gl.compared
        );
        assert!(gl.mismatched > 500, "{scene}: {gl:?}");
    }
}

#[test]
fn the_ubershader_passes_where_it_draws() {
    let Some(mut c) = gl_checker() else { return };
    let o = Options {
        program: Some("ubershader".into()),
        ..options(Faults::default())
    };
    for scene in [
        "directional",
        "two-lights",
        "fog-exp2",
        "alpha-pass",
        "point-local",
        "spot",
    ] {
        let path = PathBuf::from(format!("scenes/ff/{scene}.toml"));
        let r = c.check(&path, &o).unwrap();
        assert_eq!(r.verdict, Verdict::Pass, "{scene}: {:#?}", r.diagnostics);
        assert_eq!(r.program, "ubershader");
        let gl = r.gl.as_ref().unwrap().pixels.unwrap();
        assert_eq!(gl.mismatched, 0, "{scene}: {gl:?}");
    }
    let textured = c.check(Path::new("scenes/ff/texture-modulate.toml"), &o);
    let err = textured.expect_err("the übershader draws no texture");
    assert!(
        format!("{err:?}").contains("does not draw texturing"),
        "{err:?}"
    );
}

#[test]
fn ffgen_writes_the_program_its_layout_and_host_structs() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args([
            "ffgen",
            "scenes/ff/spot.toml",
            "--emit",
            "rust",
            "--explain",
            "--out-dir",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("light 0: spot exponent  <- light[0].exponent != 0"),
        "{stdout}"
    );
    let name = "ff-lit-spot_att_exp-normalize";
    for ext in ["vert", "frag", "vert.wgsl", "frag.wgsl", "rs"] {
        let p = dir.join(format!("{name}.{ext}"));
        assert!(p.is_file(), "{}: {stdout}", p.display());
    }
    let wgsl = std::fs::read_to_string(dir.join(format!("{name}.vert.wgsl"))).unwrap();
    naga::front::wgsl::parse_str(&wgsl).unwrap();
    // Minimal: a state without fog has no fog code or uniform.
    let frag = std::fs::read_to_string(dir.join(format!("{name}.frag.wgsl"))).unwrap();
    assert!(!frag.contains("Fog") && !wgsl.contains("Fog"), "{frag}");
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(["ffgen", "scenes/sphere-phong-directional.toml", "--out-dir"])
        .arg(dir.join("none"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no `[fixed_function]` table"));
    assert!(!dir.join("none").exists());
}

/// The generated GLSL and WGSL of a few keys, reviewed as snapshots: a
/// change of the generator shows here first.
#[test]
fn generated_programs_match_their_snapshots() {
    for scene in [
        "directional",
        "two-lights",
        "alpha-pass",
        "two-side-combined",
        "texture-add-texgen",
    ] {
        let path = PathBuf::from(format!("scenes/ff/{scene}.toml"));
        let command = format!("shadercheck ffgen {}", path.display());
        let r = shadercheck::ffgen::ffgen(&path, Path::new("out/ffgen"), false, &command).unwrap();
        let mut text = format!("key: {}\n", r.key.name());
        for p in &r.parts {
            text.push_str(&format!(
                "part: {} {} <- {}\n",
                p.stage.name(),
                p.what,
                p.because
            ));
        }
        for (file, bytes) in &r.files {
            text.push_str(&format!(
                "\n=== {}\n{}",
                file.display(),
                String::from_utf8_lossy(bytes)
            ));
        }
        snapshot!(format!("ffgen__{scene}"), text);
    }
}
