//! Samples in non-uniform control flow ([`crate::port::uniformity`]) made
//! explicit-level samples of level 0, which WGSL allows anywhere; a
//! derivative there is said, not rewritten.

use super::*;

/// The explicit-level form of an implicit-level sampling function, and
/// whether its offset (the third argument) follows the level.
fn explicit(core: &str) -> Option<(&'static str, bool)> {
    Some(match core {
        "texture" => ("textureLod", false),
        "textureProj" => ("textureProjLod", false),
        "textureOffset" => ("textureLodOffset", true),
        "textureProjOffset" => ("textureProjLodOffset", true),
        _ => return None,
    })
}

/// Combined sampler types GLSL gives no `textureLod` overload.
const NO_LOD: &[&str] = &[
    "samplerCubeShadow",
    "sampler2DArrayShadow",
    "samplerCubeArrayShadow",
    "sampler2DMS",
    "sampler2DMSArray",
    "samplerBuffer",
];

impl Porter<'_> {
    /// The name a legacy texture function's call is ported to: its core
    /// function, or that function's explicit-level form where the call is
    /// a sample in non-uniform control flow that the port rewrites.
    pub(super) fn core_name(&self, core: &'static str, call: &Range<usize>) -> &'static str {
        let rewrite = self.opts.explicit_nonuniform_samples && self.s.nonuniform.sample_at(call);
        match explicit(core) {
            Some((lod, _)) if rewrite => lod,
            _ => core,
        }
    }

    /// Each implicit-level sample in non-uniform control flow becomes the
    /// same sample at level 0 (`texture(s, p)` to `textureLod(s, p, 0.0)`;
    /// a bias goes: it moves an implicit level only), with a warning:
    /// GLSL leaves such a sample's level undefined, so level 0 is one of
    /// the results the original may give, and what a texture of one
    /// level gives anyway. Each derivative there is a warning.
    pub(super) fn nonuniform_samples(&mut self) {
        let s = self.s;
        for u in &s.uses {
            let Use::Call {
                name,
                name_range,
                range,
                args,
            } = u
            else {
                continue;
            };
            if s.globals.contains(name.as_str()) {
                continue; // the shader's own function of that name
            }
            if s.nonuniform.derivatives.contains(&(range.start, range.end)) {
                self.nonuniform_derivative(name, range);
                continue;
            }
            if !(s.nonuniform.sample_at(range) && self.opts.explicit_nonuniform_samples) {
                continue;
            }
            let lower = name.to_lowercase();
            let legacy = LEGACY_TEXTURE_FUNCTIONS
                .iter()
                .find(|(l, _, _)| *l == lower);
            let core = legacy.map_or(name.as_str(), |(_, core, _)| core);
            let no_lod =
                sampler_type(&self.src.text, s, args.first()).filter(|t| NO_LOD.contains(t));
            match (explicit(core), no_lod) {
                (Some((lod, offset)), None) if args.len() >= 2 => {
                    if legacy.is_none() {
                        self.ed.replace(name_range.clone(), lod);
                    }
                    self.level_zero(args, offset);
                    self.nonuniform_warning(name, lod, range);
                }
                _ => self.unported_sample(name, no_lod, range),
            }
        }
    }

    /// `, 0.0` after the coordinate, in the place of a bias.
    fn level_zero(&mut self, args: &[Range<usize>], offset: bool) {
        let bias = if offset { 3 } else { 2 };
        if let Some(b) = args.get(bias) {
            let from = args[bias - 1].end;
            self.ed.replace(from..b.end, "");
        }
        let at = args[1].end;
        self.ed.insert(at, ", 0.0", at);
    }

    fn nonuniform_warning(&mut self, name: &str, lod: &str, range: &Range<usize>) {
        let d = Diagnostic::warning(
            crate::diag::Code::PortNonUniform,
            format!(
                "`{name}` samples in non-uniform control flow, where GLSL leaves its \
                implicit level undefined and WGSL refuses it"
            ),
            self.loc(range.clone()),
        )
        .with_note(format!(
            "ported as `{lod}(..., 0.0)`: the original's result wherever the texture has \
            one level, or its filters ignore the level"
        ));
        self.warnings.push(d);
        self.log(
            range.start,
            format!("`{name}` -> `{lod}(..., 0.0)` (a sample in non-uniform control flow)"),
        );
    }

    fn unported_sample(&mut self, name: &str, no_lod: Option<&str>, range: &Range<usize>) {
        let why = match no_lod {
            Some(t) => format!("GLSL has no explicit-level sample of a `{t}`"),
            None => "the port has no explicit-level form of it".to_string(),
        };
        let d = Diagnostic::warning(
            crate::diag::Code::PortNonUniform,
            format!(
                "`{name}` samples in non-uniform control flow, where GLSL leaves its \
                implicit level undefined and WGSL refuses it; {why}"
            ),
            self.loc(range.clone()),
        )
        .with_note("move the sample out of the branch, or sample an explicit level");
        self.warnings.push(d);
    }

    fn nonuniform_derivative(&mut self, name: &str, range: &Range<usize>) {
        let d = Diagnostic::warning(
            crate::diag::Code::PortNonUniform,
            format!(
                "`{name}` in non-uniform control flow: GLSL leaves its value undefined \
                there, and WGSL refuses it"
            ),
            self.loc(range.clone()),
        )
        .with_note("take the derivative before the branch (the port does not move it)");
        self.warnings.push(d);
    }
}

/// The combined sampler type of a sampling call's first argument, where it
/// names a declared sampler.
fn sampler_type<'s>(text: &str, s: &'s Scanned, arg: Option<&Range<usize>>) -> Option<&'s str> {
    let name = text.get(arg?.clone())?.trim();
    let d = s.samplers.iter().find(|d| d.name == name)?;
    Some(d.combined.as_str())
}
