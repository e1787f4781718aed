//! `check` on lavapipe: every corpus scene passes, and the check bites on
//! four kinds of real fault (naga's scoping miscompile, a layout fault, an
//! equation fault, a transform fault). Under `CI=true` a missing adapter
//! fails these tests; elsewhere they skip.

use std::path::Path;
use std::sync::OnceLock;

use shadercheck::check::{self, CheckResult, Options, Verdict};
use shadercheck::gpu::Gpu;
use shadercheck::port::PortOptions;
use shadercheck::render::Faults;

fn gpu() -> Option<&'static Gpu> {
    static GPU: OnceLock<Option<Gpu>> = OnceLock::new();
    GPU.get_or_init(|| match Gpu::new(None) {
        Ok(g) => Some(g),
        Err(e) => {
            assert!(
                std::env::var("CI").as_deref() != Ok("true"),
                "CI=true needs a Vulkan adapter: {e}"
            );
            eprintln!("skipping GPU test: {e}");
            None
        }
    })
    .as_ref()
}

fn run(gpu: &Gpu, scene: &str, faults: Faults) -> CheckResult {
    let o = Options {
        worst: 20,
        out_dir: None,
        faults,
    };
    check::check_scene(gpu, Path::new(scene), &o).unwrap_or_else(|d| panic!("{scene}: {d:#?}"))
}

#[test]
fn every_corpus_scene_passes_with_no_mismatching_pixel() {
    let Some(gpu) = gpu() else { return };
    let scenes = check::scene_files(&[], Path::new("scenes")).unwrap();
    assert!(scenes.len() >= 21);
    for s in scenes {
        let r = run(gpu, s.to_str().unwrap(), Faults::default());
        assert_eq!(r.verdict, Verdict::Pass, "{}: {:#?}", r.scene, r.worst);
        assert_eq!(r.pixels.mismatched, 0, "{}", r.scene);
        // Not vacuous: most covered pixels are compared value by value,
        // and flagged pixels are a small part of them.
        assert!(r.pixels.compared > 20_000, "{}: {:?}", r.scene, r.pixels);
        assert!(
            r.pixels.edge + r.pixels.ambiguous < r.pixels.compared / 5,
            "{}: {:?}",
            r.scene,
            r.pixels
        );
        assert!(r.error.max_ratio <= 1.0);
        assert!(!r.effects.is_empty());
    }
}

#[test]
fn naga_io_block_miscompile_fails_the_check() {
    let Some(gpu) = gpu() else { return };
    let scene = "scenes/sphere-phong-directional.toml";
    assert_eq!(run(gpu, scene, Faults::default()).verdict, Verdict::Pass);
    let faults = Faults {
        port: PortOptions {
            flatten_io_blocks: false,
        },
        ..Faults::default()
    };
    let r = run(gpu, scene, faults);
    assert_eq!(r.verdict, Verdict::Fail);
    // The vertex input `normal` reads the block member instead: the whole
    // sphere is shaded from a wrong normal.
    assert!(
        r.pixels.mismatched > r.pixels.compared / 2,
        "{:?}",
        r.pixels
    );
}

#[test]
fn a_member_packed_at_a_wrong_offset_fails_at_every_lit_pixel() {
    let Some(gpu) = gpu() else { return };
    let scene = "scenes/sphere-directional-diffuse.toml";
    let faults = Faults {
        misplace: Some(("Materials.diffuse".into(), 4)),
        ..Faults::default()
    };
    let good = run(gpu, scene, Faults::default());
    let r = run(gpu, scene, faults);
    assert_eq!(r.verdict, Verdict::Fail);
    // The diffuse colour's channels are shifted by one: every lit pixel
    // (n.l > 0, about half the sphere) is wrong, the dark side (colour 0)
    // is not.
    let lit = good.pixels.compared as f64 * 0.4;
    assert!(r.pixels.mismatched as f64 > lit, "{:?}", r.pixels);
    assert!(r
        .worst
        .iter()
        .all(|w| w.terms.is_some_and(|t| t.n_dot_l > 0.0)));
}

#[test]
fn a_wrong_ambient_form_fails_where_the_forms_differ() {
    let Some(gpu) = gpu() else { return };
    let r = run(
        gpu,
        "tests/fixtures/check/floor-declared-additive.toml",
        Faults::default(),
    );
    assert_eq!(r.verdict, Verdict::Fail);
    assert!(r.pixels.mismatched > 1000, "{:?}", r.pixels);
    // max(I Kd, Ka) and I Kd + Ka agree where I = 0 (the dark side: both
    // Ka) and differ by up to Ka where the light falls: every listed
    // mismatch is lit.
    let bad: Vec<_> = r.worst.iter().filter(|w| w.ratio > 1.0).collect();
    assert!(!bad.is_empty());
    assert!(
        bad.iter().all(|w| w.terms.is_some_and(|t| t.n_dot_l > 0.0)),
        "{bad:#?}"
    );
}

#[test]
fn a_light_moved_by_the_model_matrix_fails_once_the_model_rotates() {
    let Some(gpu) = gpu() else { return };
    let still = run(
        gpu,
        "tests/fixtures/check/light-by-viewmodel-identity.toml",
        Faults::default(),
    );
    assert_eq!(still.verdict, Verdict::Pass, "{:#?}", still.worst);
    let turned = run(
        gpu,
        "tests/fixtures/check/light-by-viewmodel-rotated.toml",
        Faults::default(),
    );
    assert_eq!(turned.verdict, Verdict::Fail);
    assert!(turned.pixels.mismatched > 1000, "{:?}", turned.pixels);
}

#[test]
fn the_defective_listing_is_an_expected_failure() {
    let Some(gpu) = gpu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("blinn-phong-gouraud.toml");
    let text = std::fs::read_to_string("scenes/sphere-blinn-phong-gouraud-fixed.toml")
        .unwrap()
        .replace(
            "program = \"blinn-phong-gouraud-fixed\"",
            "program = \"blinn-phong-gouraud\"",
        );
    let manifest = std::fs::canonicalize("glsl/programs.toml").unwrap();
    std::fs::write(
        &scene,
        format!("manifest = {:?}\n{text}", manifest.display().to_string()),
    )
    .unwrap();
    let r = run(gpu, scene.to_str().unwrap(), Faults::default());
    assert_eq!(r.verdict, Verdict::Expected, "{:#?}", r.diagnostics);
}
