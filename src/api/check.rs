//! Checking scenes on a Vulkan device against the CPU reference.

use std::path::Path;

use crate::check::{self, CheckResult};
use crate::gpu::{AdapterSummary, Gpu, GpuError};

use super::Diagnostics;

/// How many of the worst pixels a result lists: enough to see a pattern
/// in a failure.
const WORST: usize = 8;

/// A Vulkan device opened once, to check scenes on. Each scene's frame is
/// judged by the CPU reference of the lighting model its program
/// declares (the OpenGL oracle runs in the CLI's worker process: `check
/// --oracle gl`).
pub struct Checker {
    gpu: Gpu,
}

impl Checker {
    /// Opens the adapter whose name contains `adapter` (`None`: the one
    /// `WGPU_ADAPTER_NAME` names, else the first Vulkan adapter).
    pub fn new(adapter: Option<&str>) -> Result<Checker, GpuError> {
        Gpu::new(adapter).map(|gpu| Checker { gpu })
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
        check::check_scene(&self.gpu, scene.as_ref(), &options).map_err(Diagnostics::new)
    }
}
