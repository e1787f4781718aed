//! Samples in non-uniform control flow ([`crate::port::uniformity`]) made
//! ones WGSL allows there: hoisted out of it, given gradients taken before
//! it, or sampled at level 0; a derivative there is said, not rewritten.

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

/// What goes before a statement that leaves uniform control flow.
enum Before {
    /// A call evaluated there into `var` (of type `ty`), read in its place.
    Call {
        call: Range<usize>,
        ty: &'static str,
        var: String,
    },
    /// The derivatives of a coordinate (`swizzle` of it), taken there.
    Gradient {
        coordinate: Range<usize>,
        ty: &'static str,
        swizzle: &'static str,
        names: [String; 2],
    },
}

/// The explicit-gradient form of an implicit-level sampling function, and
/// whether an offset follows the gradients.
fn gradient_form(core: &str) -> Option<(&'static str, bool)> {
    Some(match core {
        "texture" => ("textureGrad", false),
        "textureOffset" => ("textureGradOffset", true),
        _ => return None,
    })
}

/// The type of a sampler's gradients and the part of the coordinate they
/// are of, for the sampler types WGSL samples with gradients (not 1D, not
/// depth comparisons).
fn gradient_of(sampler: &str) -> Option<(&'static str, &'static str)> {
    Some(match sampler {
        "sampler2D" => ("vec2", ""),
        "sampler2DArray" => ("vec2", ".xy"),
        "sampler3D" | "samplerCube" => ("vec3", ""),
        "samplerCubeArray" => ("vec3", ".xyz"),
        _ => return None,
    })
}

/// How the port ports one sample in non-uniform control flow.
enum Plan {
    /// Evaluated before `anchor` (into a variable of type `ty`), where the
    /// control flow is uniform: its arguments are the same there.
    Hoist {
        anchor: Range<usize>,
        ty: &'static str,
    },
    /// Made the explicit-gradient sample `grad`, with the derivatives
    /// (of type `ty`, of `swizzle` of the coordinate) taken before
    /// `anchor`.
    Gradient {
        anchor: Range<usize>,
        grad: &'static str,
        offset: bool,
        ty: &'static str,
        swizzle: &'static str,
    },
    /// Made the explicit-level sample `lod` of level 0.
    LevelZero { lod: &'static str, offset: bool },
    /// Left as it is, with a warning saying why.
    Unported(Option<&'static str>),
}

impl Porter<'_> {
    /// How a call is ported, where it is a sample in non-uniform control
    /// flow that the port makes explicit.
    fn plan(&self, name: &str, range: &Range<usize>, args: &[Range<usize>]) -> Option<Plan> {
        let s = self.s;
        if !(self.opts.explicit_nonuniform_samples && s.nonuniform.sample_at(range))
            || s.globals.contains(name)
        {
            return None;
        }
        let lower = name.to_lowercase();
        let legacy = LEGACY_TEXTURE_FUNCTIONS
            .iter()
            .find(|(l, _, _)| *l == lower);
        let core = legacy.map_or(name, |(_, core, _)| core);
        let sampler = sampler_type(&self.src.text, s, args.first());
        let shadow_wrapped = legacy.is_some_and(|(_, _, shadow)| *shadow);
        if let (Some(anchor), Some(t), false) = (s.nonuniform.hoist(range), sampler, shadow_wrapped)
        {
            return Some(Plan::Hoist {
                anchor: anchor.clone(),
                ty: result_type(t),
            });
        }
        let gradient = s.nonuniform.gradient(range).zip(gradient_form(core));
        if let (Some((anchor, (grad, offset))), Some((ty, swizzle))) =
            (gradient, sampler.and_then(gradient_of))
        {
            return Some(Plan::Gradient {
                anchor: anchor.clone(),
                grad,
                offset,
                ty,
                swizzle,
            });
        }
        let no_lod = sampler.and_then(|t| NO_LOD.iter().find(|n| **n == t).copied());
        Some(match (explicit(core), no_lod) {
            (Some((lod, offset)), None) if args.len() >= 2 => Plan::LevelZero { lod, offset },
            _ => Plan::Unported(no_lod),
        })
    }

    /// The name a legacy texture function's call is ported to: its core
    /// function, or that function's explicit-level form where the call is
    /// a sample in non-uniform control flow made level 0.
    pub(super) fn core_name(
        &self,
        core: &'static str,
        name: &str,
        range: &Range<usize>,
        args: &[Range<usize>],
    ) -> &'static str {
        match self.plan(name, range, args) {
            Some(Plan::LevelZero { lod, .. }) => lod,
            Some(Plan::Gradient { grad, .. }) => grad,
            _ => core,
        }
    }

