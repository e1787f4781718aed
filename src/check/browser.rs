//! The browser's side of a result: the translated WGSL drawn on the
//! browser's WebGPU (Tint and SwiftShader under Chromium) with the bytes
//! wgpu was given, and that frame judged by the CPU oracle built for the
//! browser's device ([`Profile::SWIFTSHADER`]: its rasterizer snaps
//! coarser than lavapipe's).

use std::time::Instant;

use serde::Serialize;

use crate::compare::{self, Against, ErrorStats, FrameDifference, PixelCounts, WorstPixel};
use crate::diag::{Code, Diagnostic, Severity};
use crate::gpu::Image;
use crate::reference::{Profile, Reference};
use crate::render::PreparedScene;

use super::{CheckResult, Options, Oracle};

/// The browser's side of a result, where it drew.
#[derive(Debug, Clone, Default, Serialize)]
pub struct BrowserSide {
    /// The browser and WebGPU adapter that drew.
    pub adapter: String,
    /// The device profile the CPU oracle took for this frame.
    pub profile: String,
    /// The browser's frame against the CPU oracle.
    pub pixels: PixelCounts,
    pub error: ErrorStats,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub worst: Vec<WorstPixel>,
    /// The browser's frame against wgpu's, pixel by pixel: information.
    pub versus_port: FrameDifference,
    /// The draw and readback in the page, milliseconds (building the
    /// pipeline included: the page keeps none).
    pub ms: f64,
}

/// The scene drawn on the browser's WebGPU.
#[cfg(feature = "browser")]
pub(super) fn draw(
    b: &mut crate::browser::Browser,
    p: &PreparedScene,
) -> Result<(Image, f64), crate::browser::Error> {
    let wgsl = [
        p.program.vertex.translation.wgsl.as_str(),
        p.program.fragment.translation.wgsl.as_str(),
    ];
    let t = Instant::now();
    let frame = b.render(&p.draw, wgsl)?;
    Ok((frame, super::scene::ms(t.elapsed())))
}

/// The browser's frame judged by the CPU oracle of the browser's device:
/// the reference of the model, or the program's own stages evaluated.
/// Its side goes into `result`; a mismatch fails it.
pub(super) fn judge(
    p: &PreparedScene,
    o: &Options,
    (frame, ms): (Image, f64),
    port: &Image,
    adapter: &str,
    result: &mut CheckResult,
) {
    let profile = Profile::SWIFTSHADER;
    let reference: Result<Reference, String> = if p.program.spec.model.is_some() {
        super::scene::reference(p, profile).map_err(|d| {
            d.into_iter()
                .map(|d| d.message)
                .collect::<Vec<_>>()
                .join("; ")
        })
    } else {
        super::program::evaluate(p, profile).map(|e| e.reference)
    };
    let reference = match reference {
        Ok(r) => r,
        Err(why) => {
            result.diagnostics.push(Diagnostic::new(
                Severity::Note,
                Code::BrowserUnavailable,
                format!("the browser's frame is not judged: {why}"),
                super::scene::at(&p.path),
            ));
            return;
        }
    };
    let options = compare::Options {
        worst: o.worst,
        images: false,
    };
    let mut c = compare::compare_all(&reference, &[(&frame, Against::Reference)], options);
    let c = c.pop().expect("one comparison a frame");
    if !c.passed() {
        result.diagnostics.push(Diagnostic::error(
            Code::BrowserMismatch,
            format!(
                "the browser's frame ({adapter}) is away from {} at {} of {} compared \
                pixels: Tint or SwiftShader drew the WGSL otherwise than its meaning",
                Oracle::cpu_words(&result.oracles),
                c.pixels.mismatched,
                c.pixels.compared
            ),
            super::scene::at(&p.path),
        ));
    }
    result.oracles.push(Oracle::Browser);
    result.browser_frame = Some(BrowserSide {
        adapter: adapter.to_string(),
        profile: profile.name.to_string(),
        pixels: c.pixels,
        error: c.error,
        worst: c.worst,
        versus_port: compare::difference(port, &frame, p.scene.image.background),
        ms,
    });
    if let Some(a) = result.artifacts.as_mut() {
        a.browser = Some(frame);
    }
}
