//! The OpenGL side of a stage being swept: the original's text, the
//! generated stages that feed or read it, its tally, or why GL cannot
//! judge it.

use super::judge::Tally;
use super::Options;
use crate::gl::{GlDraw, GlFrame, Worker};
use crate::jobs::ShaderOutcome;
use crate::reflect::ShaderReflection;

pub(super) struct GlSide<'w> {
    worker: &'w mut Worker,
    /// The original stage, as GL compiles it (only `#include` expanded).
    pub original: String,
    /// The generated stages: the fragment probe's vertex stage, or the
    /// vertex probe's fragment stage per output.
    pub generated: Vec<String>,
    /// The sampler uniforms as written.
    pub samplers: Vec<String>,
    pub tally: Tally,
    /// Why a draw failed: GL judges nothing of the stage then.
    pub failed: Option<String>,
}

/// The GL side of a stage: `generate` makes its generated stages from the
/// original's text, or says why it cannot.
pub(super) fn open<'w>(
    worker: Option<&'w mut Worker>,
    o: &ShaderOutcome,
    reflection: &ShaderReflection,
    opts: &Options,
    generate: impl FnOnce(&str) -> Result<Vec<String>, String>,
) -> Result<GlSide<'w>, String> {
    let worker = worker.ok_or("OpenGL is not available")?;
    if let Some(b) = reflection.blocks.iter().find(|b| {
        crate::port::fixed::STATE
            .iter()
            .any(|s| s.block == b.id.name)
    }) {
        return Err(format!(
            "reads OpenGL's fixed-function state (`{}`): the probe does not set it on GL yet",
            b.id.name
        ));
    }
    let composed = crate::gl::compose(&o.job.path, &opts.port.preprocess)
        .map_err(|(f, line, e)| format!("{}:{line}: {e}", f.display()))?;
    let generated = generate(&composed.text)?;
    Ok(GlSide {
        worker,
        original: composed.text,
        generated,
        samplers: reflection
            .textures
            .iter()
            .map(|t| t.ported.name.clone())
            .collect(),
        tally: Tally::default(),
        failed: None,
    })
}

impl GlSide<'_> {
    /// Draws `d`: its frame, or `None` with the reason kept (and every
    /// later draw skipped).
    pub fn draw(&mut self, d: &GlDraw) -> Option<GlFrame> {
        if self.failed.is_some() {
            return None;
        }
        let why = match self.worker.draw(d) {
            Ok(f) if f.linked && f.unset.is_empty() && !f.pixels.is_empty() => return Some(f),
            Ok(f) if !f.linked => format!(
                "OpenGL did not link the original with the generated stage: {}",
                first_line(&[&f.vertex_log, &f.fragment_log, &f.link_log])
            ),
            Ok(f) if !f.unset.is_empty() => format!(
                "OpenGL has uniforms the probe gave no value: {}",
                f.unset.join(", ")
            ),
            Ok(_) => "OpenGL drew nothing".into(),
            Err(e) => e.to_string(),
        };
        self.failed = Some(why);
        None
    }

    /// Marks the stage unjudged by GL for `why`, unless it already is.
    pub fn fail(&mut self, why: &str) {
        self.failed.get_or_insert_with(|| why.to_string());
    }
}

/// What GL says of a stage at the end: its tally, or why it judged none.
pub(super) fn outcome(gl: Result<GlSide, String>) -> (Option<Tally>, Option<String>) {
    match gl {
        Ok(g) if g.failed.is_none() => (Some(g.tally), None),
        Ok(g) => (None, g.failed),
        Err(why) => (None, Some(why)),
    }
}

fn first_line(logs: &[&str]) -> String {
    logs.iter()
        .flat_map(|l| l.lines())
        .find(|l| !l.trim().is_empty())
        .unwrap_or("no log")
        .to_string()
}
