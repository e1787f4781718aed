//! A structured fuzz test: corpus shaders (with preprocessor directives
//! and macros among the mutations), scenes (every number through NaN,
//! infinities and extremes), case tables, texture files (truncated, huge
//! headers, palettes, 16-bit) and the names results are filed under in a
//! report, each mutated and run through the stage that reads it.
//! Every input must end in a result or in diagnostics that name a file:
//! never a panic, an abort, a hang or a blow-up.
//!
//! Each case is regenerated from the seed and its number, and the cases run
//! in child processes (this test binary, `fuzz::child`) under a time and a
//! memory limit, so that an abort or a hang is caught too and the input
//! that caused it is saved. Nothing is written into the source tree.
//!
//! `SHADERCHECK_FUZZ_CASES` (default 240) and `SHADERCHECK_FUZZ_SEED`
//! (default: fixed under `CI=true`, else from the clock; printed either
//! way). A long run, in the optimised build:
//! `SHADERCHECK_FUZZ_CASES=1000000 cargo test --release --test it fuzz:: -- --nocapture`.

use crate::common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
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
    /// The generator of case `i` of a run seeded `seed`.
    fn of_case(seed: u64, i: u64) -> Rng {
        let mut r = Rng((seed ^ i.wrapping_mul(0x9e37_79b9_7f4a_7c15)) | 1);
        r.next();
        r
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
    "1e-45",
    "1e39",
    "3.5e38",
    "-1e308",
    "4294967295",
    "-1",
    "0",
    "0x7fffffff",
    "\"str\"",
    "[]",
    "{}",
    "true",
];

/// Directive lines a mutation inserts: each of the preprocessor's paths,
/// its limits and what lies outside its folders.
const DIRECTIVES: &[&str] = &[
    "#define X X",
    "#define A A A",
    "#define F(a) F(a) F(a)",
    "#define G(a, a) a",
    "#define H(x) x ## x",
    "#undef X",
    "#if 1",
    "#if 0",
    "#ifdef GL_ES",
    "#else",
    "#elif 1",
    "#endif",
    "#if (((((1)))))",
    "#if 1 / 0",
    "#if UNDEFINED",
    "#include \"fuzz-self.glsl\"",
    "#include \"../../../../../etc/passwd\"",
    "#include <nothing.glsl>",
    "#include \"/dev/zero\"",
    "#line 4294967295",
    "#line 2147483647",
    "#line -1",
    "#error stop",
    "#pragma optimize(off)",
    "#extension GL_FOO : require",
    "#extension all : warn",
    "#version 999",
    "#version 0",
    "float f = F(1);",
    "float g = F(F(F(F(F(F(F(F(1))))))));",
    "float h = X;",
    "#",
];

