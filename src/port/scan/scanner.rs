//! The scanner's own checks: the version a construct needs, qualifiers,
//! locations in limits, samplers in structs and parameters, and the
//! top-level walk over external declarations and directives.

use super::*;

impl Scanner<'_> {
    pub(super) fn loc(&self, range: Range<usize>) -> Location {
        Location::new(self.src, range)
    }

    /// The desktop GLSL version whose features the shader may use: its
    /// `#version`, or 1.10 without one (GLSL's rule); an ES version as the
    /// desktop version with its features.
    pub(super) fn version(&self) -> u16 {
        match (self.out.version.as_ref().map(|v| v.0), self.es) {
            (None, _) => 110,
            (Some(v), true) if v >= 310 => 430,
            (Some(v), true) if v >= 300 => 330,
            (Some(v), _) => v,
        }
    }

    /// Why the shader's language converts no type implicitly (GLSL before
    /// 1.20, any GLSL ES), or `None` where it converts int to float.
    pub(super) fn conversions(&self) -> Option<String> {
        match (&self.out.version, self.es) {
            (Some((v, _)), true) => Some(format!(
                "GLSL ES converts no type implicitly (the shader declares `#version {v} es`)"
            )),
            _ if self.version() >= 120 => None,
            (Some((v, _)), false) => Some(format!(
                "GLSL {}.{:02} converts no type implicitly (the shader declares `#version {v}`)",
                v / 100,
                v % 100
            )),
            (None, _) => Some(
                "GLSL 1.10 converts no type implicitly (the shader has no `#version` line)"
                    .to_string(),
            ),
        }
    }

    /// An error where the shader uses a feature newer than its version
    /// (glslang rejects these; naga, fed GLSL 450, would not).
    pub(super) fn needs(&mut self, min: u16, range: Range<usize>, what: &str) {
        if self.version() >= min {
            return;
        }
        let has = match &self.out.version {
            Some((v, _)) => format!("the shader declares `#version {v}`"),
            None => "the shader has no `#version` line, so it is GLSL 1.10".to_string(),
        };
        self.out.errors.push(
            Diagnostic::error(
                crate::diag::Code::PortVersion,
                format!("{what} needs `#version {min}` or later; {has}"),
                self.loc(range),
            )
            .with_note(
                "declare the version the shader is written for (e.g. `#version 330`), \
                or use that version's forms (`attribute`, `varying`, `gl_FragColor`)",
            ),
        );
    }

    /// An error where a stage input or output's location is beyond what
    /// WebGPU gives every device: 16 vertex attributes, 16 variables
    /// between the stages, 8 colour targets.
    pub(super) fn location_in_limits(&mut self, q: &Qualifiers, l: u32, range: Range<usize>) {
        let (limit, what) = match (self.stage, q.storage.as_deref()) {
            (Stage::Vertex, Some("in")) => (16, "vertex attributes (`maxVertexAttributes`)"),
            (Stage::Fragment, Some("out")) => (8, "colour targets (`maxColorAttachments`)"),
            (_, Some("in" | "out")) => {
                (16, "inter-stage variables (`maxInterStageShaderVariables`)")
            }
            _ => return,
        };
        if l >= limit {
            self.out.errors.push(Diagnostic::error(
                crate::diag::Code::PortSyntax,
                format!(
                    "`location = {l}` is beyond WebGPU's {limit} {what}: locations 0-{}",
                    limit - 1
                ),
                self.loc(range),
            ));
        }
    }

    /// The version gates and the one-storage-qualifier rule of a global's
    /// qualifiers.
    pub(super) fn check_qualifiers(&mut self, q: &Qualifiers, range: Range<usize>) {
        if q.storages > 1 {
            self.out.errors.push(Diagnostic::error(
                crate::diag::Code::PortSyntax,
                "too many storage qualifiers: a declaration takes one of `const`, `in`, \
                `out`, `uniform`, `buffer`, `attribute`, `varying`",
                self.loc(range.clone()),
            ));
        }
        for (word, min) in [("std140", 140), ("location", 330), ("binding", 420)] {
            if q.layout.iter().any(|l| l == word) {
                self.needs(min, range.clone(), &format!("`layout({word})`"));
            }
        }
        if let Some(l) = q.location {
            self.location_in_limits(q, l, range.clone());
        }
        let interpolated = q
            .interpolation
            .iter()
            .find(|w| matches!(w.as_str(), "flat" | "smooth" | "noperspective"));
        if let Some(w) = interpolated {
            self.needs(130, range.clone(), &format!("`{w}`"));
            let end = match (self.stage, q.storage.as_deref()) {
                (Stage::Fragment, Some("out")) => Some("a fragment stage's output"),
                (Stage::Vertex, Some("in" | "attribute")) => Some("a vertex stage's input"),
                _ => None,
            };
            if let Some(end) = end {
                self.out.errors.push(Diagnostic::error(
                    crate::diag::Code::PortSyntax,
                    format!(
                        "`{w}` on {end}: interpolation qualifies only what passes between \
                         stages (GLSL 4.60 section 4.5)"
                    ),
                    self.loc(range.clone()),
                ));
            }
        }
    }

    /// The sampler members of a struct uniform (`uniform Material m;`
    /// with `sampler2D diffuse;` in `Material`), each a sampler of its own
    /// named `m.diffuse`.
    pub(super) fn struct_samplers(
        &mut self,
        name: &str,
        ty: &GlslType,
        range: &Range<usize>,
        name_range: Range<usize>,
    ) {
        let fields = match ty {
            GlslType::Struct { fields, .. } => fields,
            GlslType::Array { element, .. }
                if matches!(&**element, GlslType::Struct { fields, .. }
                    if fields.iter().any(|(_, t)| sampler_of(t).is_some())) =>
            {
                self.unsupported(
                    range.clone(),
                    format!("an array of structs with samplers (`{name}`)"),
                    "declare the samplers as uniforms of their own",
                );
                return;
            }
            _ => return,
        };
        for (field, t) in fields {
            let Some((texture, combined, shadow)) = sampler_of(t) else {
                continue;
            };
            self.out.samplers.push(SamplerDecl {
                name: format!("{name}.{field}"),
                texture,
                combined,
                shadow,
                array: None,
                unit: None,
                range: range.clone(),
                name_range: name_range.clone(),
                in_struct: true,
            });
        }
    }

    /// A combined sampler as a function parameter: naga cannot take one
    /// (it needs the texture and the sampler apart).
    pub(super) fn sampler_parameters(&mut self, p: &ast::FunctionPrototype) {
        for param in &p.parameters {
            let ty = match &param.content {
                ast::FunctionParameterDeclarationData::Named(_, d) => &d.ty,
                ast::FunctionParameterDeclarationData::Unnamed(_, t) => t,
            };
            let lower = format!("{:?}", ty.ty.content).to_lowercase();
            if sampler_kind(&lower).is_some() {
                self.unsupported(
                    span(param),
                    format!(
                        "function `{}` takes a combined sampler, which the port cannot split",
                        p.name.0
                    ),
                    "use the sampler uniform in the function body directly, or pass the \
                    texture coordinates instead",
                );
            }
        }
    }

    pub(super) fn unsupported(&mut self, range: Range<usize>, what: impl Into<String>, hint: &str) {
        let mut d = Diagnostic::error(crate::diag::Code::PortUnsupported, what, self.loc(range));
        if !hint.is_empty() {
            d = d.with_note(hint);
        }
        self.out.errors.push(d);
    }

    pub(super) fn external(&mut self, decl: &ast::ExternalDeclaration) {
        let range = span(decl);
        match &decl.content {
            ast::ExternalDeclarationData::Preprocessor(pp) => self.preprocessor(pp, range),
            ast::ExternalDeclarationData::FunctionDefinition(f) => {
                if f.prototype.name.0 == "main" {
                    self.out.main_name = Some(span(&f.prototype.name));
                }
                self.sampler_parameters(&f.prototype);
                self.out.globals.insert(f.prototype.name.0.to_string());
            }
            ast::ExternalDeclarationData::Declaration(d) => self.declaration(d, range),
        }
    }

    pub(super) fn preprocessor(&mut self, pp: &ast::Preprocessor, range: Range<usize>) {
        use ast::PreprocessorData as P;
        match &pp.content {
            P::Version(v) => {
                self.out.version = Some((v.version, range.clone()));
                let profile = v.profile.as_ref().map(|p| &p.content);
                self.es = matches!(profile, Some(ast::PreprocessorVersionProfileData::Es))
                    || v.version == 100;
                self.compatibility = matches!(
                    profile,
                    Some(ast::PreprocessorVersionProfileData::Compatibility)
                );
                self.out.prelude_end = range.end;
            }
            P::Extension(_) => {
                self.extended = true;
                self.out.prelude_end = range.end;
            }
            P::Pragma(_) => self.out.prelude_end = range.end,
            P::Include(_) => self.unsupported(
                range,
                "`#include` is not part of GLSL and cannot be ported",
                "inline the included file (naga has no include mechanism)",
            ),
            _ => self.unsupported(
                range,
                "preprocessor macros and conditionals are not supported by the port",
                "expand them before porting (e.g. with `glslangValidator -E`)",
            ),
        }
    }
}
