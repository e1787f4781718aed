//! Scenes of programs with no lighting model, judged by the program's own
//! stages evaluated on the CPU (`interp` over the reference's rasterizer):
//! a verdict for any program, not `unchecked`.

use std::path::Path;

use shadercheck::check::{self, CheckResult, Checker, Options, Oracle, Verdict, GL_TIME_LIMIT};
use shadercheck::diag::Code;
use shadercheck::render::Faults;

use crate::common::{self, gpu};

fn options(faults: Faults, oracle: Oracle) -> Options {
    Options {
        worst: 5,
        images: false,
        faults,
        program: None,
        oracle,
    }
}

fn evaluated(r: &CheckResult) -> bool {
    r.diagnostics.iter().any(|d| d.code == Code::CheckEvaluated)
}

#[test]
fn a_program_without_a_model_passes_by_its_own_evaluation() {
    let Some(gpu) = gpu() else { return };
    for scene in [
        "tests/fixtures/own/lit.toml",
        "tests/fixtures/own/facing.toml",
        "tests/fixtures/own/textured.toml",
    ] {
        let o = options(Faults::default(), Oracle::Reference);
        let r = check::check_scene(gpu, Path::new(scene), &o).unwrap();
        assert_eq!(r.verdict, Verdict::Pass, "{scene}: {:#?}", r.diagnostics);
        assert!(evaluated(&r), "{scene}: {:#?}", r.diagnostics);
        assert_eq!(r.oracles, [Oracle::Reference]);
        assert_eq!(r.pixels.mismatched, 0);
        // Not vacuous: the sphere's pixels are compared value by value.
        assert!(r.pixels.verified > 1_400, "{scene}: {:?}", r.pixels);
        assert!(r.error.max_ratio > 0.0 && r.error.max_ratio <= 1.0);
    }
}

#[test]
fn discarded_fragments_are_unstable_not_compared() {
    let Some(gpu) = gpu() else { return };
    let o = options(Faults::default(), Oracle::Reference);
    let plain = check::check_scene(gpu, Path::new("tests/fixtures/own/lit.toml"), &o).unwrap();
    let banded = check::check_scene(gpu, Path::new("tests/fixtures/own/facing.toml"), &o).unwrap();
    assert_eq!(plain.pixels.unstable, 0, "{:?}", plain.pixels);
    // The band `0.55 < y < 0.6` of the sphere is discarded: what shows
    // there (the back of the sphere) is not evaluated.
    assert!(banded.pixels.unstable > 10, "{:?}", banded.pixels);
    assert!(banded.pixels.verified + banded.pixels.unstable >= plain.pixels.verified);
}

#[test]
fn opengl_and_the_port_are_both_judged_by_the_evaluation() {
    if !common::require_gl() {
        return;
    }
    let Some(gpu) = gpu() else { return };
    let mut c = Checker::with_gl(gpu, env!("CARGO_BIN_EXE_shadercheck").into(), GL_TIME_LIMIT);
    let scene = Path::new("tests/fixtures/own/lit.toml");
    let good = c
        .check(scene, &options(Faults::default(), Oracle::Both))
        .unwrap();
    assert_eq!(good.verdict, Verdict::Pass, "{:#?}", good.diagnostics);
    assert_eq!(good.oracles, [Oracle::Reference, Oracle::Gl]);
    let side = good.gl.as_ref().unwrap();
    let gl = side.pixels.unwrap();
    assert_eq!(gl.mismatched, 0, "{gl:?}");
    assert!(gl.verified > 1_400, "{gl:?}");
    // The host packs `albedo` 4 bytes off: the port reads it there, and so
    // does the evaluation (it reads the device's bytes), but OpenGL sets
    // the uniform by name. So the port agrees with the evaluation and
    // OpenGL does not, wherever the sphere is lit.
    let faults = Faults {
        misplace: Some(("FragmentUniforms.albedo".into(), 4)),
        ..Faults::default()
    };
    let bad = c.check(scene, &options(faults, Oracle::Both)).unwrap();
    assert_eq!(bad.verdict, Verdict::Fail);
    assert_eq!(bad.pixels.mismatched, 0, "{:?}", bad.pixels);
    let gl = bad.gl.as_ref().unwrap().pixels.unwrap();
    assert!(gl.mismatched > 1_000, "{gl:?}");
    let note = bad
        .diagnostics
        .iter()
        .find(|d| d.code == Code::CheckEvaluated)
        .unwrap();
    assert!(
        note.message.contains("the port changed the meaning"),
        "{}",
        note.message
    );
}
