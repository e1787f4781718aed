//! Reads a legacy GLSL syntax tree into plain declarations the port can rewrite.
//!
//! Nothing here edits text: the scan only records what is declared where
//! (with byte ranges of the original source) and what cannot be ported.

use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;

use glsl_lang::ast::{self, NodeContent};
use glsl_lang::visitor::{Host, Visit, Visitor};

use crate::diag::{Diagnostic, Location};
use crate::source::SourceFile;
use crate::types::{GlslType, Scalar};
use crate::Stage;

/// Byte range of a syntax node; nodes built by the parser always carry one.
pub fn span<T: NodeContent>(node: &ast::Node<T>) -> Range<usize> {
    node.span
        .map(|s| usize::from(s.start().offset)..usize::from(s.end().offset))
        .unwrap_or(0..0)
}

/// The layout a uniform block declares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Packing {
    Std140,
    /// `shared` or `packed` (or nothing): implementation-defined in GL;
    /// treated as std140 with a warning.
    Shared,
}

#[derive(Debug, Clone)]
pub struct Member {
    pub name: String,
    pub ty: GlslType,
    /// The member's identifier.
    pub name_range: Range<usize>,
    /// The whole member declaration (`vec3 normal;`).
    pub decl_range: Range<usize>,
    /// Its type as written (`bool`), shared by `bool a, b;`.
    pub ty_range: Range<usize>,
    /// Interpolation/auxiliary qualifiers written on the member (`flat`).
    pub qualifiers: Vec<String>,
}

#[derive(Debug, Clone)]
pub struct UniformBlock {
    pub name: String,
    pub instance: Option<String>,
    pub packing: Packing,
    pub binding: Option<u32>,
    pub members: Vec<Member>,
    /// The block's qualifier (`layout (std140) uniform`).
    pub qualifier_range: Range<usize>,
    pub range: Range<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    In,
    Out,
}

impl Direction {
    /// The direction of the variables a stage shares with the other stage
    /// of its program: vertex outputs, fragment inputs.
    pub fn of_varyings(stage: Stage) -> Direction {
        match stage {
            Stage::Vertex => Direction::Out,
            Stage::Fragment => Direction::In,
        }
    }
}

#[derive(Debug, Clone)]
pub struct IoVar {
    pub name: String,
    pub ty: GlslType,
    pub direction: Direction,
    pub location: Option<u32>,
    /// Interpolation and auxiliary qualifiers kept as written (`flat`, `centroid`).
    pub qualifiers: Vec<String>,
    /// The storage keyword (`in`, `attribute`, `varying`) as written.
    pub keyword: String,
    pub keyword_range: Range<usize>,
    pub range: Range<usize>,
}

#[derive(Debug, Clone)]
pub struct IoBlock {
    pub name: String,
    pub instance: Option<String>,
    pub direction: Direction,
    pub qualifiers: Vec<String>,
    pub members: Vec<Member>,
    pub qualifier_range: Range<usize>,
    pub range: Range<usize>,
}

#[derive(Debug, Clone)]
pub struct LooseUniform {
    pub name: String,
    pub ty: GlslType,
    pub has_initializer: bool,
    /// The initializer's value, flat, where it is a constant (GL's value of
    /// the uniform until the application writes one).
    pub default: Option<Vec<f64>>,
    /// The whole declaration statement, including its `;`.
    pub range: Range<usize>,
    pub name_range: Range<usize>,
}

/// The texture and sampler types a combined sampler splits into, by
/// glsl-lang's (lowercased) type name: `(texture, combined, shadow)`.
pub fn sampler_kind(lower: &str) -> Option<(String, String, bool)> {
    let (prefix, rest) = match lower.as_bytes().first() {
        Some(b'i') | Some(b'u') if lower[1..].starts_with("sampler") => (&lower[..1], &lower[8..]),
        _ => ("", lower.strip_prefix("sampler")?),
    };
    let (dims, shadow) = match rest.strip_suffix("shadow") {
        Some(d) => (d, true),
        None => (rest, false),
    };
    let dims = match dims {
        "1d" => "1D",
        "2d" => "2D",
        "3d" => "3D",
        "cube" => "Cube",
        "1darray" => "1DArray",
        "2darray" => "2DArray",
        "cubearray" => "CubeArray",
        _ => return None,
    };
    if shadow && (!prefix.is_empty() || dims == "3D") {
        return None;
    }
    let combined = format!(
        "{prefix}sampler{dims}{}",
        if shadow { "Shadow" } else { "" }
    );
    Some((format!("{prefix}texture{dims}"), combined, shadow))
}

/// The split of a sampler type (not an array of them).
pub fn sampler_of(t: &GlslType) -> Option<(String, String, bool)> {
    match t {
        GlslType::Opaque { name } => sampler_kind(name),
        _ => None,
    }
}

/// A struct type without its sampler members (what a block holds of it).
pub fn without_samplers(t: &GlslType) -> GlslType {
    match t {
        GlslType::Struct { name, fields } => GlslType::Struct {
            name: name.clone(),
            fields: fields
                .iter()
                .filter(|(_, f)| sampler_of(f).is_none())
                .map(|(n, f)| (n.clone(), without_samplers(f)))
                .collect(),
        },
        GlslType::Array { element, len } => GlslType::Array {
            element: Box::new(without_samplers(element)),
            len: *len,
        },
        t => t.clone(),
    }
}

/// A combined sampler uniform (`uniform sampler2D tex;`, `tex[2]`).
#[derive(Debug, Clone)]
pub struct SamplerDecl {
    pub name: String,
    /// The texture type it splits into (`texture2D`).
    pub texture: String,
    /// The combined type, which is also its constructor (`sampler2D`).
    pub combined: String,
    /// A depth-comparison sampler (`sampler2DShadow`).
    pub shadow: bool,
    pub array: Option<u32>,
    /// `layout(binding = N)` as written: a GL texture unit.
    pub unit: Option<u32>,
    /// The whole declaration statement, including its `;`.
    pub range: Range<usize>,
    pub name_range: Range<usize>,
    /// A member of a struct uniform (`material.diffuse`): declared apart
    /// rather than in place of its statement.
    pub in_struct: bool,
}

impl SamplerDecl {
    /// The names of its textures: itself, or one per array element.
    pub fn elements(&self) -> Vec<String> {
        match self.array {
            None => vec![self.name.clone()],
            Some(n) => (0..n).map(|i| format!("{}[{i}]", self.name)).collect(),
        }
    }
}

