//! `stability`: the hard-case catalogue, its classification on the GPU
//! (lavapipe in CI), and the stable variants.

use crate::common;

use std::process::Command;

use shadercheck::corpus::Manifest;
use shadercheck::stability::{self, Class, Row, StabilityReport};
use shadercheck::Stage;

fn report(names: &[&str]) -> Option<StabilityReport> {
    let gpu = common::gpu()?;
    let m = Manifest::load("glsl/programs.toml".as_ref()).unwrap();
    let names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    Some(stability::run(gpu, &m, &names).unwrap())
}

fn row<'a>(r: &'a StabilityReport, program: &str, stage: Stage, case: &str) -> &'a Row {
    r.rows
        .iter()
        .find(|x| x.program == program && x.stage == stage && x.case == case)
        .unwrap_or_else(|| panic!("no row {program} {stage:?} {case}"))
}

#[test]
fn the_catalogue_has_every_row_of_the_precision_notes_the_models_can_meet() {
    let m = Manifest::load("glsl/programs.toml".as_ref()).unwrap();
    let names = |program: &str, stage: Stage| -> Vec<&'static str> {
        let spec = m.program(program).unwrap();
        stability::catalogue(spec.model.as_ref().unwrap(), stage)
            .iter()
            .map(|c| c.name)
            .collect()
    };
    let phong = names("point-light", Stage::Fragment);
    for want in [
        "half-vector-opposite",
        "shininess-0",
        "shininess-1e-3",
        "shininess-1000",
        "shininess-1e6",
        "pow-zero",
        "grazing-n.l",
        "zero-normal",
        "short-normal",
        "light-at-surface",
        "far-light",
    ] {
        assert!(phong.contains(&want), "point-light lacks {want}: {phong:?}");
    }
    let spot = names("spotlight", Stage::Fragment);
    assert!(spot.contains(&"spot-cone-centre") && spot.contains(&"spot-cone-boundary"));
    // Fixed shininess 100 and no n.l gate: those rows cannot occur.
    assert!(!spot.contains(&"pow-zero") && !spot.contains(&"grazing-n.l"));
    let vertex = names("phong-directional", Stage::Vertex);
    assert!(vertex.contains(&"near-singular-model-scale"));
    assert!(vertex.contains(&"non-uniform-model-scale"));
    // A diffuse-only Gouraud model lights in the vertex stage: no specular rows.
    let diffuse = names("directional-diffuse", Stage::Vertex);
    assert!(!diffuse.contains(&"half-vector-opposite"));
    assert!(names("directional-diffuse", Stage::Fragment).is_empty());
}

#[test]
fn the_corpus_hard_cases_are_classified_on_the_device() {
    let Some(r) = report(&["spotlight", "phong-directional", "point-light"]) else {
        return;
    };
    assert!(!r.adapter.name.is_empty());
    // The rows the issue names: the cone centre's acos and l = -e.
    let centre = row(&r, "spotlight", Stage::Fragment, "spot-cone-centre");
    assert_ne!(centre.class, Class::Stable, "{centre:#?}");
    assert!(
        centre.rules.iter().any(|x| x.contains("acos")),
        "{centre:#?}"
    );
    let half = row(
        &r,
        "phong-directional",
        Stage::Fragment,
        "half-vector-opposite",
    );
    assert_ne!(half.class, Class::Stable, "{half:#?}");
    assert!(
        half.rules.iter().any(|x| x.contains("normalize")),
        "{half:#?}"
    );
    // A light 1e20 away: the plain normalize overflows and the light is lost.
    let far = row(&r, "point-light", Stage::Fragment, "far-light");
    assert_eq!(far.class, Class::Unstable, "{far:#?}");
    // The controls are stable, and an extreme shininess is not a hard case
    // for the bound (it grows with s).
    for p in ["spotlight", "phong-directional", "point-light"] {
        for s in [Stage::Vertex, Stage::Fragment] {
            let c = row(&r, p, s, "ordinary");
            assert_eq!(c.class, Class::Stable, "{c:#?}");
        }
    }
    let s = row(&r, "phong-directional", Stage::Fragment, "shininess-1000");
    assert_eq!(s.class, Class::Stable, "{s:#?}");
    // Either side of the n.l > 0 branch is accepted within its bound.
    let g = row(&r, "phong-directional", Stage::Fragment, "grazing-n.l");
    assert_eq!(g.class, Class::Stable, "{g:#?}");
    assert!(!r.ok());
}

