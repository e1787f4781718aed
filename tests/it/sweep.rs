//! `check --probe`: shaders checked without a scene or a lighting model,
//! on generated cases, the device and OpenGL each judged against the CPU
//! evaluation of the ported IR. Correct programs pass; faults that no
//! model is needed to see fail.

use crate::common;

use std::path::PathBuf;
use std::time::Duration;

use shadercheck::gl::Worker;
use shadercheck::port::PortOptions;
use shadercheck::sweep::{self, Options, StageResult, SweepReport, Verdict};

fn worker() -> Worker {
    Worker::new(
        env!("CARGO_BIN_EXE_shadercheck").into(),
        Duration::from_secs(60),
    )
    .unwrap()
}

fn options(cases: usize) -> Options {
    Options {
        cases,
        seed: 1234,
        port: PortOptions::default(),
        misplace: None,
    }
}

/// The sweep of `files` with both sides, or `None` where the machine has
/// no device or no OpenGL (outside CI).
fn sweep(files: &[&str], opts: &Options) -> Option<SweepReport> {
    let gpu = common::gpu()?;
    if !common::require_gl() {
        return None;
    }
    let mut w = worker();
    let paths: Vec<PathBuf> = files.iter().map(PathBuf::from).collect();
    Some(sweep::run(gpu, Ok(&mut w), &paths, opts).expect("the files are shaders"))
}

fn only(r: &SweepReport) -> &StageResult {
    assert_eq!(r.shaders.len(), 1, "{r:#?}");
    &r.shaders[0]
}

#[test]
fn correct_fragment_stages_pass_a_thousand_cases_on_both_sides() {
    for file in [
        "glsl/3.3-phong.frag",
        "glsl/5-spotlight.frag",
        "glsl/variants/3.3-phong-textured.frag",
    ] {
        let Some(r) = sweep(&[file], &options(1000)) else {
            return;
        };
        let s = only(&r);
        assert_eq!(s.verdict, Verdict::Pass, "{file}: {s:#?}");
        assert_eq!(s.tally.passed, 1000, "{file}: {s:#?}");
        let gl =
            s.gl.as_ref()
                .unwrap_or_else(|| panic!("{file}: GL judged: {s:#?}"));
        assert_eq!((gl.passed, gl.mismatched), (1000, 0), "{file}: {s:#?}");
        // The bound is used: the worst case is more than rounding of the
        // output alone, and inside.
        let worst = s.tally.worst.as_ref().unwrap().ratio;
        assert!(worst > 0.0 && worst <= 1.0, "{file}: {worst}");
    }
}

/// Without the port's flattening, naga's GLSL front end puts an I/O
/// block's members in the global scope: the vertex stage's `normal`
/// attribute reads the block's `normal`, a zero, so the port normalises a
/// zero vector on every case (unstable: nothing to judge OpenGL against).
/// The fragment stage's block becomes one struct input no stage writes:
/// the device refuses the pipeline. Neither is ever passed.
#[test]
fn the_io_block_miscompile_is_never_passed() {
    let opts = Options {
        port: PortOptions {
            flatten_io_blocks: false,
            ..Default::default()
        },
        ..options(64)
    };
    let Some(r) = sweep(&["glsl/3.3-phong.vert"], &opts) else {
        return;
    };
    let s = only(&r);
    assert_eq!(s.verdict, Verdict::Unchecked, "{s:#?}");
    assert_eq!(s.tally.unstable, 64, "{s:#?}");
    assert!(
        s.reason
            .as_deref()
            .unwrap()
            .contains("`normalize` of a zero vector"),
        "{s:#?}"
    );
    let r = sweep(&["glsl/3.3-phong.frag"], &opts).unwrap();
    let s = only(&r);
    assert_eq!(s.verdict, Verdict::Unchecked, "{s:#?}");
    assert!(
        s.reason
            .as_deref()
            .unwrap()
            .contains("not provided by the previous stage"),
        "{s:#?}"
    );
}

/// A uniform's bytes one vec4 over from where the IR reads it: the device
/// and the evaluation read the same wrong bytes, OpenGL the value by name.
#[test]
fn a_layout_fault_fails_without_a_model() {
    let opts = Options {
        misplace: Some(("Materials.diffuse".into(), 16)),
        ..options(256)
    };
    let Some(r) = sweep(&["glsl/3.3-phong.frag"], &opts) else {
        return;
    };
    let s = only(&r);
    assert_eq!(s.verdict, Verdict::Fail, "{s:#?}");
    assert_eq!(
        s.tally.mismatched, 0,
        "the device agrees with the IR: {s:#?}"
    );
    let gl = s.gl.as_ref().expect("GL judged");
    assert!(gl.mismatched > 0, "{s:#?}");
    // The page shows each kept case's three values: the evaluation, the
    // device's (which agrees) and OpenGL's (which does not).
    let m = &gl.mismatches[0];
    let device = m.other.expect("the device drew the case");
    let page = shadercheck::report::sweep_html(&r);
    assert!(page.contains("<tr class=\"fail\">"), "{page}");
    let row = page
        .split("<tr><td>OpenGL</td>")
        .nth(1)
        .and_then(|r| r.split("</tr>").next())
        .expect("a row of OpenGL's case");
    for v in [
        format!("{:.9e}", m.expected),
        format!("{device:e}"),
        format!("{:e}", m.device.unwrap()),
    ] {
        assert!(row.contains(&v), "{v} in {row}");
    }
}

