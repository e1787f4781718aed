//! The OpenGL side of a result: the scene's original shaders drawn by the
//! GL worker, and what the driver said of them, as diagnostics at the
//! user's lines.

use serde::Serialize;

use crate::compare::{ErrorStats, FrameDifference, PixelCounts, WorstPixel};
use crate::diag::{Code, Diagnostic, Location};
use crate::gl::{GlError, GlProfile, Worker};
use crate::gpu::Image;
use crate::render::PreparedScene;

/// OpenGL's side of a result.
#[derive(Debug, Clone, Default, Serialize)]
pub struct GlSide {
    /// `GL_VERSION` and `GL_RENDERER` of the context that drew.
    pub version: String,
    pub renderer: String,
    pub profile: Option<GlProfile>,
    /// Whether GL compiled, linked and drew the original program.
    pub drew: bool,
    /// The channels the original's colour output writes (`out vec3`: 3).
    /// GL leaves the others undefined, so they are not GL's to judge: the
    /// GL frame takes them from the port's, and the reference alone judges
    /// them.
    pub written: u32,
    /// GL's frame against the reference, where the reference judged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pixels: Option<PixelCounts>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<ErrorStats>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub worst: Vec<WorstPixel>,
    /// GL's frame against the port's, pixel by pixel: information (the
    /// verdict is the reference's bound, or the bounds of both frames' choices
    /// where OpenGL is the only oracle).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub versus_port: Option<FrameDifference>,
    /// The driver's compile and link logs as it wrote them (each message
    /// is also a diagnostic at the user's line).
    pub logs: GlLogs,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct GlLogs {
    pub vertex: String,
    pub fragment: String,
    pub link: String,
}

/// What drawing a scene on GL gave.
pub(super) enum Drawn {
    /// GL drew (or refused the program: then no frame, and the log's
    /// errors are among the diagnostics).
    Frame {
        side: Box<GlSide>,
        frame: Option<Image>,
        ms: f64,
        diagnostics: Vec<Diagnostic>,
    },
    /// The oracle cannot run for this scene here (no context of the
    /// profile it needs).
    Unavailable(String),
    /// The scene could not be put to GL, or the worker failed on it.
    Failed(Vec<Diagnostic>),
}

/// Draws `p`'s original shaders on GL, preprocessed with the options the
/// port had (`#include` and `-D` only).
pub(super) fn draw(
    worker: &mut Worker,
    p: &PreparedScene,
    opts: &crate::preprocess::Options,
) -> Drawn {
    let crate::render::gl::GlRequest {
        draw: request,
        composed,
        notes,
    } = match crate::render::gl::gl_draw(p, opts) {
        Ok(x) => x,
        Err(d) => return Drawn::Failed(d),
    };
    let shaders = format!(
        "`{}` and `{}`",
        p.program.vertex.ported.source.path.display(),
        p.program.fragment.ported.source.path.display()
    );
    let frame = match worker.draw(&request) {
        Ok(f) => f,
        Err(e) if e.unavailable() => return Drawn::Unavailable(e.to_string()),
        Err(e) => {
            let code = match e {
                GlError::Crashed(_) => Code::GlCrash,
                _ => Code::GlUnavailable,
            };
            return Drawn::Failed(vec![Diagnostic::error(
                code,
                format!("OpenGL could not draw {shaders}: {e}"),
                Location::file(p.path.display().to_string()),
            )]);
        }
    };
    let mut diagnostics = notes;
    diagnostics.extend(crate::render::gl::frame_diagnostics(&frame, &composed));
    let drew = frame.linked && !frame.pixels.is_empty();
    let image = drew.then(|| Image {
        depth: None,
        width: frame.width,
        height: frame.height,
        pixels: frame.pixels.clone(),
        gpu_ms: None,
    });
    Drawn::Frame {
        side: Box::new(GlSide {
            version: frame.version.clone(),
            renderer: frame.renderer.clone(),
            profile: request.profile,
            drew,
            written: frame.written,
            logs: GlLogs {
                vertex: frame.vertex_log.clone(),
                fragment: frame.fragment_log.clone(),
                link: frame.link_log.clone(),
            },
            ..GlSide::default()
        }),
        frame: image,
        ms: frame.draw_ms,
        diagnostics,
    }
}

/// The GL frame's channels that the original does not write, from the
/// port's frame (see [`GlSide::written`]).
pub(super) fn fill_unwritten(gl: &mut Image, port: &Image, written: u32) {
    for (g, p) in gl.pixels.iter_mut().zip(&port.pixels) {
        let from = (written as usize).min(4);
        g[from..].copy_from_slice(&p[from..]);
    }
}
