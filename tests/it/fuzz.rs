//! A structured fuzz test: corpus shaders, scenes and case tables mutated
//! (token edits, deleted, duplicated and swapped lines, truncation, huge and
//! non-finite literals, deep nesting, invalid UTF-8) and run through the
//! port, translation, layout, scene loading, packing and case-table loading.
//! Every input must end in a result or in diagnostics that name a file:
//! never a panic, never an abort, never a hang.
//!
//! Bounded for CI (`SHADERCHECK_FUZZ_CASES`, default 240); a long run:
//! `SHADERCHECK_FUZZ_CASES=1000000 cargo test --release --test fuzz`.

use crate::common;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::time::{Duration, Instant};

use shadercheck::corpus::Manifest;
use shadercheck::diag::Diagnostic;
use shadercheck::port::PortOptions;
use shadercheck::program::Program;
use shadercheck::{jobs, Stage};

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const LITERALS: &[&str] = &[
    "1e999999",
    "99999999999999999999",
    "-0.0",
    "nan",
    "inf",
    "-inf",
    "1e-300",
    "4294967295",
    "-1",
    "0",
    "0x7fffffff",
    "\"str\"",
    "[]",
    "{}",
    "true",
];

/// One mutation of a text, chosen by the generator.
fn mutate(text: &[u8], rng: &mut Rng) -> Vec<u8> {
    let s = String::from_utf8_lossy(text).into_owned();
    let mut lines: Vec<String> = s.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let i = rng.below(lines.len());
    match rng.below(9) {
        0 => {
            lines.remove(i);
        }
        1 => {
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        2 => {
            let j = rng.below(lines.len());
            lines.swap(i, j);
        }
        3 => {
            // Replace one token with another token of the file.
            let tokens: Vec<String> = s
                .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '.'))
                .filter(|t| !t.is_empty())
                .map(str::to_string)
                .collect();
            let words: Vec<&str> = lines[i].split(' ').collect();
            if !words.is_empty() && !tokens.is_empty() {
                let k = rng.below(words.len());
                let mut w: Vec<String> = words.iter().map(|w| w.to_string()).collect();
                w[k] = tokens[rng.below(tokens.len())].clone();
                lines[i] = w.join(" ");
            }
        }
        4 => {
            // A number becomes a huge, tiny or non-finite literal.
            let lit = LITERALS[rng.below(LITERALS.len())];
            let line = &lines[i];
            let start = line
                .find(|c: char| c.is_ascii_digit())
                .unwrap_or(line.len());
            let end = line[start..]
                .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                .map_or(line.len(), |e| start + e);
            lines[i] = format!("{}{lit}{}", &line[..start], &line[end..]);
        }
        5 => {
            let n = rng.below(400);
            lines.insert(
                i,
                format!("float deep = {}1.0{};", "(".repeat(n), ")".repeat(n)),
            );
        }
        6 => {
            let cut = rng.below(s.len() + 1);
            return text[..cut.min(text.len())].to_vec();
        }
        7 => {
            let mut bytes = lines.join("\n").into_bytes();
            let at = rng.below(bytes.len() + 1);
            bytes.splice(at..at, [0xff, 0xfe, 0xc3]);
            return bytes;
        }
        _ => {
            let n = rng.below(300);
            lines.insert(i, format!("{}{}", "{".repeat(n), "}".repeat(n)));
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    out.into_bytes()
}

fn cases() -> usize {
    std::env::var("SHADERCHECK_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(240)
}

/// Every diagnostic names a file.
fn named(diags: &[Diagnostic], what: &str) {
    for d in diags {
        assert!(
            !d.location.file.is_empty(),
            "{what}: a diagnostic without a file: {d:#?}"
        );
    }
}

/// Runs `f` and fails the test on a panic or on a case slower than a limit
/// (a hang shows up as the test running out of time).
fn guarded(what: &str, input: &[u8], f: impl FnOnce()) {
    let start = Instant::now();
    let r = catch_unwind(AssertUnwindSafe(f));
    if r.is_err() {
        let path = std::env::temp_dir().join("shadercheck-fuzz-crash");
        let _ = std::fs::write(&path, input);
        panic!("{what}: panicked; the input is in {}", path.display());
    }
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "{what}: took {:?}",
        start.elapsed()
    );
}

#[test]
fn mutated_shaders_scenes_and_case_tables_never_crash() {
    let n = cases();
    let manifest = Manifest::load(Path::new("glsl/programs.toml")).unwrap();
    // The corpus, the legacy corpus (fixed-function state, macros, an
    // include) and the port's fixtures (samplers, struct samplers, ...).
    let shaders: Vec<std::path::PathBuf> = jobs::collect(&[
        "glsl".into(),
        "glsl/legacy".into(),
        "tests/fixtures/port".into(),
    ])
    .unwrap()
    .into_iter()
    .map(|j| j.path)
    .collect();
    let scenes = shadercheck::check::scene_files(&[], Path::new("scenes")).unwrap();
    let tables = [
        "tests/fixtures/probes/phong-fragment.toml",
        "tests/fixtures/probes/phong-vertex.toml",
    ];
    let dir = tempfile::tempdir().unwrap();
    // What the legacy shaders include, beside the mutants.
    std::fs::copy(
        "glsl/legacy/gl21-lighting.glsl",
        dir.path().join("gl21-lighting.glsl"),
    )
    .unwrap();
    let mut rng = Rng(0x5eed_1234_abcd_ef01);
    let mut failures = 0;
    for case in 0..n {
        match case % 3 {
            0 => {
                // A shader, alone and in its program (port, translate, layout).
                let path = &shaders[rng.below(shaders.len())];
                let stage = Stage::from_path(path).unwrap();
                let input = mutate(&std::fs::read(path).unwrap(), &mut rng);
                let file = dir.path().join(path.file_name().unwrap());
                std::fs::write(&file, &input).unwrap();
                guarded("shader", &input, || {
                    let outcome = jobs::translate_job(
                        &jobs::ShaderJob {
                            path: file.clone(),
                            stage,
                            manifest: None,
                            named: true,
                        },
                        PortOptions::default(),
                    );
                    named(&outcome.diagnostics, "translate");
                    failures += usize::from(outcome.status == jobs::Status::Failed);
                    let spec = &manifest.programs[rng.below(manifest.programs.len())];
                    let partner = manifest.path(match stage {
                        Stage::Vertex => &spec.fragment,
                        Stage::Fragment => &spec.vertex,
                    });
                    let (v, f) = match stage {
                        Stage::Vertex => (file.clone(), partner),
                        Stage::Fragment => (partner, file.clone()),
                    };
                    let p = Program::build("fuzz", &v, &f, &spec.varyings, PortOptions::default());
                    let report = jobs::layout_report(std::slice::from_ref(&p), false);
                    named(&report.programs[0].diagnostics, "layout");
                });
            }
            1 => {
                // A scene: loading, then packing and mesh building.
                let path = &scenes[rng.below(scenes.len())];
                let text = std::fs::read_to_string(path).unwrap();
                let abs = std::fs::canonicalize("glsl/programs.toml").unwrap();
                let with_manifest = format!("manifest = {:?}\n{text}", abs.display().to_string());
                let input = mutate(with_manifest.as_bytes(), &mut rng);
                let file = dir.path().join(format!("scene-{case}.toml"));
                std::fs::write(&file, &input).unwrap();
                guarded("scene", &input, || {
                    match shadercheck::render::prepare(&file) {
                        Ok(p) => {
                            assert!(p.draw.width > 0 && p.draw.height > 0);
                        }
                        Err(d) => {
                            named(&d, "scene");
                            failures += 1;
                        }
                    }
                });
            }
            _ => {
                // A case table.
                let path = tables[rng.below(tables.len())];
                let input = mutate(&std::fs::read(path).unwrap(), &mut rng);
                let file = Path::new("tests/fixtures/probes").join(format!(".fuzz-{case}.toml"));
                std::fs::write(&file, &input).unwrap();
                guarded("case table", &input, || {
                    if let Err(d) = shadercheck::cases::CaseTable::load(&file) {
                        named(std::slice::from_ref(&d), "case table");
                        failures += 1;
                    }
                });
                let _ = std::fs::remove_file(&file);
            }
        }
    }
    // The mutations bite: many inputs are refused, not all.
    assert!(
        failures > n / 10 && failures < n,
        "{failures} of {n} inputs failed"
    );
    eprintln!("fuzz: {n} cases, {failures} refused with diagnostics, no crash");
}

/// Of mutated corpus shaders that glslang rejects, none translates: the
/// port and naga must not accept invalid GLSL (a bounded sample; the
/// mutations that keep the text parseable: deleted, duplicated and swapped
/// lines, a token replaced by another of the file).
#[test]
fn of_mutated_shaders_glslang_rejects_none_translates() {
    if !common::require_tool("glslangValidator") {
        return;
    }
    let n: usize = std::env::var("SHADERCHECK_GLSLANG_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(120);
    let shaders: Vec<std::path::PathBuf> = jobs::collect(&["glsl".into()])
        .unwrap()
        .into_iter()
        .map(|j| j.path)
        .filter(|p| !p.ends_with("3.2-blinn-phong-gouraud.vert"))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let (mut rejected, mut accepted_wrongly) = (0, Vec::new());
    for i in 0..n {
        let src = &shaders[rng.below(shaders.len())];
        let text = std::fs::read(src).unwrap();
        let mut m = text.clone();
        // One to three parse-preserving mutations (kinds 0 to 3).
        for _ in 0..1 + rng.below(3) {
            let mut r = Rng(rng.next() | 1);
            let kind = r.below(4);
            m = mutate_kind(&m, &mut r, kind);
        }
        let path = dir.path().join(format!(
            "{i}-{}",
            src.file_name().unwrap().to_string_lossy()
        ));
        std::fs::write(&path, &m).unwrap();
        let glslang = std::process::Command::new("glslangValidator")
            .arg(&path)
            .output()
            .unwrap();
        if glslang.status.success() {
            continue;
        }
        rejected += 1;
        let job = jobs::collect(std::slice::from_ref(&path)).unwrap();
        let out = jobs::translate_job(&job[0], PortOptions::default());
        if out.translation.is_some() {
            accepted_wrongly.push(format!(
                "{}: glslang says {}\n{}",
                path.display(),
                String::from_utf8_lossy(&[glslang.stdout.clone(), glslang.stderr.clone()].concat())
                    .trim(),
                String::from_utf8_lossy(&m)
            ));
        }
    }
    assert!(
        rejected > n / 4,
        "only {rejected} of {n} mutants were invalid"
    );
    assert!(
        accepted_wrongly.is_empty(),
        "{} invalid shaders translated:\n{}",
        accepted_wrongly.len(),
        accepted_wrongly.join("\n----\n")
    );
}

/// `mutate` restricted to one kind (0 delete, 1 duplicate, 2 swap lines,
/// 3 replace a token).
fn mutate_kind(text: &[u8], rng: &mut Rng, kind: usize) -> Vec<u8> {
    // `mutate` draws the line first, then the kind: search for a seed that
    // draws this kind, so the edit is otherwise `mutate`'s own.
    for _ in 0..64 {
        let seed = rng.next() | 1;
        let mut probe = Rng(seed);
        let lines = String::from_utf8_lossy(text).lines().count().max(1);
        probe.below(lines);
        if probe.below(9) == kind {
            return mutate(text, &mut Rng(seed));
        }
    }
    text.to_vec()
}
