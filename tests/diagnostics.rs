//! Every diagnostic names the file and line the user wrote, never a line of
//! the upgraded GLSL. Snapshots record exactly what a user sees.

mod common;

use common::{snap_name, translate_dir};
use shadercheck::diag;
use shadercheck::jobs::Status;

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
        let sources: Vec<_> = o.source.iter().collect();
        snapshot!(
            snap_name("diag", &o.job.file_name()),
            diag::render(&o.diagnostics, &sources)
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
    let sources: Vec<_> = o.source.iter().collect();
    snapshot!("diag__corpus_3_2", diag::render(&o.diagnostics, &sources));
    snapshot_json!("diag__corpus_3_2_json", &o.diagnostics);
}
