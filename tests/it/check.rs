//! `check` on lavapipe: every corpus scene passes, and the check bites on
//! four kinds of real fault (naga's scoping miscompile, a layout fault, an
//! equation fault, a transform fault). Under `CI=true` a missing adapter
//! fails these tests; elsewhere they skip.

use std::path::Path;

use crate::common;

use common::{gpu, scene_variant};
use shadercheck::check::{self, CheckResult, Options, Verdict};
use shadercheck::gpu::Gpu;
use shadercheck::port::PortOptions;
use shadercheck::render::Faults;

fn run(gpu: &Gpu, scene: &str, faults: Faults) -> CheckResult {
    run_as(gpu, scene, faults, false)
}

fn run_as(gpu: &Gpu, scene: &str, faults: Faults, images: bool) -> CheckResult {
    let o = Options {
        worst: 20,
        images,
        faults,
        program: None,
        oracle: shadercheck::check::Oracle::Reference,
    };
    check::check_scene(gpu, Path::new(scene), &o).unwrap_or_else(|d| panic!("{scene}: {d:#?}"))
}

#[test]
fn every_corpus_scene_passes_with_no_mismatching_pixel() {
    let Some(gpu) = gpu() else { return };
    let scenes = check::scene_files(&[], Path::new("scenes")).unwrap();
    // The corpus's scenes, counted: a scene added or lost is seen here.
    assert_eq!(scenes.len(), 32);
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
        assert!(
            r.pixels.unstable < r.pixels.compared / 20,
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
            ..PortOptions::default()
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
    assert_eq!(
        good.verdict,
        Verdict::Pass,
        "the control: {:#?}",
        good.worst
    );
    let r = run_as(gpu, scene, faults, true);
    assert_eq!(r.verdict, Verdict::Fail);
    // The shader computes I Kd with Kd = (0.6, 0.8, 0.6, 1): moved 4 bytes,
    // it reads (0, 0.6, 0.8, 0.6), so the device draws I (0, 0.6, 0.8, 0.6)
    // where the reference has I Kd (I is the reference's alpha, the same
    // interpolated intensity). Over every pixel: where that colour is more
    // than twice its bound away the pixel must not pass, and where it is
    // within half its bound (the dark side, I = 0) it must not mismatch.
    let (must_fail, must_hold) = common::assert_fault_located(&r, |reference| {
        let i = reference[3];
        let drawn = [0.0, 0.6 * i, 0.8 * i, 0.6 * i];
        let e = [0, 1, 2, 3].map(|c| (drawn[c] - reference[c]).abs());
        (e, e)
    });
    // Both sides of the terminator are there (the light is at (1, 1, 1):
    // the dark side is a crescent of the visible disc).
    assert!(
        must_fail > 10_000 && must_hold > 1_000,
        "{must_fail} {must_hold}"
    );
}

#[test]
fn a_wrong_ambient_form_fails_where_the_forms_differ() {
    let Some(gpu) = gpu() else { return };
    let r = run_as(
        gpu,
        "tests/fixtures/check/floor-declared-additive.toml",
        Faults::default(),
        true,
    );
    assert_eq!(r.verdict, Verdict::Fail);
    // The vertex stage writes max(I Kd, Ka), interpolated; the reference
    // is the declared I Kd + Ka, interpolated: ref = a + Ka with a the
    // interpolated I Kd (0 <= I <= 1). Their difference is the
    // interpolation of min(a_v, Ka) over the triangle's vertices, which
    // lies between a Ka / max(Kd, Ka) (as min(a_v, Ka) >= a_v Ka /
    // max(Kd, Ka) for 0 <= a_v <= Kd) and min(a, Ka) (min is concave). So
    // over every pixel judged: where the lower end is more than twice the
    // bound the pixel must mismatch, where the upper end is within half of
    // it (the dark side, a = 0) it must pass.
    let (kd, ka) = ([0.6, 0.8, 0.6, 1.0], [0.2, 0.266, 0.2, 1.0]);
    let (must_fail, must_hold) = common::assert_fault_located(&r, |reference| {
        let a = [0, 1, 2, 3].map(|c| (reference[c] - ka[c]).max(0.0));
        (
            [0, 1, 2, 3].map(|c| a[c] * ka[c] / f64::max(kd[c], ka[c])),
            [0, 1, 2, 3].map(|c| a[c].min(ka[c])),
        )
    });
    assert!(
        must_fail > 10_000 && must_hold > 1_000,
        "{must_fail} {must_hold}"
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
    let (_dir, scene) = scene_variant(
        "scenes/sphere-blinn-phong-gouraud-fixed.toml",
        &[(
            "program = \"blinn-phong-gouraud-fixed\"",
            "program = \"blinn-phong-gouraud\"",
        )],
    );
    let r = run(gpu, scene.to_str().unwrap(), Faults::default());
    assert_eq!(r.verdict, Verdict::Expected, "{:#?}", r.diagnostics);
}

fn cli(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(args)
        .output()
        .unwrap();
    let s = |b: Vec<u8>| String::from_utf8(b).unwrap();
    (
        out.status.code().unwrap_or(-1),
        s(out.stdout),
        s(out.stderr),
    )
}

#[test]
fn check_cli_writes_json_and_images_and_exits_by_verdict() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let (code, json, err) = cli(&[
        "check",
        "scenes/sphere-point-light.toml",
        "--format",
        "json",
        "--out-dir",
        out,
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let r = &v["results"][0];
    assert_eq!(r["verdict"], "pass");
    assert_eq!(r["program"], "point-light");
    for key in [
        "compared",
        "mismatched",
        "edge",
        "ambiguous",
        "unstable",
        "coverage",
    ] {
        assert!(r["pixels"][key].is_u64(), "pixels.{key}");
    }
    for key in ["max_abs", "mean_abs", "p99_abs", "rmse", "max_ratio"] {
        assert!(r["error"][key].is_f64(), "error.{key}");
    }
    for key in ["gpu", "reference", "compare"] {
        assert!(r["timings_ms"][key].is_f64(), "timings_ms.{key}");
    }
    assert!(r["effects"]
        .as_array()
        .unwrap()
        .iter()
        .any(|e| e == "specular:gated"));
    for name in ["gpu", "reference", "heatmap", "mask"] {
        let path = r["images"][name].as_str().unwrap();
        let img = image::open(path).unwrap();
        assert_eq!(img.width(), 257, "{name}");
    }
    assert_eq!(v["summary"]["passed"], 1);
    // The program's layout, as `layout --format json` gives it.
    let blocks = r["layout"]["blocks"]
        .as_array()
        .expect("the layout is reported");
    assert!(blocks.iter().any(|b| b["name"] == "Matrices"), "{blocks:?}");
    assert!(!r["layout"]["interface"].as_array().unwrap().is_empty());

    // A program name checks every scene of that program.
    let (code, text, _) = cli(&["check", "spotlight", "--no-images"]);
    assert_eq!(code, 0);
    assert!(
        text.contains("fig-5-spotlight") && text.contains("sphere-spotlight"),
        "{text}"
    );
    // A failing result exits 1 and lists its worst pixels.
    let (code, text, _) = cli(&[
        "check",
        "tests/fixtures/check/light-by-viewmodel-rotated.toml",
        "--no-images",
    ]);
    assert_eq!(code, 1);
    assert!(text.contains("FAIL") && text.contains("ratio"), "{text}");
    // The text fits 100 columns, details below each row.
    for line in text.lines() {
        assert!(
            line.chars().count() <= 100,
            "{} columns: {line}",
            line.chars().count()
        );
    }
    // Bad input exits 2 with the file named.
    let (code, _, err) = cli(&["check", "no/such/scene.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("no/such/scene.toml"), "{err}");
    let (code, _, err) = cli(&["check", "no-such-program"]);
    assert_eq!(code, 2);
    assert!(err.contains("no-such-program"), "{err}");
}

#[test]
fn a_normal_matrix_the_host_left_uninverted_fails_the_check() {
    let Some(gpu) = gpu() else { return };
    // Non-uniformly scaled: the upper 3x3 of view_model is not the normal
    // matrix. The reference derives its matrices itself, so the host's
    // fault is not in both sides.
    let scene = "scenes/fig-2.1-nonuniform-scale.toml";
    assert_eq!(run(gpu, scene, Faults::default()).verdict, Verdict::Pass);
    let faults = Faults {
        uninverted_normal_matrix: true,
        ..Faults::default()
    };
    let r = run(gpu, scene, faults);
    assert_eq!(r.verdict, Verdict::Fail);
    let d = &r
        .diagnostics
        .iter()
        .find(|d| d.is_error())
        .expect("an error");
    assert_eq!(d.code, shadercheck::diag::Code::CheckInputs);
    assert!(d.message.contains("`normal_matrix`"), "{}", d.message);
}

#[test]
fn a_material_member_overridden_by_the_scene_reaches_both_sides() {
    let Some(gpu) = gpu() else { return };
    let scene = "scenes/sphere-directional-diffuse.toml";
    let over = |entry: &str| {
        scene_variant(
            scene,
            &[("[material]", &format!("[uniforms]\n{entry}\n\n[material]"))],
        )
    };
    let o = Options {
        worst: 1,
        images: false,
        faults: Faults::default(),
        program: None,
        oracle: check::Oracle::Both,
    };
    // The device draws the scene's diffuse of (0.2, 0.9, 0.2), not the
    // material's (0.6, 0.8, 0.6): the reference reads the override too.
    let (_dir, path) = over(r#""Materials.diffuse" = [0.2, 0.9, 0.2, 1.0]"#);
    let r = check::check_scene(gpu, &path, &o).unwrap();
    assert_eq!(r.verdict, Verdict::Pass, "{:#?}", r.worst);
    let lit = r.worst[0].reference.unwrap();
    assert!(lit[1] > 2.0 * lit[0], "{lit:?}");
    // A member fed from a light: the reference cannot follow, and says so.
    let (_dir, path) = over(r#""Lights.dir" = [0.0, 0.0, 1.0, 0.0]"#);
    let err = check::check_scene(gpu, &path, &o).unwrap_err();
    assert!(
        err[0].message.contains("`Lights.dir` is overridden"),
        "{err:#?}"
    );
}

#[test]
fn a_mesh_across_the_near_plane_is_refused_with_a_message() {
    let Some(gpu) = gpu() else { return };
    let (_dir, scene) = scene_variant(
        "scenes/sphere-phong-directional.toml",
        &[("eye = [0.0, 0.0, 4.0]", "eye = [0.0, 0.0, 1.2]")],
    );
    let o = Options {
        worst: 1,
        images: false,
        faults: Faults::default(),
        program: None,
        oracle: shadercheck::check::Oracle::Reference,
    };
    let err = check::check_scene(gpu, &scene, &o).unwrap_err();
    assert!(
        err[0].message.contains("crosses the near or far plane"),
        "{err:#?}"
    );
    assert!(err[0]
        .location
        .file
        .ends_with("sphere-phong-directional.toml"));
}

#[test]
fn probe_honours_the_case_tables_manifest_and_refuses_bad_tables() {
    if gpu().is_none() {
        return;
    }
    let (code, text, err) = cli(&[
        "probe",
        "--cases",
        "tests/fixtures/check/viewmodel-vertex.toml",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("probe light-by-viewmodel vertex shader"),
        "{text}"
    );
    // No [[case]]: bad input, not a wgpu panic.
    let (code, _, err) = cli(&["probe", "--cases", "tests/fixtures/check/no-cases.toml"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("no `[[case]]`") && err.contains("no-cases.toml"),
        "{err}"
    );
    // An unknown program: bad input (2), at the table's line.
    let (code, _, err) = cli(&[
        "probe",
        "--cases",
        "tests/fixtures/check/unknown-program-cases.toml",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unknown-program-cases.toml:1:"), "{err}");
}

/// GL 2.1's equation specialises on the scene too: without a specular
/// colour the term is not evaluated (and not listed), and the frame still
/// passes; with one it is.
#[test]
fn a_gl_scene_without_specular_evaluates_no_specular_term() {
    let Some(gpu) = gpu() else { return };
    let with = run(gpu, "scenes/legacy-phong-spot.toml", Faults::default());
    assert!(
        with.effects.contains(&"specular".to_string()),
        "{:?}",
        with.effects
    );
    let text = std::fs::read_to_string("scenes/legacy-phong-spot.toml")
        .unwrap()
        .replace(
            "specular = [0.8, 0.8, 0.8, 1.0]",
            "specular = [0.0, 0.0, 0.0, 1.0]",
        )
        .replace(
            "manifest = \"../glsl/legacy/programs.toml\"",
            &format!(
                "manifest = {:?}",
                std::fs::canonicalize("glsl/legacy/programs.toml")
                    .unwrap()
                    .display()
                    .to_string()
            ),
        );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no-specular.toml");
    std::fs::write(&path, text).unwrap();
    let without = run(gpu, path.to_str().unwrap(), Faults::default());
    assert_eq!(without.effects, ["gl2.1:1-lights:local-viewer"]);
    assert_eq!(without.verdict, shadercheck::check::Verdict::Pass);
    assert_eq!(without.pixels.mismatched, 0);
}

#[test]
fn a_scene_whose_every_pixel_overflows_verifies_nothing_and_fails() {
    let Some(gpu) = gpu() else { return };
    // Emissive plus scene ambient times material ambient: 3e38 + 3e38
    // overflows f32 at every pixel, on the GPU and in the reference. (Per
    // fragment: a Gouraud colour is clamped to [0, 1] per vertex, as GL
    // clamps `gl_FrontColor`, and is then exactly 1.)
    let legacy = std::fs::canonicalize("glsl/legacy/programs.toml").unwrap();
    let text = std::fs::read_to_string("scenes/legacy-phong-directional.toml")
        .unwrap()
        .replace("../glsl/legacy/programs.toml", legacy.to_str().unwrap())
        .replace(
            "emissive = [0.02, 0.0, 0.0, 1.0]",
            "emissive = [3e38, 3e38, 3e38, 1.0]",
        )
        .replace(
            "ambient = [0.2, 0.266, 0.2, 1.0]",
            "ambient = [3e38, 3e38, 3e38, 1.0]",
        )
        .replace(
            "ambient = [0.2, 0.2, 0.2, 1.0]",
            "ambient = [1.0, 1.0, 1.0, 1.0]",
        );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("overflow.toml");
    std::fs::write(&path, text).unwrap();
    let r = run(gpu, path.to_str().unwrap(), Faults::default());
    assert_eq!(r.verdict, Verdict::Fail, "{:?}", r.pixels);
    assert!(
        r.pixels.unstable > 20_000 && r.pixels.verified == 0,
        "{:?}",
        r.pixels
    );
    assert!(
        r.diagnostics
            .iter()
            .any(|d| d.code == shadercheck::diag::Code::CheckUnverified),
        "{:#?}",
        r.diagnostics
    );
}

/// Every file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                todo.push(p);
            } else {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

#[test]
fn no_scene_name_writes_outside_the_output_folder_or_into_another_s_files() {
    if gpu().is_none() {
        return;
    }
    let scratch = tempfile::tempdir().unwrap();
    let root = scratch.path();
    let text = std::fs::read_to_string("scenes/sphere-directional-diffuse.toml").unwrap();
    let manifest = std::fs::canonicalize("glsl/programs.toml").unwrap();
    let text = format!("manifest = {:?}\n{text}", manifest.display().to_string());
    let names = [
        "...toml",
        "x/..toml",
        "data:,document.title='owned'.toml",
        "a#b?c%d e.toml",
        "one/same.toml",
        "two/same.toml",
    ];
    let mut scenes = Vec::new();
    for n in names {
        let p = root.join("scenes").join(n);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, &text).unwrap();
        scenes.push(p.display().to_string());
    }
    // A file of the user's beside the output folder, which must survive.
    std::fs::write(root.join("gpu.png"), b"the user's").unwrap();
    let before = files_under(root);
    let out = root.join("out");
    let mut args = vec![
        "check",
        "--format",
        "json",
        "--out-dir",
        out.to_str().unwrap(),
    ];
    args.extend(scenes.iter().map(String::as_str));
    let (code, json, err) = cli(&args);
    assert_eq!(code, 0, "{err}");
    let after = files_under(root);
    for f in &after {
        assert!(
            before.contains(f) || f.starts_with(&out),
            "written outside --out-dir: {}",
            f.display()
        );
    }
    assert_eq!(std::fs::read(root.join("gpu.png")).unwrap(), b"the user's");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let results = v["results"].as_array().unwrap();
    assert_eq!(results.len(), names.len());
    let mut ids: Vec<&str> = results.iter().map(|r| r["id"].as_str().unwrap()).collect();
    for id in &ids {
        assert!(
            !id.starts_with('.')
                && id
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "._-".contains(c)),
            "{id}"
        );
    }
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), names.len(), "ids are unique: {ids:?}");
    for r in results {
        for (_, path) in r["images"].as_object().unwrap() {
            let path = Path::new(path.as_str().unwrap());
            assert!(
                path.starts_with(&out) && path.is_file(),
                "{}",
                path.display()
            );
        }
    }
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    // Every `src` of the page is a path inside the folder.
    for src in page.split("src=\"").skip(1) {
        let src = &src[..src.find('"').unwrap()];
        let plain = Path::new(src)
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
        assert!(!src.contains(':') && plain, "{src}");
        assert!(out.join(src).is_file(), "{src}");
    }
}

#[test]
fn a_program_without_a_lighting_model_is_judged_by_its_evaluation() {
    if gpu().is_none() {
        return;
    }
    // A user's manifest: no section, title or model. The program's own
    // stages, evaluated on the CPU, judge it (tests/it/evaluated.rs).
    let (code, json, err) = cli(&[
        "check",
        "tests/fixtures/own/lit.toml",
        "--no-images",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["results"][0]["verdict"], "pass");
    assert_eq!(v["summary"]["passed"], 1);
    assert!(v["results"][0]["pixels"]["verified"].as_u64().unwrap() > 1000);
    if crate::common::require_gl() {
        let d = &v["results"][0]["gl"]["versus_port"];
        assert!(d["covered"].as_u64().unwrap() > 1000, "{d}");
        assert_eq!(v["results"][0]["gl"]["pixels"]["mismatched"], 0);
    }
}

#[test]
fn a_program_the_evaluation_cannot_draw_is_unchecked_never_passed() {
    if gpu().is_none() {
        return;
    }
    // A texel fetch from the scene's texture, which the evaluation does
    // not do.
    let (code, json, err) = cli(&[
        "check",
        "tests/fixtures/own/fetched.toml",
        "--no-images",
        "--format",
        "json",
    ]);
    assert_eq!(code, 1, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["results"][0]["verdict"], "unchecked", "{json}");
    assert_eq!(v["summary"]["unchecked"], 1);
    let notes = v["results"][0]["diagnostics"].to_string();
    assert!(notes.contains("a texel fetch"), "{notes}");
    assert!(!notes.contains("nothing was verified"), "{notes}");
}

#[test]
fn the_specular_form_is_checked_both_ways() {
    let Some(gpu) = gpu() else { return };
    // Each shader passes with its own form and fails with the other's.
    for (program, passes) in [
        ("phong-reflect", true),
        ("phong-directional", true),
        ("blinn-declared-reflect", false),
        ("reflect-declared-blinn", false),
    ] {
        let manifest = if passes {
            "../glsl/programs.toml"
        } else {
            "../tests/fixtures/check/programs.toml"
        };
        let text = std::fs::read_to_string("scenes/sphere-phong-reflect.toml")
            .unwrap()
            .replace(
                "program = \"phong-reflect\"",
                &format!("program = {program:?}"),
            );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.toml");
        let manifest = std::fs::canonicalize(Path::new("scenes").join(manifest)).unwrap();
        std::fs::write(
            &path,
            format!("manifest = {:?}\n{text}", manifest.display().to_string()),
        )
        .unwrap();
        let r = run(gpu, path.to_str().unwrap(), Faults::default());
        if passes {
            assert_eq!(r.verdict, Verdict::Pass, "{program}: {:?}", r.pixels);
        } else {
            assert_eq!(r.verdict, Verdict::Fail, "{program}");
            // The highlights differ: hundreds of lit pixels.
            assert!(r.pixels.mismatched > 200, "{program}: {:?}", r.pixels);
        }
    }
}

#[test]
fn a_mesh_reaching_far_beyond_the_image_is_refused_not_wrapped() {
    let Some(gpu) = gpu() else { return };
    // An extreme non-uniform scale puts the sphere's vertices millions of
    // pixels to the sides, where the set-up's fixed point would overflow.
    let (_dir, scene) = scene_variant(
        "scenes/sphere-phong-directional.toml",
        &[(
            "shininess = 100.0",
            "shininess = 100.0\n\n[model]\nscale = [1e7, 1.0, 1.0]",
        )],
    );
    let o = Options {
        worst: 1,
        images: false,
        faults: Faults::default(),
        program: None,
        oracle: shadercheck::check::Oracle::Reference,
    };
    let err = check::check_scene(gpu, &scene, &o).unwrap_err();
    assert!(
        err[0].message.contains("pixels beyond the image"),
        "{err:#?}"
    );
    assert!(shadercheck::diag::is_bad_input(&err));
}

#[test]
fn a_solid_texture_filtered_linearly_passes() {
    let Some(gpu) = gpu() else { return };
    // A 3x3 texture of one colour: linear filtering of equal texels is
    // that colour, and its bound holds with nothing but rounding in it.
    let dir = tempfile::tempdir().unwrap();
    let mut png = Vec::new();
    {
        let mut e = png::Encoder::new(&mut png, 3, 3);
        e.set_color(png::ColorType::Rgba);
        e.set_depth(png::BitDepth::Eight);
        let mut w = e.write_header().unwrap();
        w.write_image_data(&[200, 100, 50, 255].repeat(9)).unwrap();
    }
    std::fs::write(dir.path().join("solid.png"), png).unwrap();
    let text = std::fs::read_to_string("scenes/sphere-phong-textured-linear.toml")
        .unwrap()
        .replace(
            "checkerboard = { size = [64, 32], squares = 8, colours = [[1.0, 1.0, 1.0, 1.0], [0.25, 0.5, 1.0, 1.0]] }",
            "file = \"solid.png\"",
        );
    let manifest = std::fs::canonicalize("glsl/programs.toml").unwrap();
    let path = dir.path().join("solid.toml");
    std::fs::write(
        &path,
        format!("manifest = {:?}\n{text}", manifest.display().to_string()),
    )
    .unwrap();
    let r = run(gpu, path.to_str().unwrap(), Faults::default());
    assert_eq!(r.verdict, Verdict::Pass, "{:#?}", r.worst);
    assert!(r.pixels.verified > 20_000, "{:?}", r.pixels);
}

/// The library's face checks as the CLI does: the reference alone, or
/// with OpenGL drawing through the `shadercheck` binary's worker.
#[test]
fn the_library_s_checker_judges_with_the_reference_and_with_opengl() {
    if gpu().is_none() {
        return;
    }
    let scene = "examples/snapshot-tests/shaders/lambert.toml";
    let alone = shadercheck::Checker::new(None).unwrap();
    let r = alone.check(scene).unwrap();
    assert_eq!(r.verdict, Verdict::Pass, "{:#?}", r.diagnostics);
    assert_eq!(r.oracles, [check::Oracle::Reference]);
    assert!(r.gl.is_none());
    if !common::require_gl() {
        return;
    }
    let both = alone.with_gl(env!("CARGO_BIN_EXE_shadercheck"));
    let r = both.check(scene).unwrap();
    assert_eq!(r.verdict, Verdict::Pass, "{:#?}", r.diagnostics);
    assert_eq!(r.oracles, [check::Oracle::Reference, check::Oracle::Gl]);
    assert!(r.gl.as_ref().is_some_and(|g| !g.version.is_empty()));
    let err = both
        .check("examples/snapshot-tests/shaders/missing.toml")
        .unwrap_err();
    assert!(err.to_string().contains("missing.toml"), "{err}");
}