#[test]
fn a_seed_repeats_a_run_and_another_seed_draws_other_cases() {
    let Some(a) = sweep(&["glsl/5-spotlight.frag"], &options(64)) else {
        return;
    };
    let b = sweep(&["glsl/5-spotlight.frag"], &options(64)).unwrap();
    let c = sweep(
        &["glsl/5-spotlight.frag"],
        &Options {
            seed: 99,
            ..options(64)
        },
    )
    .unwrap();
    let worst = |r: &SweepReport| format!("{:?}", only(r).tally.worst);
    assert_eq!(worst(&a), worst(&b));
    assert_ne!(worst(&a), worst(&c));
}

/// Vertex stages run one point a case, each in its own 1x1 viewport, on
/// the device and on OpenGL: the generated transforms keep every case on
/// screen, so each output is compared.
#[test]
fn vertex_stages_pass_on_both_sides_with_every_case_drawn() {
    for file in [
        "glsl/3.3-phong.vert",
        "glsl/4-point-light.vert",
        "glsl/3.2-blinn-phong-gouraud-fixed.vert",
    ] {
        let Some(r) = sweep(&[file], &options(1000)) else {
            return;
        };
        let s = only(&r);
        assert_eq!(s.verdict, Verdict::Pass, "{file}: {s:#?}");
        assert_eq!(
            (s.tally.passed, s.tally.clipped),
            (1000, 0),
            "{file}: {s:#?}"
        );
        let gl =
            s.gl.as_ref()
                .unwrap_or_else(|| panic!("{file}: GL judged: {s:#?}"));
        assert_eq!(
            (gl.passed, gl.mismatched, gl.clipped),
            (1000, 0, 0),
            "{file}: {s:#?}"
        );
    }
}

/// A probe's point is one pixel wide: the device runs the three other
/// fragments of its 2x2 quad as helpers with the point's inputs, so a
/// derivative of an input is 0 and of the window position 1, on both
/// devices as in the evaluation.
#[test]
fn a_point_s_derivatives_are_its_quad_s() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("deriv.frag");
    std::fs::write(
        &f,
        "#version 330 core\nin vec2 uv;\nout vec4 c;\nvoid main() {\n  \
        c = vec4(dFdx(uv.x) + 0.5, fwidth(uv.y) + 0.25, dFdx(gl_FragCoord.x), \
        dFdy(gl_FragCoord.y * uv.x));\n}\n",
    )
    .unwrap();
    let Some(r) = sweep(&[f.to_str().unwrap()], &options(256)) else {
        return;
    };
    let s = only(&r);
    assert_eq!(s.verdict, Verdict::Pass, "{s:#?}");
    assert_eq!(s.tally.passed, 256, "{s:#?}");
    let gl = s.gl.as_ref().expect("GL judged");
    assert_eq!((gl.passed, gl.mismatched), (256, 0), "{s:#?}");
}

/// A depth-only pass (no colour output) is judged by the depth it leaves:
/// the depth it writes (or the point's), read back from the depth buffer
/// on both sides; a discarded case leaves the buffer's clear value.
#[test]
fn a_depth_only_pass_is_judged_by_its_depth() {
    let Some(r) = sweep(&["tests/fixtures/sweep/depth.frag"], &options(256)) else {
        return;
    };
    let s = only(&r);
    assert_eq!(s.verdict, Verdict::Pass, "{s:#?}");
    assert_eq!(s.tally.mismatched, 0, "{s:#?}");
    // Some cases discard, the others write a depth between 0.25 and 0.75.
    assert!(s.tally.discarded > 10, "{s:#?}");
    assert!(s.tally.passed - s.tally.discarded > 10, "{s:#?}");
    let worst = s.tally.worst.as_ref().expect("a judged case");
    assert!((0.25..=0.75).contains(&worst.expected), "{worst:?}");
    let gl = s.gl.as_ref().expect("OpenGL judged");
    assert_eq!((gl.passed, gl.mismatched), (s.tally.passed, 0), "{s:#?}");
}