#[test]
fn every_stable_variant_is_stable_on_every_hard_case() {
    let m = Manifest::load("glsl/programs.toml".as_ref()).unwrap();
    let variants: Vec<&str> = m
        .programs
        .iter()
        .filter(|p| p.vertex.starts_with("stable/") || p.fragment.starts_with("stable/"))
        .map(|p| p.name.as_str())
        .collect();
    assert_eq!(variants.len(), 9, "{variants:?}");
    let Some(r) = report(&variants) else {
        return;
    };
    let bad: Vec<String> = r
        .rows
        .iter()
        .filter(|x| x.class != Class::Stable)
        .map(|x| format!("{} {:?} {}: {}", x.program, x.stage, x.case, x.reason))
        .collect();
    assert!(bad.is_empty(), "{bad:#?}");
    assert!(r.ok());
    assert!(r.rows.len() > 70);
}

fn cli(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .arg("stability")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_command_exits_by_the_worst_class() {
    if common::gpu().is_none() {
        return;
    }
    let ok = cli(&["glsl/stable"]);
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let text = String::from_utf8_lossy(&ok.stdout);
    assert!(text.starts_with("stability on "), "{text}");
    assert!(
        text.contains("spotlight-stable") && text.contains("0 unstable"),
        "{text}"
    );
    let text = cli(&["spotlight", "spotlight-stable"]).stdout;
    let text = String::from_utf8_lossy(&text);
    // 100 columns; a row that is not stable names the outputs its values are of.
    for line in text.lines() {
        assert!(line.chars().count() <= 100, "{line}");
    }
    assert!(
        text.contains("    DataOut.normal: gpu [NaN, NaN, NaN]"),
        "{text}"
    );
    let bad = cli(&["spotlight", "--format", "json"]);
    assert_eq!(bad.status.code(), Some(1));
    let json: serde_json::Value = serde_json::from_slice(&bad.stdout).unwrap();
    assert!(json["adapter"]["name"].is_string());
    assert!(json["counts"]["unstable"].as_u64().unwrap() > 0);
    let row = json["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["case"] == "spot-cone-centre")
        .unwrap();
    assert!(row["class"] == "undefined" || row["class"] == "unstable");
}

#[test]
fn an_unknown_target_is_a_usage_error() {
    let out = cli(&["no-such-program"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no-such-program") && err.contains("programs:"),
        "{err}"
    );
}

#[test]
fn every_stable_variant_passes_check_on_its_originals_scenes() {
    let Some(gpu) = common::gpu() else { return };
    let m = Manifest::load("glsl/programs.toml".as_ref()).unwrap();
    for v in m.programs.iter().filter(|p| p.name.ends_with("-stable")) {
        let original = std::path::PathBuf::from(v.name.trim_end_matches("-stable"));
        let scenes =
            shadercheck::check::scene_files(std::slice::from_ref(&original), "scenes".as_ref())
                .unwrap();
        assert!(!scenes.is_empty(), "{} has no scene", original.display());
        let o = shadercheck::check::Options {
            worst: 1,
            images: false,
            faults: Default::default(),
            program: Some(v.name.clone()),
            oracle: shadercheck::check::Oracle::Reference,
        };
        for s in scenes {
            let r = shadercheck::check::check_scene(gpu, &s, &o).unwrap();
            assert_eq!(r.program, v.name);
            assert_eq!(
                r.verdict,
                shadercheck::check::Verdict::Pass,
                "{} on {}: {} mismatched",
                v.name,
                s.display(),
                r.pixels.mismatched
            );
        }
    }
}
