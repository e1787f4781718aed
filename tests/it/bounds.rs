//! The per-pixel bound of a Phong program: much the same wherever the
//! object is drawn, no wider however finely it is tessellated, and tight
//! enough that
//! faults of 1% in the specular term and of 0.1% in the diffuse term fail
//! `check`, at the frame's centre and at its far corner alike.

use crate::common;

use std::path::{Path, PathBuf};

use shadercheck::check::{self, CheckResult, Options, Verdict};
use shadercheck::compare::{class_code, Class, TABLE_STRIDE};

const CENTRE: &str = "tests/fixtures/bounds/phong-centre.toml";
const CORNER: &str = "tests/fixtures/bounds/phong-corner.toml";
const FINE: &str = "tests/fixtures/bounds/phong-fine.toml";

/// `scene` checked against a copy of `glsl/` whose `3.3-phong.frag` has
/// `edit` applied (none: the original), with the per-pixel table.
fn checked(scene: &str, edit: Option<(&str, &str)>) -> Option<CheckResult> {
    let gpu = common::gpu()?;
    let dir = tempfile::tempdir().unwrap();
    let glsl = dir.path().join("glsl");
    common::copy_dir(Path::new("glsl"), &glsl);
    if let Some((from, to)) = edit {
        let path = glsl.join("3.3-phong.frag");
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(from), "3.3-phong.frag has no `{from}`");
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    }
    let manifest = glsl.join("programs.toml");
    let text = std::fs::read_to_string(scene).unwrap();
    let path: PathBuf = dir.path().join("scene.toml");
    std::fs::write(
        &path,
        format!("manifest = {:?}\n{text}", manifest.display().to_string()),
    )
    .unwrap();
    let o = Options {
        worst: 1,
        images: true,
        faults: Default::default(),
        program: None,
        oracle: check::Oracle::Reference,
    };
    Some(check::check_scene(gpu, &path, &o).unwrap_or_else(|d| panic!("{scene}: {d:#?}")))
}

/// The median bound of the green channel over the passing pixels lit
/// well above the ambient floor (green 0.266): where the diffuse and
/// specular terms, and so the interpolated vectors' bounds, show.
fn median_lit_bound(r: &CheckResult) -> f64 {
    let t = common::pixel_table(r);
    let pass = class_code(Class::Pass);
    let mut bounds: Vec<f64> = t
        .class
        .iter()
        .enumerate()
        .filter(|(_, c)| **c == pass)
        .map(|(k, _)| &t.values[k * TABLE_STRIDE..(k + 1) * TABLE_STRIDE])
        .filter(|v| v[5] > 0.35)
        .map(|v| f64::from(v[9]))
        .collect();
    assert!(bounds.len() > 5_000, "{} lit pixels", bounds.len());
    bounds.sort_by(f64::total_cmp);
    bounds[bounds.len() / 2]
}

#[test]
fn a_phong_program_s_bound_is_the_same_anywhere_in_the_frame_and_at_any_tessellation() {
    let Some(centre) = checked(CENTRE, None) else {
        return;
    };
    let corner = checked(CORNER, None).unwrap();
    let fine = checked(FINE, None).unwrap();
    for (name, r) in [("centre", &centre), ("corner", &corner), ("fine", &fine)] {
        assert_eq!(r.verdict, Verdict::Pass, "{name}: {:#?}", r.worst);
        assert_eq!(r.pixels.unstable, 0, "{name}");
        // How far the bound is above the device's own error, measured on
        // lavapipe (about 250 here, 12,000 with the bound anchored at the
        // framebuffer origin over the barycentrics): a regression guard,
        // not the device's allowance.
        let tight = r.error.median_bound_over_error.expect("lit pixels");
        assert!(tight < 1_000.0, "{name}: median bound / error {tight}");
    }
    let (c, k, f) = (
        median_lit_bound(&centre),
        median_lit_bound(&corner),
        median_lit_bound(&fine),
    );
    eprintln!(
        "median lit bound: centre {c:.3e}, corner {k:.3e} ({:.2}x), 3x finer {f:.3e} ({:.2}x); \
         the device's mean error: centre {:.3e}, corner {:.3e} ({:.2}x)",
        k / c,
        f / c,
        centre.error.mean_abs,
        corner.error.mean_abs,
        corner.error.mean_abs / centre.error.mean_abs
    );
    // lavapipe sets its planes up at the framebuffer origin, so part of
    // its rounding grows with the distance from it (its mean error here
    // grows 1.3x from the centre to the corner): the bound's origin term
    // grows with it, about 1.7x. The triangle-relative part does not move.
    assert!(
        k / c < 2.0 && c / k < 2.0,
        "the corner's bound {k:e} against the centre's {c:e}"
    );
    assert!(f <= c * 1.05, "3x finer {f:e} against {c:e}");
}

#[test]
fn small_specular_and_diffuse_faults_fail_a_phong_program_at_the_centre_and_the_far_corner() {
    let faults = [
        (
            "shininess x1.01",
            (
                "pow(intSpec,Material.shininess)",
                "pow(intSpec,Material.shininess * 1.01)",
            ),
        ),
        (
            "specular x1.01",
            (
                "spec = Material.specular * pow",
                "spec = Material.specular * 1.01 * pow",
            ),
        ),
        (
            "diffuse x0.999",
            (
                "intensity * Material.diffuse + spec",
                "intensity * Material.diffuse * 0.999 + spec",
            ),
        ),
    ];
    for scene in [CENTRE, CORNER] {
        for (name, edit) in faults {
            let Some(r) = checked(scene, Some(edit)) else {
                return;
            };
            assert_eq!(r.verdict, Verdict::Fail, "{name} at {scene}");
            // The highlight (n.h near 1) for the specular faults, the lit
            // side for the diffuse one: thousands of pixels each.
            assert!(
                r.pixels.mismatched > 1_000,
                "{name} at {scene}: {} mismatched",
                r.pixels.mismatched
            );
        }
    }
}