/// One mutation of a text, chosen by the generator.
fn mutate(text: &[u8], rng: &mut Rng) -> Vec<u8> {
    let s = String::from_utf8_lossy(text).into_owned();
    let mut lines: Vec<String> = s.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let i = rng.below(lines.len());
    match rng.below(10) {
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
        8 => {
            // A directive or a macro call, once or many times.
            let d = DIRECTIVES[rng.below(DIRECTIVES.len())];
            let times = [1, 1, 2, 64, 5000][rng.below(5)];
            for _ in 0..times {
                lines.insert(i.max(1).min(lines.len()), d.to_string());
            }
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

/// How many batches run at once: `SHADERCHECK_FUZZ_JOBS`, default 1.
fn jobs() -> u64 {
    std::env::var("SHADERCHECK_FUZZ_JOBS")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|j| *j > 0)
        .unwrap_or(1)
}

fn cases() -> u64 {
    std::env::var("SHADERCHECK_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(240)
}

/// The run's seed: `SHADERCHECK_FUZZ_SEED`, else fixed under `CI=true`
/// (a landing is judged on the same inputs), else from the clock.
fn seed() -> u64 {
    if let Some(s) = std::env::var("SHADERCHECK_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        return s;
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        return 0x5eed_1234_abcd_ef01;
    }
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(1, |d| d.as_nanos() as u64)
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

/// What the cases read: the corpus, the legacy corpus (fixed-function
/// state, macros, an include), the port's fixtures, the scenes and the
/// case tables.
struct Inputs {
    manifest: Manifest,
    shaders: Vec<PathBuf>,
    scenes: Vec<PathBuf>,
    tables: [&'static str; 2],
}

impl Inputs {
    fn load() -> Inputs {
        let shaders = jobs::collect(&[
            "glsl".into(),
            "glsl/legacy".into(),
            "tests/fixtures/port".into(),
        ])
        .unwrap()
        .into_iter()
        .map(|j| j.path)
        .collect();
        Inputs {
            manifest: Manifest::load(Path::new("glsl/programs.toml")).unwrap(),
            shaders,
            // The corpus's scenes and the fixed-function states.
            scenes: shadercheck::check::scene_files(&["scenes/ff".into()], Path::new("scenes"))
                .unwrap()
                .into_iter()
                .chain(shadercheck::check::scene_files(&[], Path::new("scenes")).unwrap())
                .collect(),
            tables: [
                "tests/fixtures/probes/phong-fragment.toml",
                "tests/fixtures/probes/phong-vertex.toml",
            ],
        }
    }
}

/// The kinds of case, in turn.
const KINDS: u64 = 5;

/// One case, by number: its input is generated from `(seed, i)` alone, so
/// that a crash seen in a child process can be generated again by the
/// parent. The input is written into `dir`; `Ok(true)`: refused with
/// diagnostics.
fn run_case(inputs: &Inputs, dir: &Path, seed: u64, i: u64) -> (Vec<u8>, bool) {
    let mut rng = Rng::of_case(seed, i);
    match i % KINDS {
        0 => shader_case(inputs, dir, &mut rng),
        1 => scene_case(inputs, dir, &mut rng, i),
        2 => table_case(inputs, dir, &mut rng, i),
        3 => texture_case(dir, &mut rng, i),
        _ => names_case(&mut rng),
    }
}

/// A shader, alone and in a program (port, translate, layout).
fn shader_case(inputs: &Inputs, dir: &Path, rng: &mut Rng) -> (Vec<u8>, bool) {
    let path = &inputs.shaders[rng.below(inputs.shaders.len())];
    let stage = Stage::from_path(path).unwrap();
    let mut input = std::fs::read(path).unwrap();
    for _ in 0..1 + rng.below(2) {
        input = mutate(&input, rng);
    }
    let file = dir.join(path.file_name().unwrap());
    std::fs::write(&file, &input).unwrap();
    // What a mutant may include: the legacy corpus's file, and itself.
    std::fs::write(dir.join("fuzz-self.glsl"), &input).unwrap();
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
    let spec = &inputs.manifest.programs[rng.below(inputs.manifest.programs.len())];
    let partner = inputs.manifest.path(match stage {
        Stage::Vertex => &spec.fragment,
        Stage::Fragment => &spec.vertex,
    });
    let (v, f) = match stage {
        Stage::Vertex => (file.clone(), partner),
        Stage::Fragment => (partner, file),
    };
    let p = Program::build("fuzz", &v, &f, &spec.varyings, PortOptions::default());
    let report = jobs::layout_report(std::slice::from_ref(&p), false);
    named(&report.programs[0].diagnostics, "layout");
    (input, outcome.status == jobs::Status::Failed)
}

/// A scene: loading, packing, the mesh and its attributes.
fn scene_case(inputs: &Inputs, dir: &Path, rng: &mut Rng, i: u64) -> (Vec<u8>, bool) {
    let path = &inputs.scenes[rng.below(inputs.scenes.len())];
    let text = std::fs::read_to_string(path).unwrap();
    let manifest = std::fs::canonicalize(shadercheck::render::scene_manifest(
        &shadercheck::scene::Scene::load(path).unwrap(),
        path,
    ))
    .unwrap();
    let text = text
        .lines()
        .filter(|l| !l.starts_with("manifest ="))
        .collect::<Vec<_>>()
        .join("\n");
    let with_manifest = format!("manifest = {:?}\n{text}", manifest.display().to_string());
    let mut input = with_manifest.into_bytes();
    for _ in 0..1 + rng.below(2) {
        input = mutate(&input, rng);
    }
    let file = dir.join(format!("scene-{i}.toml"));
    std::fs::write(&file, &input).unwrap();
    let refused = match shadercheck::render::prepare(&file) {
        Ok(p) => {
            assert!(p.draw.width > 0 && p.draw.height > 0);
            for name in shadercheck::scene::attributes::NAMES {
                let _ = shadercheck::scene::attributes::values(&p.mesh, name);
            }
            false
        }
        Err(d) => {
            named(&d, "scene");
            true
        }
    };
    (input, refused)
}

/// A case table.
fn table_case(inputs: &Inputs, dir: &Path, rng: &mut Rng, i: u64) -> (Vec<u8>, bool) {
    let path = inputs.tables[rng.below(inputs.tables.len())];
    let input = mutate(&std::fs::read(path).unwrap(), rng);
    let file = dir.join(format!("table-{i}.toml"));
    std::fs::write(&file, &input).unwrap();
    let refused = match shadercheck::cases::CaseTable::load(&file) {
        Ok(_) => false,
        Err(d) => {
            named(std::slice::from_ref(&d), "case table");
            true
        }
    };
    (input, refused)
}

/// A texture file of a scene: an RGBA, 16-bit, grey or palette PNG,
/// truncated, its bytes flipped, or its header claiming a huge size.
fn texture_case(dir: &Path, rng: &mut Rng, i: u64) -> (Vec<u8>, bool) {
    let mut bytes = png_of_kind(
        rng.below(4),
        1 + rng.below(40) as u32,
        1 + rng.below(40) as u32,
    );
    match rng.below(4) {
        0 => bytes.truncate(rng.below(bytes.len() + 1)),
        1 => {
            for _ in 0..1 + rng.below(8) {
                let k = rng.below(bytes.len());
                bytes[k] ^= 1 << rng.below(8);
            }
        }
        2 => {
            // IHDR's width and height (bytes 16..24), CRC left as it was.
            let huge = [u32::MAX, 1 << 30, 23000, 0][rng.below(4)].to_be_bytes();
            let at = 16 + 4 * rng.below(2);
            bytes[at..at + 4].copy_from_slice(&huge);
        }
        _ => {}
    }
    let png = dir.join(format!("texture-{i}.png"));
    std::fs::write(&png, &bytes).unwrap();
    let scene = dir.join(format!("texture-{i}.toml"));
    let base = std::fs::read_to_string("scenes/sphere-phong-textured.toml").unwrap();
    let manifest = std::fs::canonicalize("glsl/programs.toml").unwrap();
    let text = base.replace(
        "checkerboard = { size = [64, 32], squares = 8, colours = [[1.0, 1.0, 1.0, 1.0], [0.25, 0.5, 1.0, 1.0]] }",
        &format!("file = {:?}", png.file_name().unwrap().to_string_lossy()),
    );
    std::fs::write(
        &scene,
        format!("manifest = {:?}\n{text}", manifest.display().to_string()),
    )
    .unwrap();
    let refused = match shadercheck::render::prepare(&scene) {
        Ok(p) => {
            let t = &p.draw.textures[0].image;
            assert_eq!(
                t.texels.len() as u64,
                4 * u64::from(t.width) * u64::from(t.height)
            );
            false
        }
        Err(d) => {
            named(&d, "texture");
            true
        }
    };
    (bytes, refused)
}

/// A PNG of a kind: 0 RGBA8, 1 RGB16, 2 grey, 3 palette.
fn png_of_kind(kind: usize, w: u32, h: u32) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut e = png::Encoder::new(&mut out, w, h);
        let (colour, depth, per) = match kind {
            0 => (png::ColorType::Rgba, png::BitDepth::Eight, 4),
            1 => (png::ColorType::Rgb, png::BitDepth::Sixteen, 6),
            2 => (png::ColorType::Grayscale, png::BitDepth::Eight, 1),
            _ => (png::ColorType::Indexed, png::BitDepth::Eight, 1),
        };
        e.set_color(colour);
        e.set_depth(depth);
        if kind == 3 {
            e.set_palette(
                (0..=255u8)
                    .flat_map(|c| [c, 255 - c, c / 2])
                    .collect::<Vec<u8>>(),
            );
        }
        let mut wr = e.write_header().unwrap();
        let data: Vec<u8> = (0..w * h * per).map(|k| (k * 37 % 251) as u8).collect();
        wr.write_image_data(&data).unwrap();
    }
    out
}

/// The names results are filed under in a report: any scene file names,
/// hostile ones included, give ids that are plain, unique file names, and
/// the page refers to nothing outside its folder.
fn names_case(rng: &mut Rng) -> (Vec<u8>, bool) {
    const PIECES: &[&str] = &[
        "..", ".", "/", "a", "data:,x", "%2e", "#", "?", "\"", "'", "<b>", "&amp;", " ", "\\",
        "\u{0}", "\u{7f}", "é", "名", "\u{202e}", "same", "x.toml", ".toml",
    ];
    let names: Vec<PathBuf> = (0..1 + rng.below(6))
        .map(|_| {
            let n: String = (0..rng.below(8))
                .map(|_| PIECES[rng.below(PIECES.len())])
                .collect();
            PathBuf::from(format!("scenes/{n}.toml"))
        })
        .collect();
    let ids = shadercheck::check::result_ids(&names);
    let mut seen = std::collections::BTreeSet::new();
    for id in &ids {
        let plain = Path::new(id)
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
        assert!(
            plain && !id.is_empty() && !id.contains(['/', ':', '%', '#', '?', '"', '<']),
            "{id:?}"
        );
        assert!(seen.insert(id.clone()), "{id:?} twice: {names:?}");
    }
    let input = format!("{names:?}").into_bytes();
    (input, false)
}

/// Runs cases `from..to` of a run in a child process (this binary's
/// `fuzz::child`), under a memory limit and a time limit. `Err`: the case
/// it was on when it crashed, aborted, ran out of memory or hung, and why.
fn run_batch(seed: u64, from: u64, to: u64, dir: &Path) -> Result<u64, (u64, String)> {
    let progress = dir.join("progress");
    let _ = std::fs::remove_file(&progress);
    let exe = std::env::current_exe().unwrap();
    // 4 GiB of address space: far above what any case should take, below
    // what would take the machine down.
    let mut child = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 4194304 && exec \"$0\" \"$@\"")
        .arg(&exe)
        .args([
            "--ignored",
            "--exact",
            "fuzz::child",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(
            "SHADERCHECK_FUZZ_CHILD",
            format!("{seed} {from} {to} {}", dir.display()),
        )
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let limit = Duration::from_secs(60 + 5 * (to - from));
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let at = std::fs::read_to_string(&progress)
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(from);
    let mut out = String::new();
    let mut err = String::new();
    use std::io::Read;
    let _ = child.stdout.take().map(|mut o| o.read_to_string(&mut out));
    let _ = child.stderr.take().map(|mut e| e.read_to_string(&mut err));
    match status {
        None => Err((at, format!("took more than {limit:?} (a hang)"))),
        Some(s) if s.success() => out
            .lines()
            .find_map(|l| l.split("refused ").nth(1))
            .and_then(|n| n.trim().parse().ok())
            .ok_or((at, format!("the child printed no count:\n{out}\n{err}"))),
        Some(s) => {
            let tail: String = err
                .lines()
                .rev()
                .take(12)
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect::<Vec<_>>()
                .join("\n");
            Err((at, format!("the child ended with {s}:\n{tail}")))
        }
    }
}

/// The child side of [`run_batch`]: runs the cases it is given in
/// `SHADERCHECK_FUZZ_CHILD`, writing the number of each before it starts,
/// and prints how many were refused. Without that variable (a plain test
/// run, where it is `#[ignore]`d anyway) it has nothing to run.
#[test]
#[ignore = "run by `mutated_inputs_never_crash_hang_or_blow_up` in a child process"]
fn child() {
    let Ok(job) = std::env::var("SHADERCHECK_FUZZ_CHILD") else {
        return;
    };
    let parts: Vec<&str> = job.splitn(4, ' ').collect();
    let (seed, from, to): (u64, u64, u64) = (
        parts[0].parse().unwrap(),
        parts[1].parse().unwrap(),
        parts[2].parse().unwrap(),
    );
    let dir = Path::new(parts[3]);
    let inputs = Inputs::load();
    let mut refused = 0;
    for i in from..to {
        std::fs::write(dir.join("progress"), i.to_string()).unwrap();
        let work = dir.join(format!("case-{i}"));
        std::fs::create_dir_all(&work).unwrap();
        std::fs::copy(
            "glsl/legacy/gl21-lighting.glsl",
            work.join("gl21-lighting.glsl"),
        )
        .unwrap();
        let (_, r) = run_case(&inputs, &work, seed, i);
        refused += u64::from(r);
        let _ = std::fs::remove_dir_all(&work);
    }
    let mut out = std::io::stdout();
    let _ = writeln!(out, "refused {refused}");
}

#[test]
fn mutated_inputs_never_crash_hang_or_blow_up() {
    let (n, seed, jobs) = (cases(), seed(), jobs());
    eprintln!(
        "fuzz: {n} cases, seed {seed} (SHADERCHECK_FUZZ_SEED={seed} repeats them), {jobs} at a time"
    );
    let start = Instant::now();
    let batch = 120;
    let next = std::sync::atomic::AtomicU64::new(0);
    let refused = std::sync::atomic::AtomicU64::new(0);
    // Each worker takes the next batch; a case's input depends only on the
    // seed and its number, so the cases run are those of a serial run.
    let failure = std::thread::scope(|s| {
        let workers: Vec<_> = (0..jobs)
            .map(|_| {
                s.spawn(|| -> Option<(u64, String)> {
                    let dir = tempfile::tempdir().unwrap();
                    loop {
                        let from = next.fetch_add(batch, std::sync::atomic::Ordering::SeqCst);
                        if from >= n {
                            return None;
                        }
                        if from > 0 && from.is_multiple_of(12_000) {
                            eprintln!("fuzz: case {from} of {n}, {:.0?}", start.elapsed());
                        }
                        match run_batch(seed, from, (from + batch).min(n), dir.path()) {
                            Ok(r) => {
                                refused.fetch_add(r, std::sync::atomic::Ordering::SeqCst);
                            }
                            Err(e) => {
                                next.store(n, std::sync::atomic::Ordering::SeqCst);
                                return Some(e);
                            }
                        }
                    }
                })
            })
            .collect();
        let ends: Vec<_> = workers.into_iter().map(|w| w.join().unwrap()).collect();
        ends.into_iter().flatten().min_by_key(|(at, _)| *at)
    });
    if let Some((at, why)) = failure {
        // The case run again alone, in a child under the same limits (in
        // this process a hang would hang the test, a crash lose the
        // report): it leaves its input files where it failed.
        let work = std::env::temp_dir().join(format!("shadercheck-fuzz-{seed}-{at}"));
        std::fs::create_dir_all(&work).unwrap();
        let again = run_batch(seed, at, at + 1, &work);
        let saved = work.join(format!("case-{at}"));
        let kept = if saved.exists() {
            format!("its input files: {}", saved.display())
        } else {
            format!("run alone it did not fail again ({again:?}): no input kept")
        };
        panic!(
            "case {at} (kind {}) of seed {seed}: {why}\n{kept}",
            at % KINDS
        );
    }
    let refused = refused.into_inner();
    // The mutations bite: many inputs are refused, not all.
    assert!(
        refused > n / 10 && refused < n,
        "{refused} of {n} inputs refused"
    );
    eprintln!(
        "fuzz: {n} cases, {refused} refused with diagnostics, no crash, hang or blow-up ({:.0?})",
        start.elapsed()
    );
}

/// Of mutated corpus shaders that glslang rejects, none translates: the
/// port and naga must not accept invalid GLSL. A sample of one to three
/// mutations each (deleted, duplicated and swapped lines, a token replaced
/// by another of the file), 120 by default: `SHADERCHECK_GLSLANG_CASES`
/// for a long run. The one-line mutants are all run by the test below.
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
        .collect();
    // Only shaders glslang accepts as written (not those it cannot read:
    // `#include` without its extension).
    let refused = glslang_rejects(
        Path::new("."),
        &shaders
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>(),
    );
    let shaders: Vec<PathBuf> = shaders
        .into_iter()
        .filter(|p| !refused.contains(&p.display().to_string()))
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
            .arg("-d")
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

/// Every mutant of a shader by one line: each line that is not blank or
/// only a comment deleted, duplicated, or swapped with the next such line;
/// the same text twice is one mutant. Named `<tag><line>`.
fn line_mutants(text: &str) -> Vec<(String, String)> {
    let lines: Vec<&str> = text.split('\n').collect();
    let trivial = |l: &str| {
        let t = l.trim();
        t.is_empty() || t.starts_with("//")
    };
    let mut out: Vec<(String, String)> = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for (i, l) in lines.iter().enumerate() {
        if trivial(l) {
            continue;
        }
        let mut edits: Vec<(&str, Vec<&str>)> = vec![
            ("del", [&lines[..i], &lines[i + 1..]].concat()),
            ("dup", [&lines[..=i], &lines[i..]].concat()),
        ];
        if lines.get(i + 1).is_some_and(|n| !trivial(n)) {
            edits.push((
                "swap",
                [&lines[..i], &[lines[i + 1], lines[i]], &lines[i + 2..]].concat(),
            ));
        }
        for (tag, m) in edits {
            let t = m.join("\n");
            if seen.insert(t.clone()) {
                out.push((format!("{tag}{}", i + 1), t));
            }
        }
    }
    out
}

/// Of these files in `dir`, the ones glslang (desktop GLSL by default:
/// `-d`, GLSL 1.10 where there is no `#version`, as the specification says)
/// rejects. A hundred files a run: glslang compiles each on its own and
/// prints its name before its errors.
fn glslang_rejects(dir: &Path, names: &[String]) -> std::collections::BTreeSet<String> {
    let mut bad = std::collections::BTreeSet::new();
    for batch in names.chunks(100) {
        let o = Command::new("glslangValidator")
            .arg("-d")
            .args(batch)
            .current_dir(dir)
            .output()
            .unwrap();
        let mut current: Option<&String> = None;
        for line in String::from_utf8_lossy(&o.stdout).lines() {
            if let Some(n) = batch.iter().find(|n| line.trim() == n.as_str()) {
                current = Some(n);
            } else if line.contains("ERROR") {
                bad.insert(current.expect("an error after a file's name").clone());
            }
        }
        assert!(
            o.status.success() || batch.iter().any(|n| bad.contains(n)),
            "glslang failed with no file's error: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    bad
}

/// The whole set of one-line mutants of the corpus (`line_mutants` of each
/// shader glslang accepts as written) that glslang rejects: none
/// translates. The set is enumerated, not sampled, so a regression in any
/// of the port's checks is caught on every run.
#[test]
fn of_every_one_line_mutant_of_the_corpus_glslang_rejects_none_translates() {
    if !common::require_tool("glslangValidator") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // The corpus and its legacy, stable and variant folders.
    let mut folders = vec![PathBuf::from("glsl")];
    for e in std::fs::read_dir("glsl").unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            folders.push(p);
        }
    }
    folders.sort();
    let originals: Vec<PathBuf> = jobs::collect(&folders)
        .unwrap()
        .into_iter()
        .map(|j| j.path)
        .collect();
    let names: Vec<String> = originals.iter().map(|p| p.display().to_string()).collect();
    let root = std::env::current_dir().unwrap();
    let refused = glslang_rejects(&root, &names);
    let mut mutants: Vec<String> = Vec::new();
    for p in originals
        .iter()
        .filter(|p| !refused.contains(&p.display().to_string()))
    {
        let stem = p.strip_prefix("glsl").unwrap_or(p).display().to_string();
        let (stem, ext) = stem.rsplit_once('.').unwrap();
        let stem = stem.trim_start_matches('/').replace('/', "_");
        for (tag, text) in line_mutants(&std::fs::read_to_string(p).unwrap()) {
            let name = format!("{stem}-{tag}.{ext}");
            std::fs::write(dir.path().join(&name), text).unwrap();
            mutants.push(name);
        }
    }
    let rejected: Vec<String> = glslang_rejects(dir.path(), &mutants).into_iter().collect();
    assert!(
        rejected.len() > mutants.len() / 2 && rejected.len() < mutants.len(),
        "{} of {} mutants rejected",
        rejected.len(),
        mutants.len()
    );
    let translated: Vec<String> = std::thread::scope(|s| {
        let half = rejected.len().div_ceil(2);
        let workers: Vec<_> = rejected
            .chunks(half)
            .map(|names| {
                let dir = dir.path();
                s.spawn(move || {
                    names
                        .iter()
                        .filter(|n| {
                            let job = jobs::collect(&[dir.join(n)]).unwrap();
                            jobs::translate_job(&job[0], PortOptions::default())
                                .translation
                                .is_some()
                        })
                        .cloned()
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap())
            .collect()
    });
    eprintln!(
        "{} one-line mutants of {} shaders, {} rejected by glslang, {} of those translated",
        mutants.len(),
        originals.len() - refused.len(),
        rejected.len(),
        translated.len()
    );
    assert!(
        translated.is_empty(),
        "{} of {} shaders glslang rejects translated: {translated:?} (in {})",
        translated.len(),
        rejected.len(),
        dir.keep().display()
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
