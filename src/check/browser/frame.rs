//! The browser's frame drawn, and judged by the CPU oracle of the
//! browser's device.

use crate::compare::{self, Against};
use crate::diag::{Code, Diagnostic, Severity};
use crate::gpu::Image;
use crate::reference::{Profile, Reference};
use crate::render::PreparedScene;

use super::super::{CheckResult, Options, Oracle};
use super::BrowserSide;

/// The scene drawn on the browser's WebGPU.
pub(in crate::check) fn draw(
    b: &mut crate::browser::Browser,
    p: &PreparedScene,
) -> Result<(Image, f64), crate::browser::Error> {
    let wgsl = [
        p.program.vertex.translation.wgsl.as_str(),
        p.program.fragment.translation.wgsl.as_str(),
    ];
    let t = std::time::Instant::now();
    let frame = b.render(&p.draw, wgsl)?;
    Ok((frame, super::super::scene::ms(t.elapsed())))
}

/// The browser's frame judged by the CPU oracle of the browser's device:
/// the reference of the model, or the program's own stages evaluated.
/// Its side goes into `result`; a mismatch fails it.
pub(in crate::check) fn judge(
    p: &PreparedScene,
    o: &Options,
    (frame, ms): (Image, f64),
    port: &Image,
    adapter: &str,
    result: &mut CheckResult,
) {
    let profile = Profile::SWIFTSHADER;
    let reference: Result<Reference, String> = if p.program.spec.model.is_some() {
        super::super::scene::reference(p, profile).map_err(|d| {
            d.into_iter()
                .map(|d| d.message)
                .collect::<Vec<_>>()
                .join("; ")
        })
    } else {
        super::super::program::evaluate(p, profile).map(|e| e.reference)
    };
    let reference = match reference {
        Ok(r) => r,
        Err(why) => {
            result.diagnostics.push(Diagnostic::new(
                Severity::Note,
                Code::BrowserUnavailable,
                format!("the browser's frame is not judged: {why}"),
                super::super::scene::at(&p.path),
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
        result.diagnostics.push(
            Diagnostic::error(
                Code::BrowserMismatch,
                format!(
                    "the browser's frame is off {} at {} of {} pixels",
                    Oracle::cpu_words(&result.oracles),
                    c.pixels.mismatched,
                    c.pixels.compared
                ),
                super::super::scene::at(&p.path),
            )
            .with_note("the WGSL as Tint compiles it and SwiftShader draws it (browser.png)"),
        );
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
