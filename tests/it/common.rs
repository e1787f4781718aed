//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

use shadercheck::jobs::{self, ShaderOutcome};
use shadercheck::port::PortOptions;

/// Asserts an insta snapshot stored under the top-level `snapshots/`.
#[macro_export]
macro_rules! snapshot {
    ($name:expr, $value:expr) => {
        insta::with_settings!({
            snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/snapshots"),
            prepend_module_to_snapshot => false,
            omit_expression => true,
        }, {
            insta::assert_snapshot!($name, $value);
        })
    };
}

/// Like [`snapshot!`] for JSON-serialisable values.
#[macro_export]
macro_rules! snapshot_json {
    ($name:expr, $value:expr) => {
        insta::with_settings!({
            snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/snapshots"),
            prepend_module_to_snapshot => false,
            omit_expression => true,
        }, {
            insta::assert_json_snapshot!($name, $value);
        })
    };
}

/// Tests run from the package root, so relative paths keep snapshots
/// independent of where the repository is checked out.
pub fn translate_dir(dir: &str) -> Vec<ShaderOutcome> {
    let jobs = jobs::collect(&[Path::new(dir).to_path_buf()]).expect("collect");
    jobs::translate_jobs(&jobs, PortOptions::default())
}

/// Whether an external tool is installed. Under `CI=true` a missing tool is a
/// failure, never a silent skip: the README's commands install it.
pub fn require_tool(name: &str) -> bool {
    let found = Command::new(name).arg("--version").output().is_ok();
    if !found {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "`{name}` is required under CI=true; install it (see README)"
        );
        eprintln!("skipping: `{name}` is not installed");
    }
    found
}

/// Whether an OpenGL context can be made here (EGL's surfaceless platform
/// on Mesa). Under `CI=true` its absence is a failure, never a skip.
pub fn require_gl() -> bool {
    static GL: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    let r = GL.get_or_init(|| {
        let mut w = shadercheck::gl::Worker::new(
            env!("CARGO_BIN_EXE_shadercheck").into(),
            std::time::Duration::from_secs(60),
        )
        .map_err(|e| e.to_string())?;
        let probe = shadercheck::gl::GlDraw {
            vertex: "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n".into(),
            fragment: "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n".into(),
            width: 1,
            height: 1,
            ..Default::default()
        };
        w.draw(&probe).map(|_| ()).map_err(|e| e.to_string())
    });
    match r {
        Ok(()) => true,
        Err(e) => {
            assert!(
                std::env::var("CI").as_deref() != Ok("true"),
                "CI=true needs OpenGL (Mesa's EGL: libegl1 libegl-mesa0 libgl1-mesa-dri): {e}"
            );
            eprintln!("skipping GL test: {e}");
            false
        }
    }
}

/// A snapshot-safe file name.
pub fn snap_name(prefix: &str, file: &str) -> String {
    format!("{prefix}__{}", file.replace(['.', '/'], "_"))
}

/// One device for a whole test binary, as for a corpus run. Under `CI=true`
/// a missing adapter fails the test; elsewhere GPU tests skip with a message.
pub fn gpu() -> Option<&'static shadercheck::gpu::Gpu> {
    use shadercheck::gpu::Gpu;
    static GPU: std::sync::OnceLock<Option<Gpu>> = std::sync::OnceLock::new();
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

/// A copy of a scene file with text replaced, in a temporary folder, naming
/// the corpus manifest by its absolute path (so that it loads from there).
pub fn scene_variant(
    base: &str,
    edits: &[(&str, &str)],
) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let mut text = std::fs::read_to_string(base).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{base} has no `{from}`");
        text = text.replace(from, to);
    }
    let manifest = std::fs::canonicalize("glsl/programs.toml").unwrap();
    let name = Path::new(base).file_name().unwrap();
    let path = dir.path().join(name);
    std::fs::write(
        &path,
        format!("manifest = {:?}\n{text}", manifest.display().to_string()),
    )
    .unwrap();
    (dir, path)
}

/// Runs the `render` command on a scene into `png` and `pfm` under `dir`.
pub fn render_to(scene: &str, dir: &Path, png: &str, pfm: &str) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_shadercheck"))
        .args(["render", "--scene", scene, "--out"])
        .arg(dir.join(png))
        .arg("--raw")
        .arg(dir.join(pfm))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Where a fault must show, over every pixel a result judged (passed or
/// mismatched; edges, ambiguous and unstable pixels are not judged):
/// `error(against)` gives per channel the least and the most the faulty
/// frame can differ from the value it was judged against. A pixel whose
/// least error is more than twice its bound in some channel must
/// mismatch; one whose most error is within half its bound in every
/// channel must pass. Returns how many of each there were.
pub fn assert_fault_located(
    r: &shadercheck::check::CheckResult,
    error: impl Fn(&[f64; 4]) -> ([f64; 4], [f64; 4]),
) -> (usize, usize) {
    use shadercheck::compare::{class_code, Class, TABLE_STRIDE};
    let t = pixel_table(r);
    let (pass, mismatch) = (class_code(Class::Pass), class_code(Class::Mismatch));
    let (mut must_fail, mut must_hold) = (0, 0);
    for (k, class) in t.class.iter().enumerate() {
        if *class != pass && *class != mismatch {
            continue;
        }
        let v = &t.values[k * TABLE_STRIDE..(k + 1) * TABLE_STRIDE];
        let four = |o: usize| [0, 1, 2, 3].map(|c| f64::from(v[o + c]));
        let (against, bound) = (four(4), four(8));
        let (least, most) = error(&against);
        let over = |e: [f64; 4]| (0..4).map(|c| e[c] / bound[c]).fold(f64::MIN, f64::max);
        if over(least) > 2.0 {
            must_fail += 1;
            assert_eq!(*class, mismatch, "pixel {k}: {against:?} +- {bound:?}");
        } else if over(most) < 0.5 {
            must_hold += 1;
            assert_eq!(*class, pass, "pixel {k}: {against:?} +- {bound:?}");
        }
    }
    (must_fail, must_hold)
}

/// A result's per-pixel table (a check run with images on).
pub fn pixel_table(r: &shadercheck::check::CheckResult) -> &shadercheck::compare::PixelTable {
    r.artifacts
        .as_ref()
        .and_then(|a| a.comparison.as_ref())
        .and_then(|c| c.table.as_ref())
        .expect("a per-pixel table (images on)")
}

/// A copy of the folder `from` (and its subfolders) at `to`.
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// A checker with OpenGL beside the CPU oracle, where both are here.
pub fn gl_checker() -> Option<shadercheck::check::Checker<'static>> {
    if !require_gl() {
        return None;
    }
    Some(shadercheck::check::Checker::with_gl(
        gpu()?,
        env!("CARGO_BIN_EXE_shadercheck").into(),
        shadercheck::check::GL_TIME_LIMIT,
    ))
}