/// A stage the evaluation cannot judge is named `unchecked` with its
/// reason, never passed.
#[test]
fn what_cannot_be_checked_is_unchecked_with_its_reason() {
    if sweep(&["glsl/3.3-phong.frag"], &options(1)).is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("line.frag");
    std::fs::write(
        &f,
        "#version 330 core\nin float u;\nout vec4 c;\nuniform sampler1D ramp;\n\
        void main() { c = texture(ramp, u); }\n",
    )
    .unwrap();
    let r = sweep(&[f.to_str().unwrap()], &options(8)).unwrap();
    let s = only(&r);
    assert_eq!(s.verdict, Verdict::Unchecked, "{s:#?}");
    assert!(
        s.reason.as_deref().unwrap().contains("`ramp` (D1"),
        "{s:#?}"
    );
    // A derivative only the left column of each 2x2 quad takes is
    // undefined there: those cases are unstable, the others compared.
    let f = dir.path().join("deriv.frag");
    std::fs::write(
        &f,
        "#version 330 core\nin vec2 uv;\nout vec4 c;\nvoid main() {\n  c = vec4(0.0);\n  \
        if (fract(gl_FragCoord.x * 0.5) < 0.5) { c = vec4(dFdx(uv), 0.0, 1.0); }\n}\n",
    )
    .unwrap();
    let r = sweep(&[f.to_str().unwrap()], &options(64)).unwrap();
    let s = only(&r);
    assert!(s.tally.unstable > 0 && s.tally.passed > 0, "{s:#?}");
    assert_eq!(s.tally.mismatched, 0, "{s:#?}");
    let why = s.tally.first_unstable.as_deref().unwrap();
    assert!(why.contains("non-uniform"), "{s:#?}");
    let f = dir.path().join("loop.frag");
    std::fs::write(
        &f,
        "#version 330 core\nuniform int n;\nout vec4 c;\nvoid main() {\n  float s = 0.0;\n  \
        for (int i = 0; i >= 0; i += n) { s += 1.0; }\n  c = vec4(s);\n}\n",
    )
    .unwrap();
    let r = sweep(&[f.to_str().unwrap()], &options(8)).unwrap();
    let s = only(&r);
    assert_ne!(s.verdict, Verdict::Pass, "{s:#?}");
}

