//! Scenes of programs with no lighting model, judged by the program's own
//! stages evaluated on the CPU (`interp` over the reference's rasterizer):
//! a verdict for any program, not `unchecked`.

use std::path::Path;

use shadercheck::check::{self, CheckResult, Checker, Options, Oracle, Verdict, GL_TIME_LIMIT};
use shadercheck::diag::Code;
use shadercheck::reference::{Band, Profile, RefPixel, Reference};
use shadercheck::render::{self, Faults};

use crate::common::{self, gl_checker, gpu};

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
        assert_eq!(r.oracles, [Oracle::Evaluation]);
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
    let Some(mut c) = gl_checker() else { return };
    let scene = Path::new("tests/fixtures/own/lit.toml");
    let good = c
        .check(scene, &options(Faults::default(), Oracle::Both))
        .unwrap();
    assert_eq!(good.verdict, Verdict::Pass, "{:#?}", good.diagnostics);
    assert_eq!(good.oracles, [Oracle::Evaluation, Oracle::Gl]);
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

/// `faceted.frag` lights each triangle by its face normal, the cross
/// product of the position's `dFdy` and `dFdx`: the evaluation takes them
/// per 2x2 quad (helpers outside the triangle included), and both devices
/// agree with it. With the port's cross product negated, the normal turns
/// away from the viewer: the port and its evaluation agree on the black
/// sphere, OpenGL (the original) does not.
#[test]
fn derivatives_are_taken_per_quad_as_both_devices_take_them() {
    let Some(mut c) = gl_checker() else { return };
    let scene = Path::new("tests/fixtures/own/faceted.toml");
    let good = c
        .check(scene, &options(Faults::default(), Oracle::Both))
        .unwrap();
    assert_eq!(good.verdict, Verdict::Pass, "{:#?}", good.diagnostics);
    assert_eq!(good.oracles, [Oracle::Evaluation, Oracle::Gl]);
    assert_eq!(good.pixels.mismatched, 0, "{:?}", good.pixels);
    assert!(good.pixels.verified > 1_400, "{:?}", good.pixels);
    let gl = good.gl.as_ref().unwrap().pixels.unwrap();
    assert_eq!(gl.mismatched, 0, "{gl:?}");
    assert!(gl.verified > 1_400, "{gl:?}");
    let faults = Faults {
        port: shadercheck::port::PortOptions {
            fault: Some(shadercheck::port::PortFault::NegateCross),
            ..Default::default()
        },
        ..Faults::default()
    };
    let bad = c.check(scene, &options(faults, Oracle::Both)).unwrap();
    assert_eq!(bad.verdict, Verdict::Fail);
    assert_eq!(bad.pixels.mismatched, 0, "{:?}", bad.pixels);
    let gl = bad.gl.as_ref().unwrap().pixels.unwrap();
    assert!(gl.mismatched > 1_000, "{gl:?}");
}

/// Per pixel, the two CPU oracles of a scene with a lighting model: the
/// reference of the model and the evaluation of the ported program. Where
/// both are sure of one value (no edge, branch, hard case or second
/// triangle), the two intervals must meet: each holds the device's value.
struct Agreement {
    compared: u64,
    apart: u64,
    worst: f64,
}

fn agreement(model: &Reference, program: &Reference) -> Agreement {
    let mut a = Agreement {
        compared: 0,
        apart: 0,
        worst: 0.0,
    };
    let (mut bm, mut bp) = (Band::default(), Band::default());
    for b in 0..model.bands() {
        model.band(b, &mut bm);
        program.band(b, &mut bp);
        for (pm, pp) in bm.pixels.iter().zip(&bp.pixels) {
            let sure = |p: &RefPixel| {
                p.covered && !p.edge && !p.ambiguous && !p.background_ok && p.hard == 0
            };
            if !(sure(pm) && sure(pp) && pm.count == 1 && pp.count == 1) {
                continue;
            }
            let (m, q) = (bm.alts_of(pm)[0], bp.alts_of(pp)[0]);
            let ratio = (0..4)
                .map(|c| (m.value[c] - q.value[c]).abs() / (m.bound[c] + q.bound[c]))
                .fold(0.0, f64::max);
            a.compared += 1;
            a.worst = a.worst.max(ratio);
            if ratio > 1.0 {
                a.apart += 1;
            }
        }
    }
    a
}

#[test]
fn the_evaluation_and_the_reference_agree_on_every_corpus_scene() {
    let Some(gpu) = gpu() else { return };
    let mut evaluated = 0;
    for s in check::scene_files(&[], Path::new("scenes")).unwrap() {
        let p = render::prepare_as(&s, &Faults::default(), None).unwrap();
        let profile = Profile::for_adapter(&gpu.adapter.name);
        let model = check::model_reference(&p, profile).unwrap();
        let ev = match check::evaluate_program(&p, profile) {
            Ok(ev) => ev,
            Err(why) => panic!("{}: {why}", s.display()),
        };
        let a = agreement(&model, &ev.reference);
        eprintln!(
            "{}: {} pixels compared, {} apart, largest |model - program| / (sum of bounds) {:.3}",
            s.display(),
            a.compared,
            a.apart,
            a.worst
        );
        assert_eq!(ev.fragment.unsupported(), None, "{}", s.display());
        assert_eq!(a.apart, 0, "{}", s.display());
        assert!(a.compared > 500, "{}: {}", s.display(), a.compared);
        evaluated += 1;
    }
    assert_eq!(evaluated, 32);
}

#[test]
fn a_scene_sets_loose_uniforms_by_their_glsl_names() {
    let p = render::prepare_as(
        Path::new("tests/fixtures/own/named.toml"),
        &Faults::default(),
        None,
    )
    .unwrap();
    let u = &p.scene.uniforms;
    let albedo = &u["FragmentUniforms.albedo"];
    assert_eq!(format!("{albedo:?}"), "Vector([0.9, 0.3, 0.2])");
    assert!(u.contains_key("FragmentUniforms.lightPos"), "{u:?}");
    assert!(!u.contains_key("albedo"), "{u:?}");
    let Some(gpu) = gpu() else { return };
    let mut c = if common::require_gl() {
        Checker::with_gl(gpu, env!("CARGO_BIN_EXE_shadercheck").into(), GL_TIME_LIMIT)
    } else {
        Checker::new(gpu)
    };
    let o = options(Faults::default(), Oracle::Both);
    let named = c
        .check(Path::new("tests/fixtures/own/named.toml"), &o)
        .unwrap();
    assert_eq!(named.verdict, Verdict::Pass, "{:#?}", named.diagnostics);
    // The values reached the device: the light moved to the other side
    // and the colour changed, so the frame is another one.
    let plain = render::prepare(Path::new("tests/fixtures/own/lit.toml")).unwrap();
    let (a, b) = (
        render::render(gpu, &p).unwrap(),
        render::render(gpu, &plain).unwrap(),
    );
    let differing = (0..a.height)
        .flat_map(|y| (0..a.width).map(move |x| (x, y)))
        .filter(|&(x, y)| a.at(x, y) != b.at(x, y))
        .count();
    assert!(differing > 1_000, "{differing}");
}
