//! Checking scenes on a Vulkan device against the CPU reference, and
//! against the original GLSL on OpenGL where asked.

use std::path::{Path, PathBuf};

use crate::check::{self, CheckResult};
use crate::gpu::{AdapterSummary, Gpu, GpuError};

use super::Diagnostics;

/// How many of the worst pixels a result lists: enough to see a pattern
/// in a failure.
const WORST: usize = 8;

/// A Vulkan device opened once, to check scenes on. Each scene's frame is
/// judged by the CPU reference of the lighting model its program
/// declares, and, with [`Checker::with_gl`], also against the original
/// GLSL drawn on OpenGL.
pub struct Checker {
    gpu: Gpu,
    gl_worker: Option<PathBuf>,
}

impl Checker {
    /// Opens the adapter whose name contains `adapter` (`None`: the one
    /// `WGPU_ADAPTER_NAME` names, else the first Vulkan adapter).
    pub fn new(adapter: Option<&str>) -> Result<Checker, GpuError> {
        Gpu::new(adapter).map(|gpu| Checker {
            gpu,
            gl_worker: None,
        })
    }

    /// Draws each scene on OpenGL too. OpenGL runs in a child process, so
    /// that a driver's crash or hang fails one result, not the caller:
    /// `shadercheck` is the path of the `shadercheck` binary, whose hidden
    /// worker command draws. Where this machine has no GL context, a
    /// result says why and the reference judges alone.
    pub fn with_gl(mut self, shadercheck: impl Into<PathBuf>) -> Checker {
        self.gl_worker = Some(shadercheck.into());
        self
    }

    /// The device the frames are drawn on.
    pub fn adapter(&self) -> &AdapterSummary {
        &self.gpu.adapter
    }

    /// Checks one scene file. `Err`: the scene cannot be checked as given
    /// (a bad file, a program its manifest lacks); a shader or frame that
    /// fails is an `Ok` result whose verdict says so.
    pub fn check(&self, scene: impl AsRef<Path>) -> Result<CheckResult, Diagnostics> {
        let options = check::Options {
            worst: WORST,
            ..Default::default()
        };
        let mut checker = match &self.gl_worker {
            Some(exe) => check::Checker::with_gl(&self.gpu, exe.clone(), check::GL_TIME_LIMIT),
            None => check::Checker::new(&self.gpu),
        };
        let mut result = checker.check(scene.as_ref(), &options);
        if let (Ok(r), Some(why)) = (&mut result, checker.gl_unavailable()) {
            let at = crate::diag::Location::file(scene.as_ref().display().to_string());
            let note = format!("OpenGL did not run, so the reference judged alone: {why}");
            r.diagnostics.push(crate::diag::Diagnostic::warning(
                crate::diag::Code::GlUnavailable,
                note,
                at,
            ));
        }
        result.map_err(Diagnostics::new)
    }
}