#[test]
fn the_cli_prints_a_verdict_per_stage_and_the_seed() {
    if common::gpu().is_none() || !common::require_gl() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args([
            "check",
            "--probe",
            "glsl/variants",
            "--cases",
            "32",
            "--seed",
            "5",
            "--out-dir",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("seed 5 (repeat with --seed 5)"), "{text}");
    assert!(
        text.contains("pass      glsl/variants/3.3-phong-reflect.frag"),
        "{text}"
    );
    let page = std::fs::read_to_string(dir.path().join("index.html")).unwrap();
    assert!(
        page.contains("glsl/variants/3.3-phong-reflect.frag") && page.contains("seed 5"),
        "{page}"
    );
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(["check", "--probe", "no/such/file.frag"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no/such/file.frag"));
    for (args, said) in [
        (&["check", "--probe"][..], "needs shader files or folders"),
        (
            &["check", "--probe", "glsl", "--cases", "0"][..],
            "--cases must be at least 1",
        ),
        (&["check", "--cases", "8"][..], "--probe"),
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_shadercheck"))
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(said), "{args:?}: {err}");
    }
}

/// A textured normal-mapping shader written for this project passes; the
/// port's sign error in its bitangent fails through OpenGL, which runs the
/// original, while the device agrees with the port.
#[test]
fn a_sign_error_in_a_normal_mapping_port_fails_without_a_model() {
    let file = "tests/fixtures/sweep/normal-map.frag";
    let Some(r) = sweep(&[file], &options(1000)) else {
        return;
    };
    let s = only(&r);
    assert_eq!(s.verdict, Verdict::Pass, "{s:#?}");
    assert!(s.tally.passed >= 990, "{s:#?}");
    assert_eq!(s.gl.as_ref().expect("GL judged").mismatched, 0, "{s:#?}");
    let opts = Options {
        port: PortOptions {
            fault: Some(shadercheck::port::PortFault::NegateCross),
            ..Default::default()
        },
        ..options(256)
    };
    let r = sweep(&[file], &opts).unwrap();
    let s = only(&r);
    assert_eq!(s.verdict, Verdict::Fail, "{s:#?}");
    assert_eq!(s.tally.mismatched, 0, "{s:#?}");
    assert!(s.gl.as_ref().expect("GL judged").mismatched > 0, "{s:#?}");
}

/// Struct uniforms (loose, an array of them, one in a named block), in a
/// shader written for this project, are given to OpenGL field by field:
/// OpenGL judges every case and agrees; the struct's bytes moved on the
/// device's side (the device and the evaluation read them alike) fail
/// through OpenGL, which reads the fields by name.
#[test]
fn struct_uniforms_are_judged_by_opengl_field_by_field() {
    let file = "tests/fixtures/sweep/struct-lights.frag";
    let Some(r) = sweep(&[file], &options(1000)) else {
        return;
    };
    let s = only(&r);
    assert_eq!(s.verdict, Verdict::Pass, "{s:#?}");
    let gl = s.gl.as_ref().expect("OpenGL judged the stage");
    assert_eq!(gl.passed, 1000, "{s:#?}");
    // Each is its block's last member: moved back a vec4.
    for member in ["FragmentUniforms.material", "Scene.sun"] {
        let opts = Options {
            misplace: Some((member.into(), -16)),
            ..options(256)
        };
        let r = sweep(&[file], &opts).unwrap();
        let s = only(&r);
        assert_eq!(s.verdict, Verdict::Fail, "{member}: {s:#?}");
        assert_eq!(s.tally.mismatched, 0, "{member}: the device agrees: {s:#?}");
        assert!(s.gl.as_ref().unwrap().mismatched > 0, "{member}: {s:#?}");
    }
}

/// A fragment stage whose output is a `float` or a `vec2` is drawn into a
/// target of as many components (WebGPU refuses a wider one) and judged
/// on both sides.
#[test]
fn one_and_two_component_outputs_are_judged() {
    every_case_passes_on_both_sides(
        &[
            "tests/fixtures/sweep/luminance.frag",
            "tests/fixtures/sweep/flow.frag",
        ],
        256,
    );
}

/// Cube, 2D-array, 3D and cube-array textures (a skybox's reflection, a
/// layer of an array, a volume and its size, a cube of an array) are
/// bound white as their types on both sides: the device and
/// OpenGL agree with the evaluation on every case, and the colour is the
/// texture's times the lighting, so a side that bound nothing (black)
/// would mismatch.
#[test]
fn cube_and_array_textures_are_bound_on_both_sides() {
    every_case_passes_on_both_sides(
        &[
            "tests/fixtures/sweep/environment.frag",
            "tests/fixtures/sweep/volume.frag",
        ],
        256,
    );
}

/// Matrix attributes (an instance's `mat4`, a `mat3`) are fed a column a
/// location on the device (the port's split) and on OpenGL (by name, a
/// pointer a column): both agree with the evaluation on every case, and
/// OpenGL given the columns in the other order mismatches every one.
#[test]
fn matrix_attributes_are_fed_a_column_a_location_on_both_sides() {
    every_case_passes_on_both_sides(&["tests/fixtures/sweep/instanced.vert"], 256);
}

/// A shadow sampler: a 2D depth texture at depth 1, compared `LessEqual`
/// on both sides. With the reference depth over [-1.5, 2.5] the cases
/// are shadowed and lit, and each side agrees with the evaluation on
/// every one (a side without the comparison would read the depth itself,
/// 1, and light the shadowed cases).
#[test]
fn shadow_samplers_compare_on_both_sides() {
    let Some(r) = sweep(&["tests/fixtures/sweep/shadow.frag"], &options(256)) else {
        return;
    };
    let s = only(&r);
    assert_eq!(s.verdict, Verdict::Pass, "{s:#?}");
    // The comparisons exactly at 1 (within the reference's bound) are
    // ambiguous; every other case is judged.
    assert_eq!(s.tally.passed + s.tally.ambiguous, 256, "{s:#?}");
    assert!(s.tally.passed > 250, "{s:#?}");
    let gl = s.gl.as_ref().expect("OpenGL judged");
    assert_eq!(gl.passed, s.tally.passed, "{s:#?}");
}

/// The port's rewrites of `bool` arrays (to `uvec4` elements) and of
/// `mat2`/`mat3x2` members (to `vec4` columns), read back on the device:
/// the device agrees with the evaluation of the port, and OpenGL, given
/// the same values for the original declarations, agrees too.
#[test]
fn bool_and_two_row_matrix_rewrites_read_back_as_opengl_reads_the_original() {
    every_case_passes_on_both_sides(
        &[
            "tests/fixtures/port/bool-arrays.frag",
            "tests/fixtures/port/two-row-matrices.frag",
        ],
        256,
    );
}

/// Each of `files` passes every one of `n` cases on the device and on
/// OpenGL.
fn every_case_passes_on_both_sides(files: &[&str], n: usize) {
    let Some(r) = sweep(files, &options(n)) else {
        return;
    };
    assert_eq!(r.shaders.len(), files.len(), "{r:#?}");
    for s in &r.shaders {
        assert_eq!(s.verdict, Verdict::Pass, "{s:#?}");
        assert_eq!(s.tally.passed, n, "{s:#?}");
        let gl = s.gl.as_ref().expect("OpenGL judged");
        assert_eq!(gl.passed, n, "{s:#?}");
    }
}