/// A name used in a function body.
#[derive(Debug, Clone)]
pub enum Use {
    /// A call of a function by name (`texture2D(...)`): the range of the
    /// name and of the whole call.
    Call {
        name: String,
        name_range: Range<usize>,
        range: Range<usize>,
        args: Vec<Range<usize>>,
    },
    /// `base.member`, with the range of the whole expression and of `member`.
    Member {
        base: String,
        member: String,
        range: Range<usize>,
        member_range: Range<usize>,
    },
    /// `name`
    Var { name: String, range: Range<usize> },
    /// `name[index]` with a constant index (for `gl_FragData[i]`).
    Indexed {
        name: String,
        index: Option<u32>,
        range: Range<usize>,
    },
    /// `base[index].member`: the ranges of the index and of the whole.
    IndexedThenMember {
        base: String,
        member: String,
        index_range: Range<usize>,
        range: Range<usize>,
    },
    /// `base.member[index]`, the range of the whole expression.
    IndexedMember {
        base: String,
        member: String,
        range: Range<usize>,
    },
}

#[derive(Debug, Clone, Default)]
pub struct Scanned {
    pub version: Option<(u16, Range<usize>)>,
    /// Where generated global declarations go: after `#version` and `#extension`s.
    pub prelude_end: usize,
    pub uniform_blocks: Vec<UniformBlock>,
    pub loose_uniforms: Vec<LooseUniform>,
    pub samplers: Vec<SamplerDecl>,
    pub io_vars: Vec<IoVar>,
    pub io_blocks: Vec<IoBlock>,
    /// Every name declared at global scope (variables, functions, structs, instances).
    pub globals: BTreeSet<String>,
    pub uses: Vec<Use>,
    /// The identifier of `main`'s definition.
    pub main_name: Option<Range<usize>>,
    /// End of the translation unit (where generated functions go).
    pub end: usize,
    /// Struct types declared at global scope, by name.
    pub structs: BTreeMap<String, GlslType>,
    /// Each global struct's declaration statement and fields (the port
    /// moves sampler fields out, naga holds no sampler in a struct, and
    /// places the gathered uniform block after the structs it needs).
    pub struct_fields: BTreeMap<String, (Range<usize>, Vec<Member>)>,
    pub errors: Vec<Diagnostic>,
    pub warnings: Vec<Diagnostic>,
}

/// Parses `src` with glsl-lang and scans it. A syntax error is returned as
/// the only diagnostic, at its place in the original file.
pub fn scan(src: &SourceFile, stage: Stage) -> Result<Scanned, Vec<Diagnostic>> {
    use glsl_lang::parse::DefaultParse;
    super::limits::check(src).map_err(|d| vec![d])?;
    let tu = ast::TranslationUnit::parse(src.text.as_str()).map_err(|e| {
        let r = e.pos();
        let range = usize::from(r.start())..usize::from(r.end());
        if let Some(d) = builtin_struct_type(src, range.start) {
            return vec![d];
        }
        vec![Diagnostic::error(
            crate::diag::Code::PortSyntax,
            format!("syntax error: {}", e.inner()),
            Location::new(src, range),
        )]
    })?;
    let mut s = Scanner {
        src,
        stage,
        out: Scanned::default(),
        es: false,
        extended: false,
        compatibility: false,
        consts: BTreeMap::new(),
    };
    for decl in &tu.0 {
        s.external(decl);
    }
    let mut uses = UseCollector::default();
    for decl in &tu.0 {
        if let ast::ExternalDeclarationData::FunctionDefinition(f) = &decl.content {
            f.visit(&mut uses);
        }
    }
    s.out.uses = uses.uses;
    s.out.end = src.text.len();
    let redefined = redefinitions(&s.out, src);
    s.out.errors.extend(redefined);
    let over = super::limits::resources(&s.out, stage, src);
    s.out.errors.extend(over);
    s.out.errors.extend(super::scope::undeclared(&tu, src));
    let defined = super::calls::defined(&tu);
    s.out.errors.extend(super::calls::check(
        &tu,
        src,
        s.version(),
        s.extended,
        &defined,
    ));
    s.out
        .errors
        .extend(super::implicit::check(&tu, src, s.conversions()));
    let lang = super::profile::Language {
        version: s.out.version.as_ref().map_or(110, |v| v.0),
        es: s.es,
        compatibility: s.compatibility,
    };
    s.out
        .errors
        .extend(super::profile::check(&tu, src, lang, &defined));
    Ok(s.out)
}

/// The struct types of GL's built-in state (GLSL 1.20 section 7.5), which
/// the parser does not know as type names.
const BUILTIN_STRUCTS: &[&str] = &[
    "gl_LightSourceParameters",
    "gl_MaterialParameters",
    "gl_LightModelParameters",
    "gl_LightModelProducts",
    "gl_LightProducts",
    "gl_FogParameters",
    "gl_PointParameters",
    "gl_DepthRangeParameters",
];

/// A syntax error just after a built-in struct type's name is a variable
/// of that type (`gl_LightSourceParameters p = gl_LightSource[0];`): said
/// so at the type, since the port keeps the state as one array per member
/// and has no such struct to copy.
fn builtin_struct_type(src: &SourceFile, error_at: usize) -> Option<Diagnostic> {
    let before = src.text.get(..error_at)?.trim_end();
    // Past the last character that is not part of a name, whatever its
    // width in bytes.
    let start = before
        .char_indices()
        .rev()
        .find(|(_, c)| !(c.is_ascii_alphanumeric() || *c == '_'))
        .map_or(0, |(i, c)| i + c.len_utf8());
    let word = &before[start..];
    BUILTIN_STRUCTS.contains(&word).then(|| {
        Diagnostic::error(
            crate::diag::Code::PortUnsupported,
            format!("a variable of the built-in struct type `{word}` is not supported by the port"),
            Location::new(src, start..before.len()),
        )
        .with_note(
            "the port stores GL's state as one array per member (gl_LightSource[i].diffuse \
            is LightSource.diffuse[i]): read the members where they are used",
        )
    })
}

