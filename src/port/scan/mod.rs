//! Reads a legacy GLSL syntax tree into plain declarations the port can rewrite.
//!
//! Nothing here edits text: the scan only records what is declared where
//! (with byte ranges of the original source) and what cannot be ported.

mod declarations;
mod scanner;
mod std140;
mod types;

use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;

use glsl_lang::ast::{self, NodeContent};
use glsl_lang::visitor::{Host, Visit, Visitor};

use crate::diag::{Diagnostic, Location};
use crate::source::SourceFile;
use crate::types::{GlslType, Scalar};
use crate::Stage;
pub use std140::{padded_element, std140_member_errors};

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
    /// A fragment shader's samples and derivatives in non-uniform control
    /// flow.
    pub nonuniform: super::uniformity::NonUniform,
}

/// The names a fragment shader reads its inputs by: its input variables,
/// and its input blocks' instances (or, without one, their members).
fn fragment_inputs(s: &Scanned) -> BTreeSet<String> {
    let vars = s.io_vars.iter().filter(|v| v.direction == Direction::In);
    let mut names: BTreeSet<String> = vars.map(|v| v.name.clone()).collect();
    for b in s.io_blocks.iter().filter(|b| b.direction == Direction::In) {
        match &b.instance {
            Some(i) => {
                names.insert(i.clone());
            }
            None => names.extend(b.members.iter().map(|m| m.name.clone())),
        }
    }
    names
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
    if stage == Stage::Fragment {
        s.out.nonuniform = super::uniformity::analyse(&tu, &fragment_inputs(&s.out));
    }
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