    /// Each implicit-level sample in non-uniform control flow is made one
    /// WGSL allows, with a warning (GLSL leaves such a sample's level
    /// undefined): hoisted before the statement that leaves uniform
    /// control flow where its arguments are the same there (the sample the
    /// original takes wherever its level is defined), else the same
    /// sample at level 0 (`texture(s, p)` to `textureLod(s, p, 0.0)`; a
    /// bias goes, it moves an implicit level only), which is what a texture
    /// of one level gives. Each derivative there is a warning.
    pub(super) fn nonuniform_samples(&mut self) {
        let s = self.s;
        let mut before: BTreeMap<(usize, usize), Vec<Before>> = BTreeMap::new();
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
            if s.nonuniform.derivatives.contains(&(range.start, range.end))
                && !s.globals.contains(name.as_str())
            {
                self.nonuniform_derivative(name, range);
                continue;
            }
            let legacy = LEGACY_TEXTURE_FUNCTIONS
                .iter()
                .any(|(l, _, _)| *l == name.to_lowercase());
            match self.plan(name, range, args) {
                None => {}
                Some(Plan::Hoist { anchor, ty }) => {
                    self.said_hoisted(name, range, &anchor);
                    let var = self.fresh("shadercheck_sample");
                    let at = before.entry((anchor.start, anchor.end)).or_default();
                    at.push(Before::Call {
                        call: range.clone(),
                        ty,
                        var,
                    });
                }
                Some(Plan::Gradient {
                    anchor,
                    grad,
                    offset,
                    ty,
                    swizzle,
                }) => {
                    if !legacy {
                        self.ed.replace(name_range.clone(), grad);
                    }
                    let names = [self.fresh("shadercheck_dx"), self.fresh("shadercheck_dy")];
                    self.gradient_arguments(range, args, offset, &names);
                    self.said_gradient(name, range, &anchor, grad);
                    let at = before.entry((anchor.start, anchor.end)).or_default();
                    at.push(Before::Gradient {
                        coordinate: args[1].clone(),
                        ty,
                        swizzle,
                        names,
                    });
                }
                Some(Plan::LevelZero { lod, offset }) => {
                    if !legacy {
                        self.ed.replace(name_range.clone(), lod);
                    }
                    self.level_zero(args, offset);
                    self.said_level_zero(name, range, lod);
                }
                Some(Plan::Unported(no_lod)) => self.unported_sample(name, no_lod, range),
            }
        }
        for ((start, end), items) in before {
            self.ed
                .replace_with(start..end, prefixed(start..end, items));
        }
    }

    /// `dx, dy` after the coordinate (a bias goes). The edits start past
    /// the coordinate's end, so that a copy of it (the derivatives') holds
    /// neither.
    fn gradient_arguments(
        &mut self,
        call: &Range<usize>,
        args: &[Range<usize>],
        offset: bool,
        [dx, dy]: &[String; 2],
    ) {
        let bias = if offset { 3 } else { 2 };
        if let Some(b) = args.get(bias) {
            self.ed.replace(args[bias - 1].end..b.end, "");
        }
        if offset {
            let gap = args[1].end..args[2].start;
            self.ed.replace(gap, format!(", {dx}, {dy}, "));
        } else if args.len() == 2 {
            self.ed
                .replace(call.end - 1..call.end, format!(", {dx}, {dy})"));
        } else {
            let gap = args[1].end..args[2].end;
            self.ed.replace(gap, format!(", {dx}, {dy}"));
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

    fn said_hoisted(&mut self, name: &str, range: &Range<usize>, anchor: &Range<usize>) {
        let line = self.loc(anchor.clone()).line;
        let how = format!(
            "hoisted before line {line}: its arguments are the same there, so it is the \
            sample the original takes wherever its level is defined"
        );
        self.nonuniform_warning(name, &how, range);
        let what = format!("`{name}` hoisted out of non-uniform control flow, before line {line}");
        self.log(range.start, what);
    }

    fn said_gradient(
        &mut self,
        name: &str,
        range: &Range<usize>,
        anchor: &Range<usize>,
        grad: &str,
    ) {
        let line = self.loc(anchor.clone()).line;
        let how = format!(
            "ported as `{grad}` with the coordinate's derivatives taken before line {line}, in \
            uniform control flow"
        );
        self.nonuniform_warning(name, &how, range);
        let what = format!(
            "`{name}` -> `{grad}(..., dFdx(p), dFdy(p))`, the derivatives taken before line {line}"
        );
        self.log(range.start, what);
    }

    fn said_level_zero(&mut self, name: &str, range: &Range<usize>, lod: &str) {
        let how = format!(
            "ported as `{lod}(..., 0.0)`: the original's result wherever the texture has \
            one level, or its filters ignore the level"
        );
        self.nonuniform_warning(name, &how, range);
        let what = format!("`{name}` -> `{lod}(..., 0.0)` (a sample in non-uniform control flow)");
        self.log(range.start, what);
    }

    fn nonuniform_warning(&mut self, name: &str, how: &str, range: &Range<usize>) {
        let d = Diagnostic::warning(
            crate::diag::Code::PortNonUniform,
            format!(
                "`{name}` samples in non-uniform control flow, where GLSL leaves its \
                implicit level undefined and WGSL refuses it"
            ),
            self.loc(range.clone()),
        )
        .with_note(how);
        self.warnings.push(d);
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
/// names a declared sampler (a struct's by its dotted name).
fn sampler_type<'s>(text: &str, s: &'s Scanned, arg: Option<&Range<usize>>) -> Option<&'s str> {
    let name = text.get(arg?.clone())?.trim();
    let d = s.samplers.iter().find(|d| d.name == name)?;
    Some(d.combined.as_str())
}

/// What a sample of a combined sampler type returns.
fn result_type(sampler: &str) -> &'static str {
    if sampler.contains("Shadow") {
        "float"
    } else if sampler.starts_with("isampler") {
        "ivec4"
    } else if sampler.starts_with("usampler") {
        "uvec4"
    } else {
        "vec4"
    }
}

