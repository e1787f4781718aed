//! Every diagnostic names the file and line the user wrote, never a line of
//! the upgraded GLSL. Snapshots record exactly what a user sees.

use crate::common;

use common::{snap_name, translate_dir};
use shadercheck::jobs::Status;
use shadercheck::testing;

#[test]
fn malformed_inputs_give_diagnostics_at_their_original_lines() {
    let outcomes = translate_dir("tests/fixtures/bad");
    assert!(outcomes.len() >= 8);
    for o in &outcomes {
        assert_eq!(o.status, Status::Failed, "{} must fail", o.job.file_name());
        assert!(o
            .diagnostics
            .iter()
            .any(|d| d.is_error() && d.location.line > 0));
        // What a user's own snapshot test records (`shadercheck::testing`).
        snapshot!(
            snap_name("diag", &o.job.file_name()),
            testing::diagnostics(&o.job.path)
        );
    }
}

#[test]
fn a_naga_error_after_a_flattened_block_points_at_the_written_line() {
    let o = translate_dir("tests/fixtures/bad")
        .into_iter()
        .find(|o| o.job.file_name() == "after-block.frag")
        .unwrap();
    let d = &o.diagnostics[0];
    assert_eq!(d.code, shadercheck::diag::Code::NagaGlsl);
    assert_eq!((d.location.line, d.location.column), (14, 25), "{d:#?}");
}

#[test]
fn the_3_2_defect_diagnostic_matches_snapshot() {
    let o = translate_dir("glsl")
        .into_iter()
        .find(|o| o.job.file_name() == "3.2-blinn-phong-gouraud.vert")
        .unwrap();
    snapshot!("diag__corpus_3_2", testing::diagnostics(&o.job.path));
    snapshot_json!("diag__corpus_3_2_json", &o.diagnostics);
}

/// A WGSL round-trip failure is reported at the GLSL declaration its WGSL
/// item came from (naga's WGSL spans mean nothing in the user's file).
#[test]
fn wgsl_round_trip_failures_name_the_glsl_declaration() {
    use shadercheck::port::{self, PortOptions};
    use shadercheck::source::SourceFile;
    let src = SourceFile::read("glsl/3.3-phong.frag".as_ref()).unwrap();
    let p =
        port::port_standalone(&src, shadercheck::Stage::Fragment, PortOptions::default()).unwrap();
    let t = shadercheck::translate::translate(&p).unwrap();
    let wgsl = &t.wgsl;
    // A byte inside the `Materials` struct, and one inside `fn main_1`.
    let in_struct = wgsl.find("struct Materials").unwrap() + 20;
    let d = shadercheck::translate::declaration_of(&p, wgsl, in_struct).unwrap();
    assert_eq!(
        (d.file.as_str(), d.line),
        ("glsl/3.3-phong.frag", 3),
        "{d:?}"
    );
    let in_main = wgsl.find("fn main_1").unwrap() + 12;
    let d = shadercheck::translate::declaration_of(&p, wgsl, in_main).unwrap();
    assert_eq!(d.line, 18, "{d:?}");
}
