//! Check snapshots: a scene drawn on the device and judged by the CPU
//! reference, summarised without what differs between runs and machines.

use std::path::Path;
use std::sync::OnceLock;

use serde::Serialize;

use crate::check::{CheckResult, Oracle, Verdict};
use crate::Checker;

/// A check's result as a snapshot records it. Left out, because they
/// change from run to run or machine to machine: timings, the adapter,
/// the error statistics and worst pixels (each device rounds its own
/// way), and the images.
#[derive(Debug, Clone, Serialize)]
pub struct CheckSnapshot {
    /// The scene's path as given.
    pub scene: String,
    /// The program drawn: the scene's, from its manifest.
    pub program: String,
    /// `pass`, `fail`, `expected` or `unchecked`.
    pub verdict: Verdict,
    /// The oracles that judged the frame, in order.
    pub oracles: Vec<Oracle>,
    /// The effects of the lighting model the scene calls for.
    pub effects: Vec<String>,
    /// The frame's width and height.
    pub size: [u32; 2],
    /// The mesh's triangles.
    pub triangles: usize,
    /// Pixels compared value by value.
    pub compared: u64,
    /// Of those, the pixels outside their bound (or covered on one side only).
    pub mismatched: u64,
    /// `code: message` of each error, at the file and line it names.
    pub errors: Vec<String>,
}

impl CheckSnapshot {
    fn of(r: &CheckResult) -> Self {
        CheckSnapshot {
            scene: r.scene.clone(),
            program: r.program.clone(),
            verdict: r.verdict,
            oracles: r.oracles.clone(),
            effects: r.effects.clone(),
            size: r.size,
            triangles: r.triangles,
            compared: r.pixels.compared,
            mismatched: r.pixels.mismatched,
            errors: r
                .diagnostics
                .iter()
                .filter(|d| d.is_error())
                .map(|d| format!("{}: {}: {}", d.location, d.code, d.message))
                .collect(),
        }
    }
}

/// Checks the scene with the CPU reference and asserts that it passes;
/// its summary, for a snapshot. Panics with the errors and the worst
/// pixels where it does not pass, and where this machine has no Vulkan
/// device (a test that needs one never skips silently).
#[track_caller]
pub fn check(scene: impl AsRef<Path>) -> CheckSnapshot {
    let r = result(scene.as_ref());
    let snap = CheckSnapshot::of(&r);
    if r.verdict != Verdict::Pass {
        let worst: Vec<String> = r
            .worst
            .iter()
            .map(|w| {
                let v = |a: Option<[f64; 4]>| a.map_or("-".into(), |a| format!("{a:.7?}"));
                format!(
                    "({}, {}): device {:.7?}, reference {}, bound {}, error/bound {:.3}",
                    w.x,
                    w.y,
                    w.gpu,
                    v(w.reference),
                    v(w.bound),
                    w.ratio
                )
            })
            .take(5)
            .collect();
        panic!(
            "{} does not pass ({:?}): {} of {} pixels mismatched\n{}\nworst: {}",
            snap.scene,
            r.verdict,
            snap.mismatched,
            snap.compared,
            snap.errors.join("\n"),
            worst.join("\n       ")
        );
    }
    snap
}

/// Checks the scene and returns its summary whatever the verdict (for a
/// test that asserts a failure).
#[track_caller]
pub fn check_summary(scene: impl AsRef<Path>) -> CheckSnapshot {
    CheckSnapshot::of(&result(scene.as_ref()))
}

#[track_caller]
fn result(scene: &Path) -> CheckResult {
    // One device for all the tests of a binary: opening one takes longer
    // than checking a scene.
    static CHECKER: OnceLock<Result<Checker, String>> = OnceLock::new();
    let checker = match CHECKER.get_or_init(|| Checker::new(None).map_err(|e| e.to_string())) {
        Ok(c) => c,
        Err(e) => panic!("no Vulkan device to check {} on: {e}", scene.display()),
    };
    match checker.check(scene) {
        Ok(r) => r,
        Err(d) => panic!("{} cannot be checked:\n{d}", scene.display()),
    }
}