/// The statement `anchor` with what goes before it: each hoisted call
/// evaluated into its variable and read from it in its place (the calls
/// lie apart: none is an argument of another, whose arguments are fixed),
/// and each coordinate's derivatives.
fn prefixed(anchor: Range<usize>, items: Vec<Before>) -> Vec<Piece> {
    let mut pieces = Vec::new();
    let mut calls = Vec::new();
    for item in items {
        match item {
            Before::Call { call, ty, var } => {
                pieces.push(Piece::Text(format!("{ty} {var} = "), call.start));
                pieces.push(Piece::Copy(call.clone()));
                pieces.push(Piece::Text("; ".into(), call.start));
                calls.push((call, var));
            }
            Before::Gradient {
                coordinate,
                ty,
                swizzle,
                names,
            } => {
                for (f, name) in ["dFdx", "dFdy"].iter().zip(names) {
                    let at = coordinate.start;
                    pieces.push(Piece::Text(format!("{ty} {name} = {f}(("), at));
                    pieces.push(Piece::Copy(coordinate.clone()));
                    pieces.push(Piece::Text(format!("){swizzle}); "), at));
                }
            }
        }
    }
    calls.sort_by_key(|(c, _)| c.start);
    let mut at = anchor.start;
    for (call, var) in calls {
        pieces.push(Piece::Copy(at..call.start));
        pieces.push(Piece::Text(var, call.start));
        at = call.end;
    }
    pieces.push(Piece::Copy(at..anchor.end));
    pieces
}