/// A name declared twice where GLSL allows it once: a member of one block,
/// or a global of the interface (an input, an output, a uniform, a block
/// name, an instance). The error is at the second declaration and points
/// at the first. (Uncaught, naga laid out a duplicated member twice and made
/// a redeclared output two outputs.)
fn redefinitions(s: &Scanned, src: &SourceFile) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let mut twice = |what: &str, name: &str, first: &Range<usize>, again: &Range<usize>| {
        out.push(
            Diagnostic::error(
                crate::diag::Code::PortRedefinition,
                format!("{what} `{name}` is declared twice"),
                Location::new(src, again.clone()),
            )
            .with_related(Location::new(src, first.clone()), "first declared here"),
        );
    };
    let members = s
        .uniform_blocks
        .iter()
        .map(|b| (&b.name, &b.members))
        .chain(s.io_blocks.iter().map(|b| (&b.name, &b.members)));
    for (block, ms) in members {
        let mut seen: BTreeMap<&str, &Range<usize>> = BTreeMap::new();
        for m in ms {
            match seen.get(m.name.as_str()) {
                Some(first) => twice(
                    &format!("member of `{block}`"),
                    &m.name,
                    first,
                    &m.decl_range,
                ),
                None => {
                    seen.insert(&m.name, &m.decl_range);
                }
            }
        }
    }
    // Interface globals: variables and instances by name; block names per
    // interface (a uniform block and an output block may share a name).
    let mut declare = |name: &'_ str,
                       at: &'_ Range<usize>,
                       what: &str,
                       globals: &mut BTreeMap<String, Range<usize>>| {
        if let Some(first) = globals.get(name) {
            twice(what, name, first, at);
        } else {
            globals.insert(name.to_string(), at.clone());
        }
    };
    let mut names: BTreeMap<String, Range<usize>> = BTreeMap::new();
    for v in &s.io_vars {
        declare(&v.name, &v.range, "variable", &mut names);
    }
    for u in &s.loose_uniforms {
        declare(&u.name, &u.range, "uniform", &mut names);
    }
    for d in s.samplers.iter().filter(|d| !d.in_struct) {
        declare(&d.name, &d.name_range, "uniform", &mut names);
    }
    let mut blocks: BTreeMap<String, Range<usize>> = BTreeMap::new();
    for b in &s.uniform_blocks {
        declare(&b.name, &b.range, "uniform block", &mut blocks);
    }
    for b in &s.uniform_blocks {
        if let Some(i) = &b.instance {
            declare(i, &b.range, "block instance", &mut names);
        }
    }
    let (mut ins, mut outs) = (BTreeMap::new(), BTreeMap::new());
    for b in &s.io_blocks {
        let interface = if b.direction == Direction::In {
            &mut ins
        } else {
            &mut outs
        };
        declare(&b.name, &b.range, "interface block", interface);
        if let Some(i) = &b.instance {
            declare(i, &b.range, "block instance", &mut names);
        }
    }
    out.extend(shared_locations(s, src));
    if s.main_name.is_none() && s.errors.is_empty() {
        // (naga says only "Missing entry point", with no place.)
        let end = src.text.len();
        out.push(Diagnostic::error(
            crate::diag::Code::PortSyntax,
            "the shader has no `void main()`: a stage needs its entry point",
            Location::new(src, end..end),
        ));
    }
    out
}

/// Two variables of one direction given the same explicit location: an
/// error at the second, pointing at the first (naga's "multiple bindings
/// at location N" has no place).
fn shared_locations(s: &Scanned, src: &SourceFile) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let mut seen: BTreeMap<(bool, u32), &IoVar> = BTreeMap::new();
    for v in &s.io_vars {
        let Some(loc) = v.location else { continue };
        match seen.get(&(v.direction == Direction::In, loc)) {
            Some(first) => out.push(
                Diagnostic::error(
                    crate::diag::Code::InterfaceLocation,
                    format!(
                        "`{}` and `{}` are both at location {loc}",
                        first.name, v.name
                    ),
                    Location::new(src, v.range.clone()),
                )
                .with_related(
                    Location::new(src, first.range.clone()),
                    "location taken here",
                ),
            ),
            None => {
                seen.insert((v.direction == Direction::In, loc), v);
            }
        }
    }
    out
}

struct Scanner<'a> {
    src: &'a SourceFile,
    stage: Stage,
    out: Scanned,
    /// The `#version` line says `es`.
    es: bool,
    /// The shader has an `#extension` line (which may add built-ins).
    extended: bool,
    /// The `#version` line says `compatibility`.
    compatibility: bool,
    /// Global integer constants seen so far (array sizes may name them).
    consts: BTreeMap<String, i64>,
}

impl Scanner<'_> {
    fn loc(&self, range: Range<usize>) -> Location {
        Location::new(self.src, range)
    }

    /// The desktop GLSL version whose features the shader may use: its
    /// `#version`, or 1.10 without one (GLSL's rule); an ES version as the
    /// desktop version with its features.
    fn version(&self) -> u16 {
        match (self.out.version.as_ref().map(|v| v.0), self.es) {
            (None, _) => 110,
            (Some(v), true) if v >= 310 => 430,
            (Some(v), true) if v >= 300 => 330,
            (Some(v), _) => v,
        }
    }

    /// Why the shader's language converts no type implicitly (GLSL before
    /// 1.20, any GLSL ES), or `None` where it converts int to float.
    fn conversions(&self) -> Option<String> {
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
    fn needs(&mut self, min: u16, range: Range<usize>, what: &str) {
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
    fn location_in_limits(&mut self, q: &Qualifiers, l: u32, range: Range<usize>) {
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
    fn check_qualifiers(&mut self, q: &Qualifiers, range: Range<usize>) {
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
    fn struct_samplers(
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
    fn sampler_parameters(&mut self, p: &ast::FunctionPrototype) {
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

    fn unsupported(&mut self, range: Range<usize>, what: impl Into<String>, hint: &str) {
        let mut d = Diagnostic::error(crate::diag::Code::PortUnsupported, what, self.loc(range));
        if !hint.is_empty() {
            d = d.with_note(hint);
        }
        self.out.errors.push(d);
    }

    fn external(&mut self, decl: &ast::ExternalDeclaration) {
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

    fn preprocessor(&mut self, pp: &ast::Preprocessor, range: Range<usize>) {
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

    fn declaration(&mut self, d: &ast::Declaration, range: Range<usize>) {
        match &d.content {
            ast::DeclarationData::Block(b) => self.block(b, range),
            ast::DeclarationData::InitDeclaratorList(list) => self.init_list(list, range),
            ast::DeclarationData::FunctionPrototype(p) => {
                self.out.globals.insert(p.name.0.to_string());
            }
            _ => {}
        }
    }

    fn block(&mut self, b: &ast::Block, range: Range<usize>) {
        let q = Qualifiers::read(&b.qualifier);
        let members = self.members(&b.fields);
        let instance = b.identifier.as_ref().map(|i| i.ident.0.to_string());
        if let Some(arr) = b.identifier.as_ref().and_then(|i| i.array_spec.as_ref()) {
            self.unsupported(
                span(arr),
                format!(
                    "arrays of block `{}` are not supported by the port",
                    b.name.0
                ),
                "",
            );
        }
        if let Some(i) = &instance {
            self.out.globals.insert(i.clone());
        }
        let qualifier_range = span(&b.qualifier);
        self.check_qualifiers(&q, qualifier_range.clone());
        match q.storage.as_deref() {
            Some("uniform") => {
                self.needs(140, qualifier_range.clone(), "a uniform block");
                self.check_uniform_layout(&q, &members, qualifier_range.clone(), &b.name.0);
                if instance.is_none() {
                    self.out
                        .globals
                        .extend(members.iter().map(|m| m.name.clone()));
                }
                self.out.uniform_blocks.push(UniformBlock {
                    name: b.name.0.to_string(),
                    instance,
                    packing: if q.layout.iter().any(|l| l == "std140") {
                        Packing::Std140
                    } else {
                        Packing::Shared
                    },
                    binding: q.binding,
                    members,
                    qualifier_range,
                    range,
                });
            }
            Some(dir @ ("in" | "out")) => {
                self.needs(150, qualifier_range.clone(), "an interface block");
                let direction = if dir == "in" {
                    Direction::In
                } else {
                    Direction::Out
                };
                self.check_io_direction(direction, range.clone(), &b.name.0);
                self.out.io_blocks.push(IoBlock {
                    name: b.name.0.to_string(),
                    instance,
                    direction,
                    qualifiers: q.interpolation,
                    members,
                    qualifier_range,
                    range,
                });
            }
            other => self.unsupported(
                qualifier_range,
                format!(
                    "`{}` blocks are not supported by the port",
                    other.unwrap_or("unqualified")
                ),
                "only uniform blocks and in/out interface blocks are ported",
            ),
        }
    }

    fn check_io_direction(&mut self, dir: Direction, range: Range<usize>, name: &str) {
        let ok = dir == Direction::of_varyings(self.stage);
        if !ok {
            self.unsupported(
                range,
                format!(
                    "interface block `{name}` cannot be an {dir:?} block of a {} shader",
                    self.stage.name()
                ),
                "",
            );
        }
    }

    /// The checks of a uniform block that naga or WGSL cannot represent.
    fn check_uniform_layout(
        &mut self,
        q: &Qualifiers,
        members: &[Member],
        range: Range<usize>,
        name: &str,
    ) {
        for l in &q.layout {
            match l.as_str() {
                "std140" | "column_major" | "binding" | "set" => {}
                "row_major" => self.unsupported(
                    range.clone(),
                    format!(
                        "`row_major` on block `{name}`: naga and WGSL only have \
                        column-major matrices"
                    ),
                    "transpose the matrices in the application and drop `row_major`",
                ),
                "shared" | "packed" => self.out.warnings.push(
                    Diagnostic::warning(
                        crate::diag::Code::PortPacking,
                        format!("block `{name}` is `{l}`; it is ported as std140"),
                        self.loc(range.clone()),
                    )
                    .with_note(
                        "a `shared`/`packed` layout is chosen by the GL driver: the \
                        application must query offsets; std140 is the layout it can rely on",
                    ),
                ),
                other => self.unsupported(
                    range.clone(),
                    format!(
                        "layout qualifier `{other}` on uniform block `{name}` is not \
                        supported"
                    ),
                    "",
                ),
            }
        }
        if !q
            .layout
            .iter()
            .any(|l| l == "std140" || l == "shared" || l == "packed")
        {
            self.out.warnings.push(Diagnostic::warning(
                crate::diag::Code::PortPacking,
                format!(
                    "block `{name}` declares no layout (GL's default is `shared`); it \
                        is ported as std140"
                ),
                self.loc(range.clone()),
            ));
        }
        for m in members {
            self.out.errors.extend(std140_member_errors(self.src, m));
        }
    }

    fn members(&mut self, fields: &[ast::StructFieldSpecifier]) -> Vec<Member> {
        let mut out = Vec::new();
        for f in fields {
            let read = f.qualifier.as_ref().map(Qualifiers::read);
            // The layout rules here place members one after another: an
            // explicit placement would be laid out where it is not.
            if let Some(l) = read
                .iter()
                .flat_map(|q| &q.layout)
                .find(|l| *l == "offset" || *l == "align")
            {
                self.unsupported(
                    span(f),
                    format!("`layout({l} = ...)` on a block member is not supported"),
                    "declare the members in order, with padding members where the offsets leave gaps",
                );
            }
            let qualifiers = read.map(|q| q.all).unwrap_or_default();
            for id in &f.identifiers {
                let Some(ty) = self.ty(&f.ty, id.array_spec.as_ref()) else {
                    continue;
                };
                out.push(Member {
                    name: id.ident.0.to_string(),
                    ty,
                    name_range: span(&id.ident),
                    decl_range: span(f),
                    ty_range: span(&f.ty),
                    qualifiers: qualifiers.clone(),
                });
            }
        }
        out
    }

    fn init_list(&mut self, list: &ast::InitDeclaratorList, range: Range<usize>) {
        let head = &list.head;
        let q = head
            .ty
            .qualifier
            .as_ref()
            .map(Qualifiers::read)
            .unwrap_or_default();
        if q.storage.as_deref() == Some("const") {
            let int = matches!(
                head.ty.ty.ty.content,
                ast::TypeSpecifierNonArrayData::Int | ast::TypeSpecifierNonArrayData::UInt
            );
            let value = match (&head.name, &head.initializer) {
                (Some(n), Some(i)) if int && head.array_specifier.is_none() => match &i.content {
                    ast::InitializerData::Simple(e) => self.const_int(e).map(|v| (n, v)),
                    _ => None,
                },
                _ => None,
            };
            if let Some((n, v)) = value {
                self.consts.insert(n.0.to_string(), v);
            }
        }
        if let Some(qr) = head.ty.qualifier.as_ref().map(span) {
            self.check_qualifiers(&q, qr.clone());
            if matches!(q.storage.as_deref(), Some("in" | "out")) {
                self.needs(130, qr, "`in` and `out` on a global");
            }
        }
        type Declared<'a> = (
            &'a ast::Identifier,
            Option<&'a ast::ArraySpecifier>,
            Option<&'a ast::Initializer>,
        );
        let names: Vec<Declared> = head
            .name
            .iter()
            .map(|n| (n, head.array_specifier.as_ref(), head.initializer.as_ref()))
            .chain(list.tail.iter().map(|t| {
                (
                    &t.ident.ident,
                    t.ident.array_spec.as_ref(),
                    t.initializer.as_ref(),
                )
            }))
            .collect();
        if let ast::TypeSpecifierNonArrayData::Struct(s) = &head.ty.ty.ty.content {
            if let Some(n) = &s.name {
                self.out.globals.insert(n.0.to_string());
                if let Ok(t) = self.non_array(&head.ty.ty.ty) {
                    self.out.structs.insert(n.0.to_string(), t);
                }
                let members = self.members(&s.fields);
                self.out
                    .struct_fields
                    .insert(n.0.to_string(), (range.clone(), members));
            }
        }
        for (ident, arr, init) in names {
            let name = ident.0.to_string();
            self.out.globals.insert(name.clone());
            let Some(ty) = self.ty(&head.ty.ty, arr) else {
                continue;
            };
            match q.storage.as_deref() {
                Some("uniform") => {
                    let kind = match &ty {
                        GlslType::Opaque { name } => sampler_kind(name).map(|k| (k, None)),
                        GlslType::Array { element, len } => match &**element {
                            GlslType::Opaque { name } => sampler_kind(name).map(|k| (k, *len)),
                            _ => None,
                        },
                        _ => None,
                    };
                    if let Some(((texture, combined, shadow), len)) = kind {
                        if matches!(ty, GlslType::Array { .. }) && len.is_none() {
                            self.unsupported(
                                range.clone(),
                                format!("sampler array `{name}` has no size"),
                                "give the array its size",
                            );
                            continue;
                        }
                        self.out.samplers.push(SamplerDecl {
                            name,
                            texture,
                            combined,
                            shadow,
                            array: len,
                            unit: q.binding,
                            range: range.clone(),
                            name_range: span(ident),
                            in_struct: false,
                        });
                        continue;
                    }
                    self.struct_samplers(&name, &ty, &range, span(ident));
                    if ty.is_opaque() {
                        self.unsupported(
                            range.clone(),
                            format!(
                                "opaque uniform `{name}` of type `{ty}` is not supported \
                                by the port yet"
                            ),
                            "naga's GLSL front end needs separate `texture2D` and `sampler` \
                                uniforms with explicit bindings",
                        );
                        continue;
                    }
                    if let Some(ast::InitializerData::Simple(e)) = init.map(|i| &i.content) {
                        self.initializer_type(&name, &ty, e);
                    }
                    let default = init.and_then(|i| self.const_values(i));
                    self.out.loose_uniforms.push(LooseUniform {
                        name,
                        ty,
                        has_initializer: init.is_some(),
                        default,
                        range: range.clone(),
                        name_range: span(ident),
                    });
                }
                Some(kw @ ("in" | "out" | "attribute" | "varying")) => {
                    let direction = match (kw, self.stage) {
                        ("in" | "attribute", _) | ("varying", Stage::Fragment) => Direction::In,
                        _ => Direction::Out,
                    };
                    if kw == "attribute" && self.stage != Stage::Vertex {
                        self.unsupported(
                            range.clone(),
                            "`attribute` is only valid in a vertex shader",
                            "",
                        );
                    }
                    self.out.io_vars.push(IoVar {
                        name,
                        ty,
                        direction,
                        location: q.location,
                        qualifiers: q.interpolation.clone(),
                        keyword: kw.to_string(),
                        keyword_range: q.storage_range.clone(),
                        range: range.clone(),
                    });
                }
                _ => {}
            }
        }
        if q.storage.as_deref() == Some("uniform")
            && q.layout.iter().any(|l| l != "location")
            && !q.layout.is_empty()
        {
            self.out.warnings.push(Diagnostic::warning(
                crate::diag::Code::PortLayout,
                "layout qualifiers on a loose uniform are dropped when it is gathered into a block",
                self.loc(range),
            ));
        }
    }

    /// The GLSL type of a declarator; reports types the port cannot size.
    fn ty(
        &mut self,
        spec: &ast::TypeSpecifier,
        declarator_array: Option<&ast::ArraySpecifier>,
    ) -> Option<GlslType> {
        let mut t = match self.non_array(&spec.ty) {
            Ok(t) => t,
            Err(msg) => {
                self.unsupported(span(spec), msg, "");
                return None;
            }
        };
        // `float[2] a[3]` is an array of 3 arrays of 2: the declarator's
        // dimensions are outermost.
        for arr in [spec.array_specifier.as_ref(), declarator_array]
            .into_iter()
            .flatten()
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
        {
            for dim in arr.dimensions.iter().rev() {
                let len = match &dim.content {
                    ast::ArraySpecifierDimensionData::Unsized => None,
                    ast::ArraySpecifierDimensionData::ExplicitlySized(e) => {
                        match self
                            .const_int(e)
                            .filter(|n| (1..=i64::from(u32::MAX)).contains(n))
                        {
                            Some(n) => Some(n as u32),
                            None => {
                                self.unsupported(
                                    span(dim),
                                    "an array size must be a positive integer constant \
                                    expression (literals and earlier `const int`s)",
                                    "",
                                );
                                return None;
                            }
                        }
                    }
                };
                t = GlslType::Array {
                    element: Box::new(t),
                    len,
                };
            }
        }
        Some(t)
    }

    /// The value of an integer constant expression: literals, earlier
    /// global `const int`/`const uint`s, and `+ - * / %`, unary minus and
    /// parentheses over them (GLSL 4.60 section 4.3.3); `None` otherwise.
    /// The components of a constant initializer, flat: literals, their
    /// negation, integer constants, and constructors of those
    /// (`vec3(1.0)`, `float[](0.2, 0.1)`).
    fn const_values(&self, i: &ast::Initializer) -> Option<Vec<f64>> {
        match &i.content {
            ast::InitializerData::Simple(e) => self.const_expr_values(e),
            ast::InitializerData::List(items) => {
                let mut out = Vec::new();
                for item in items {
                    out.extend(self.const_values(item)?);
                }
                Some(out)
            }
        }
    }

    /// A uniform's initializer must have its type, or one GLSL converts
    /// to it implicitly (GLSL 4.60 sections 4.3.5 and 4.1.10), where the
    /// initializer's syntax says its type (a literal or a constructor).
    fn initializer_type(&mut self, name: &str, ty: &GlslType, e: &ast::Expr) {
        let Some(given) = self.literal_type(e) else {
            return;
        };
        let widens = |from: Scalar, to: Scalar| {
            from == to
                || matches!(
                    (from, to),
                    (Scalar::Int, Scalar::Uint | Scalar::Float | Scalar::Double)
                        | (Scalar::Uint | Scalar::Float, Scalar::Double)
                        | (Scalar::Uint, Scalar::Float)
                )
        };
        let converts = match (&given, ty) {
            (GlslType::Scalar { scalar: a }, GlslType::Scalar { scalar: b }) => widens(*a, *b),
            (GlslType::Vector { scalar: a, size: n }, GlslType::Vector { scalar: b, size: m }) => {
                n == m && widens(*a, *b)
            }
            (GlslType::Array { element: a, len: n }, GlslType::Array { element: b, len: m }) => {
                a == b && (n == m || m.is_none())
            }
            (a, b) => a == b,
        };
        if !converts {
            self.out.errors.push(Diagnostic::error(
                crate::diag::Code::PortSyntax,
                format!(
                    "the initializer of uniform `{name}` is a `{given}`, its type a `{ty}` \
                     (GLSL converts neither into the other)"
                ),
                self.loc(span(e)),
            ));
        }
    }

    /// An expression's type where its syntax says it: a literal, its
    /// negation, a constructor.
    fn literal_type(&mut self, e: &ast::Expr) -> Option<GlslType> {
        use ast::ExprData as E;
        Some(match &e.content {
            E::FloatConst(_) => GlslType::scalar(Scalar::Float),
            E::DoubleConst(_) => GlslType::scalar(Scalar::Double),
            E::IntConst(_) => GlslType::scalar(Scalar::Int),
            E::UIntConst(_) => GlslType::scalar(Scalar::Uint),
            E::BoolConst(_) => GlslType::scalar(Scalar::Bool),
            E::Unary(op, a) if op.content == ast::UnaryOpData::Minus => self.literal_type(a)?,
            E::FunCall(f, args) => match &f.content {
                ast::FunIdentifierData::TypeSpecifier(t) => {
                    let ty = self.non_array(&t.ty).ok()?;
                    match &t.array_specifier {
                        None => ty,
                        // `float[](a, b)`: as many elements as arguments.
                        Some(_) => GlslType::array(ty, args.len() as u32),
                    }
                }
                _ => return None,
            },
            _ => return None,
        })
    }

    fn const_expr_values(&self, e: &ast::Expr) -> Option<Vec<f64>> {
        use ast::ExprData as E;
        match &e.content {
            E::FloatConst(x) => Some(vec![f64::from(*x)]),
            E::DoubleConst(x) => Some(vec![*x]),
            E::BoolConst(b) => Some(vec![f64::from(u8::from(*b))]),
            E::Unary(op, a) if op.content == ast::UnaryOpData::Minus => {
                Some(self.const_expr_values(a)?.into_iter().map(|x| -x).collect())
            }
            E::FunCall(_, args) => {
                let mut out = Vec::new();
                for a in args {
                    out.extend(self.const_expr_values(a)?);
                }
                Some(out)
            }
            _ => self.const_int(e).map(|i| vec![i as f64]),
        }
    }

    fn const_int(&self, e: &ast::Expr) -> Option<i64> {
        use ast::ExprData as E;
        Some(match &e.content {
            E::IntConst(n) => i64::from(*n),
            E::UIntConst(n) => i64::from(*n),
            E::Variable(id) => *self.consts.get(id.0.as_str())?,
            E::Unary(op, a) => match op.content {
                ast::UnaryOpData::Minus => -self.const_int(a)?,
                ast::UnaryOpData::Add => self.const_int(a)?,
                _ => return None,
            },
            E::Binary(op, a, b) => {
                let (a, b) = (self.const_int(a)?, self.const_int(b)?);
                match op.content {
                    ast::BinaryOpData::Add => a.checked_add(b)?,
                    ast::BinaryOpData::Sub => a.checked_sub(b)?,
                    ast::BinaryOpData::Mult => a.checked_mul(b)?,
                    ast::BinaryOpData::Div => a.checked_div(b)?,
                    ast::BinaryOpData::Mod => a.checked_rem(b)?,
                    _ => return None,
                }
            }
            _ => return None,
        })
    }

    fn non_array(&mut self, t: &ast::TypeSpecifierNonArray) -> Result<GlslType, String> {
        use ast::TypeSpecifierNonArrayData as T;
        use Scalar::*;
        let v = GlslType::vector;
        let m = GlslType::matrix;
        Ok(match &t.content {
            T::Float => GlslType::scalar(Float),
            T::Double => GlslType::scalar(Double),
            T::Int => GlslType::scalar(Int),
            T::UInt => GlslType::scalar(Uint),
            T::Bool => GlslType::scalar(Bool),
            T::Vec2 => v(Float, 2),
            T::Vec3 => v(Float, 3),
            T::Vec4 => v(Float, 4),
            T::DVec2 => v(Double, 2),
            T::DVec3 => v(Double, 3),
            T::DVec4 => v(Double, 4),
            T::IVec2 => v(Int, 2),
            T::IVec3 => v(Int, 3),
            T::IVec4 => v(Int, 4),
            T::UVec2 => v(Uint, 2),
            T::UVec3 => v(Uint, 3),
            T::UVec4 => v(Uint, 4),
            T::BVec2 => v(Bool, 2),
            T::BVec3 => v(Bool, 3),
            T::BVec4 => v(Bool, 4),
            T::Mat2 | T::Mat22 => m(2, 2),
            T::Mat3 | T::Mat33 => m(3, 3),
            T::Mat4 | T::Mat44 => m(4, 4),
            T::Mat23 => m(2, 3),
            T::Mat24 => m(2, 4),
            T::Mat32 => m(3, 2),
            T::Mat34 => m(3, 4),
            T::Mat42 => m(4, 2),
            T::Mat43 => m(4, 3),
            T::Struct(s) => {
                let name = s.name.as_ref().map(|n| n.0.to_string()).unwrap_or_default();
                let fields = self
                    .members(&s.fields)
                    .into_iter()
                    .map(|m| (m.name, m.ty))
                    .collect();
                GlslType::Struct { name, fields }
            }
            T::TypeName(n) => match self.out.structs.get(n.0.as_str()) {
                Some(t) => t.clone(),
                None => return Err(format!("unknown type `{}`", n.0)),
            },
            other => GlslType::Opaque {
                name: format!("{other:?}").to_lowercase(),
            },
        })
    }
}

/// The qualifiers of a declaration, as plain words.
#[derive(Debug, Clone, Default)]
struct Qualifiers {
    /// `uniform`, `in`, `out`, `attribute`, `varying`, ...
    storage: Option<String>,
    /// How many storage words (besides `centroid`, `sample`, `patch`).
    storages: usize,
    storage_range: Range<usize>,
    /// Layout identifiers (`std140`, `location`, `binding`, `shared`, ...).
    layout: Vec<String>,
    location: Option<u32>,
    binding: Option<u32>,
    /// Interpolation and auxiliary storage words kept when re-declaring.
    interpolation: Vec<String>,
    /// Every word (used for member qualifiers).
    all: Vec<String>,
}

impl Qualifiers {
    fn read(q: &ast::TypeQualifier) -> Self {
        use ast::TypeQualifierSpecData as Q;
        let mut out = Qualifiers::default();
        for spec in &q.qualifiers {
            match &spec.content {
                Q::Storage(s) => {
                    let word = storage_word(&s.content);
                    match word {
                        "centroid" | "sample" | "patch" => out.interpolation.push(word.to_string()),
                        _ => {
                            out.storage = Some(word.to_string());
                            out.storage_range = span(spec);
                            out.storages += 1;
                        }
                    }
                    out.all.push(word.to_string());
                }
                Q::Layout(l) => {
                    for id in &l.ids {
                        match &id.content {
                            ast::LayoutQualifierSpecData::Identifier(name, value) => {
                                let n = name.0.to_string();
                                let v = value.as_ref().and_then(|e| match &e.content {
                                    ast::ExprData::IntConst(i) => u32::try_from(*i).ok(),
                                    ast::ExprData::UIntConst(u) => Some(*u),
                                    _ => None,
                                });
                                match n.as_str() {
                                    "location" => out.location = v,
                                    "binding" => out.binding = v,
                                    _ => {}
                                }
                                out.all.push(n.clone());
                                out.layout.push(n);
                            }
                            ast::LayoutQualifierSpecData::Shared => {
                                out.layout.push("shared".into())
                            }
                        }
                    }
                }
                Q::Interpolation(i) => {
                    let w = match &i.content {
                        ast::InterpolationQualifierData::Smooth => "smooth",
                        ast::InterpolationQualifierData::Flat => "flat",
                        ast::InterpolationQualifierData::NoPerspective => "noperspective",
                    };
                    out.interpolation.push(w.to_string());
                    out.all.push(w.to_string());
                }
                Q::Invariant => out.all.push("invariant".into()),
                Q::Precise => out.all.push("precise".into()),
                Q::Precision(_) => {}
            }
        }
        out
    }
}

/// Whether qualifiers declare part of the stage's interface (an input,
/// output, uniform or buffer), not a plain or `const` variable.
pub(super) fn is_interface(q: &ast::TypeQualifier) -> bool {
    matches!(
        Qualifiers::read(q).storage.as_deref(),
        Some("in" | "out" | "inout" | "uniform" | "buffer" | "attribute" | "varying" | "shared")
    )
}

fn storage_word(s: &ast::StorageQualifierData) -> &'static str {
    use ast::StorageQualifierData as S;
    match s {
        S::Const => "const",
        S::InOut => "inout",
        S::In => "in",
        S::Out => "out",
        S::Centroid => "centroid",
        S::Patch => "patch",
        S::Sample => "sample",
        S::Uniform => "uniform",
        S::Buffer => "buffer",
        S::Shared => "shared",
        S::Coherent => "coherent",
        S::Volatile => "volatile",
        S::Restrict => "restrict",
        S::ReadOnly => "readonly",
        S::WriteOnly => "writeonly",
        S::Attribute => "attribute",
        S::Varying => "varying",
        S::Subroutine(_) => "subroutine",
    }
}

/// Collects the names used in function bodies.
#[derive(Default)]
struct UseCollector {
    uses: Vec<Use>,
}

impl Visitor for UseCollector {
    fn visit_expr(&mut self, e: &ast::Expr) -> Visit {
        match &e.content {
            ast::ExprData::FunCall(f, args) => {
                let name = match &f.content {
                    ast::FunIdentifierData::Expr(x) => match &x.content {
                        ast::ExprData::Variable(id) => Some(id.0.to_string()),
                        _ => None,
                    },
                    ast::FunIdentifierData::TypeSpecifier(t) if t.array_specifier.is_none() => {
                        match &t.ty.content {
                            ast::TypeSpecifierNonArrayData::TypeName(n) => Some(n.0.to_string()),
                            // `texture2D(...)` reads as a constructor of the
                            // Vulkan type `texture2D`.
                            other => Some(format!("{other:?}")),
                        }
                    }
                    _ => None,
                };
                if let Some(name) = name {
                    self.uses.push(Use::Call {
                        name,
                        name_range: span(f),
                        range: span(e),
                        args: args.iter().map(span).collect(),
                    });
                }
            }
            ast::ExprData::Variable(id) => self.uses.push(Use::Var {
                name: id.0.to_string(),
                range: span(e),
            }),
            ast::ExprData::Dot(base, member) => {
                if let ast::ExprData::Variable(b) = &base.content {
                    self.uses.push(Use::Member {
                        base: b.0.to_string(),
                        member: member.0.to_string(),
                        range: span(e),
                        member_range: span(member),
                    });
                }
                if let ast::ExprData::Bracket(b, index) = &base.content {
                    if let ast::ExprData::Variable(b) = &b.content {
                        self.uses.push(Use::IndexedThenMember {
                            base: b.0.to_string(),
                            member: member.0.to_string(),
                            index_range: span(index),
                            range: span(e),
                        });
                    }
                }
            }
            ast::ExprData::Bracket(base, index) => {
                if let ast::ExprData::Dot(b, member) = &base.content {
                    if let ast::ExprData::Variable(b) = &b.content {
                        self.uses.push(Use::IndexedMember {
                            base: b.0.to_string(),
                            member: member.0.to_string(),
                            range: span(e),
                        });
                    }
                }
                if let ast::ExprData::Variable(b) = &base.content {
                    let index = match &index.content {
                        ast::ExprData::IntConst(i) => u32::try_from(*i).ok(),
                        ast::ExprData::UIntConst(u) => Some(*u),
                        _ => None,
                    };
                    self.uses.push(Use::Indexed {
                        name: b.0.to_string(),
                        index,
                        range: span(e),
                    });
                }
            }
            _ => {}
        }
        Visit::Children
    }
}

/// The 16-byte element type std140 gives an array element of type `t`
/// (a float, int or uint scalar or 2-vector): `vec4`, `ivec4`, `uvec4`, and
/// the swizzle that reads the original back (`.x`, `.xy`).
pub fn padded_element(t: &GlslType) -> Option<(&'static str, &'static str)> {
    let (scalar, swizzle) = match t {
        GlslType::Scalar { scalar } => (scalar, ".x"),
        GlslType::Vector { scalar, size: 2 } => (scalar, ".xy"),
        // A boolean array of any width: `uvec4` elements (std140 gives a
        // bool 4 bytes and each array element 16; WGSL has no bool in a
        // uniform buffer), each read compared with 0.
        GlslType::Vector {
            scalar: Scalar::Bool,
            size: 3,
        } => return Some(("uvec4", ".xyz")),
        GlslType::Vector {
            scalar: Scalar::Bool,
            size: 4,
        } => return Some(("uvec4", ".xyzw")),
        _ => return None,
    };
    if *scalar == Scalar::Bool {
        return Some(("uvec4", swizzle));
    }
    let ty = match scalar {
        Scalar::Float => "vec4",
        Scalar::Int => "ivec4",
        Scalar::Uint => "uvec4",
        _ => return None,
    };
    Some((ty, swizzle))
}

pub fn std140_member_errors(src: &SourceFile, m: &Member) -> Vec<Diagnostic> {
    let unsupported = |range: Range<usize>, what: String, hint: &str| {
        let d = Diagnostic::error(
            crate::diag::Code::PortUnsupported,
            what,
            Location::new(src, range),
        );
        vec![if hint.is_empty() {
            d
        } else {
            d.with_note(hint)
        }]
    };
    let mut out = Vec::new();
    let range = m.decl_range.clone();
    if m.qualifiers.iter().any(|q| q == "row_major") {
        out.extend(unsupported(
            range.clone(),
            format!(
                "`row_major` member `{}`: naga and WGSL only have column-major matrices",
                m.name
            ),
            "transpose it in the application and drop `row_major`",
        ));
    }
    let (base, arrayed) = match &m.ty {
        GlslType::Array { element, .. } => (element.as_ref(), true),
        t => (t, false),
    };
    match base {
        GlslType::Array { element, .. }
            if !matches!(
                **element,
                GlslType::Vector { size: 4, .. } | GlslType::Matrix { rows: 4, .. }
            ) =>
        {
            out.extend(unsupported(
                range,
                format!(
                    "member `{}` of type `{}`: an array of arrays, whose inner elements std140 \
                    pads to 16 bytes, which the port does not rewrite",
                    m.name, m.ty
                ),
                "flatten it into one array of `vec4` (same bytes) and index it `[i * M + j].x`",
            ))
        }
        // (A lone `mat2`/`matCx2` is ported as `vec4[C]` columns; see `rewrite`.)
        GlslType::Matrix { rows: 2, .. } if !arrayed => {}
        GlslType::Matrix {
            rows: 2, columns, ..
        } => {
            // Every column of every element: `mat2 m[2]` is four columns.
            let len = match &m.ty {
                GlslType::Array { len: Some(n), .. } => *n,
                _ => 1,
            };
            let hint = format!(
                "store it as `vec4` columns (`vec4 {}[{}]`) and rebuild the matrix in the shader",
                m.name,
                columns * len
            );
            out.extend(unsupported(
                range,
                format!(
                    "member `{}` of type `{}`: std140 pads each 2-row column to 16 bytes, \
                        which naga rejects and WGSL's `mat{{C}}x2` (8-byte columns) cannot \
                        express",
                    m.name, m.ty
                ),
                &hint,
            ))
        }
        // (`float[N]`, `int[N]`, `uint[N]`, `vec2[N]`... are ported as
        // `vec4[N]`, the same std140 bytes; see `rewrite`.)
        t if arrayed && padded_element(t).is_some() => {}
        GlslType::Scalar { .. } | GlslType::Vector { size: 2, .. } if arrayed => {
            out.extend(unsupported(
                range,
                format!(
                    "member `{}` of type `{}`: std140 gives each element a 16-byte stride, \
                    which a WGSL uniform array of `{}` cannot express",
                    m.name, m.ty, base
                ),
                if matches!(
                    base,
                    GlslType::Scalar {
                        scalar: Scalar::Bool
                    } | GlslType::Vector {
                        scalar: Scalar::Bool,
                        ..
                    }
                ) {
                    "declare it as `uvec4` elements (same bytes) and compare `.x` with 0u"
                } else {
                    "declare it as `vec4` elements (same bytes) and read `.x` / `.xy`"
                },
            ))
        }
        // (A lone `bool`/`bvecN` member is ported as `uint`/`uvecN`, the
        // same 4 bytes per component in std140; see `rewrite`.)
        GlslType::Scalar {
            scalar: Scalar::Double,
        }
        | GlslType::Vector {
            scalar: Scalar::Double,
            ..
        }
        | GlslType::Matrix {
            scalar: Scalar::Double,
            ..
        } => out.extend(unsupported(
            range,
            format!(
                "member `{}` of type `{}`: WGSL has no 64-bit floats",
                m.name, m.ty
            ),
            "",
        )),
        t if t.is_opaque() => out.extend(unsupported(
            range,
            format!(
                "opaque member `{}` in \
                a uniform block",
                m.name
            ),
            "",
        )),
        _ => {}
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A name just after a character of several bytes (found by the long
    /// fuzz run: `U+FFFD` before a syntax error) is read from that
    /// character's end, not from inside it.
    #[test]
    fn a_name_after_a_wide_character_is_read_whole() {
        for text in ["a \u{a9}b c", "x\u{fffd}gl_FogParameters y"] {
            let src = SourceFile::new("t.frag", text);
            let at = text.rfind(' ').unwrap();
            let d = builtin_struct_type(&src, at);
            assert_eq!(d.is_some(), text.contains("gl_Fog"), "{text}");
        }
    }
}
