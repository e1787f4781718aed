//! Translation with naga: GLSL 450 (from the port) to naga IR, validated with
//! every check, then WGSL and SPIR-V. The emitted WGSL is parsed again by
//! naga's WGSL front end and validated: a translation that does not round
//! trip is a failure, not an output.
//!
//! naga reports errors against the ported text; every span is mapped back
//! through the port's source map to the line the user wrote.

use std::error::Error as _;

use naga::valid::{Capabilities, ModuleInfo, ValidationFlags, Validator};

use crate::diag::{Diagnostic, Location};
use crate::port::Ported;

/// What naga made of one ported shader.
#[derive(Debug, Clone)]
pub struct Translation {
    pub module: naga::Module,
    pub info: ModuleInfo,
    pub wgsl: String,
    /// The emitted WGSL as naga's WGSL front end reads it back: what
    /// `layout` checks bindings and locations on.
    pub wgsl_module: naga::Module,
    pub spirv: Vec<u32>,
}

/// The entry point name naga's GLSL front end gives `main`.
pub const ENTRY_POINT: &str = "main";

pub fn validator() -> Validator {
    Validator::new(ValidationFlags::all(), Capabilities::default())
}

/// Parses and validates the ported GLSL, then writes WGSL and SPIR-V.
pub fn translate(p: &Ported) -> Result<Translation, Vec<Diagnostic>> {
    let (mut module, info) = to_ir(p)?;
    bind_deep_expressions(&mut module);
    let wgsl =
        naga::back::wgsl::write_string(&module, &info, naga::back::wgsl::WriterFlags::empty())
            .map_err(|e| {
                let at = writer_error_location(p, &module, &e);
                vec![Diagnostic::error(
                    crate::diag::Code::NagaWgslOut,
                    format!("WGSL writer failed: {e}"),
                    at,
                )]
            })?;
    let wgsl_module = check_round_trip(p, &wgsl)?;
    let spirv = to_spirv(p, &module, &info)?;
    Ok(Translation {
        module,
        info,
        wgsl,
        wgsl_module,
        spirv,
    })
}

/// How deeply the WGSL writer may nest one expression. naga's WGSL front
/// end stops at 200 levels of expressions and statements together (its
/// `Parser recursion limit`), and the port lets statements nest 128 deep
/// ([`crate::port::limits::MAX_NESTING`]), so an expression nests at most
/// this deep, whatever the GLSL did (a sum of 200 terms is 200 levels).
pub const MAX_EXPRESSION_DEPTH: usize = 48;

/// Names every expression that would nest deeper than
/// [`MAX_EXPRESSION_DEPTH`], so that the WGSL writer binds it with `let`
/// and the expressions above it start counting again: the same values in
/// the same order of evaluation, only spelled in steps.
fn bind_deep_expressions(module: &mut naga::Module) {
    let mut functions: Vec<&mut naga::Function> =
        module.functions.iter_mut().map(|(_, f)| f).collect();
    functions.extend(module.entry_points.iter_mut().map(|e| &mut e.function));
    for f in functions {
        let mut emitted = vec![false; f.expressions.len()];
        mark_emitted(&f.body, &mut emitted);
        let mut depth = vec![0usize; f.expressions.len()];
        for (h, e) in f.expressions.iter() {
            let i = h.index();
            let d = 1 + operands(e)
                .into_iter()
                .map(|o| depth.get(o.index()).copied().unwrap_or(0))
                .max()
                .unwrap_or(0);
            // A named expression is written as its name where it is used.
            if d > MAX_EXPRESSION_DEPTH && emitted[i] {
                f.named_expressions
                    .entry(h)
                    .or_insert_with(|| format!("_step{i}"));
            }
            let bound = emitted[i] && f.named_expressions.contains_key(&h);
            depth[i] = if bound { 0 } else { d };
        }
    }
}

/// Which expressions a block's `Emit` statements emit (only those can be
/// bound with `let`).
fn mark_emitted(block: &naga::Block, out: &mut [bool]) {
    use naga::Statement as S;
    for s in block.iter() {
        match s {
            S::Emit(range) => {
                for h in range.clone() {
                    out[h.index()] = true;
                }
            }
            S::Block(b) => mark_emitted(b, out),
            S::If { accept, reject, .. } => {
                mark_emitted(accept, out);
                mark_emitted(reject, out);
            }
            S::Switch { cases, .. } => cases.iter().for_each(|c| mark_emitted(&c.body, out)),
            S::Loop {
                body, continuing, ..
            } => {
                mark_emitted(body, out);
                mark_emitted(continuing, out);
            }
            _ => {}
        }
    }
}

/// The operands an expression writes out inline (those that nest).
fn operands(e: &naga::Expression) -> Vec<naga::Handle<naga::Expression>> {
    use naga::Expression as E;
    match e {
        E::Binary { left, right, .. } => vec![*left, *right],
        E::Unary { expr, .. }
        | E::As { expr, .. }
        | E::Derivative { expr, .. }
        | E::Splat { value: expr, .. }
        | E::Swizzle { vector: expr, .. }
        | E::Load { pointer: expr }
        | E::AccessIndex { base: expr, .. }
        | E::Relational { argument: expr, .. } => vec![*expr],
        E::Access { base, index } => vec![*base, *index],
        E::Select {
            condition,
            accept,
            reject,
        } => vec![*condition, *accept, *reject],
        E::Math {
            arg,
            arg1,
            arg2,
            arg3,
            ..
        } => [Some(*arg), *arg1, *arg2, *arg3]
            .into_iter()
            .flatten()
            .collect(),
        E::Compose { components, .. } => components.clone(),
        _ => Vec::new(),
    }
}

/// naga IR of the ported GLSL, validated.
pub fn to_ir(p: &Ported) -> Result<(naga::Module, ModuleInfo), Vec<Diagnostic>> {
    let module = parse(p)?;
    let info = validator()
        .validate(&module)
        .map_err(|e| vec![validation_diagnostic(p, &e)])?;
    Ok((module, info))
}

/// naga IR of the ported GLSL, before validation.
/// Stack for naga's GLSL front end, which recurses once per nesting level
/// and operator: the port's limits keep a shader well inside it.
const PARSER_STACK: usize = 64 << 20;

pub fn parse(p: &Ported) -> Result<naga::Module, Vec<Diagnostic>> {
    let opts = naga::front::glsl::Options::from(p.stage.naga());
    let parsed = std::thread::scope(|s| {
        std::thread::Builder::new()
            .name("naga-glsl".into())
            .stack_size(PARSER_STACK)
            .spawn_scoped(s, || {
                naga::front::glsl::Frontend::default().parse(&opts, &p.text)
            })
            .map(|h| h.join())
    });
    let parsed = match parsed {
        Ok(Ok(r)) => r,
        _ => {
            return Err(vec![whole_file(
                p,
                crate::diag::Code::NagaGlsl,
                "naga's GLSL front end could not run (no thread, or it panicked)".into(),
            )])
        }
    };
    parsed.map_err(|e| {
        e.errors
            .iter()
            .map(|err| {
                let loc = match err.meta.to_range() {
                    Some(r) => p.original_location(r),
                    None => Location::file(p.source.name()),
                };
                Diagnostic::error(crate::diag::Code::NagaGlsl, err.kind.to_string(), loc)
            })
            .collect::<Vec<_>>()
    })
}

fn validation_diagnostic(
    p: &Ported,
    e: &naga::WithSpan<naga::valid::ValidationError>,
) -> Diagnostic {
    let spans: Vec<_> = e
        .spans()
        .filter_map(|(s, label)| Some((s.to_range()?, label.clone())))
        .collect();
    // The innermost span names the offending expression; naga lists the
    // enclosing function first.
    let (primary, label) = spans.last().cloned().unwrap_or((0..0, String::new()));
    let loc = if spans.is_empty() {
        Location::file(p.source.name())
    } else {
        p.original_location(primary)
    };
    // naga nests errors from the function down to the expression: the
    // innermost one says what is wrong, the outer ones say where.
    let mut chain = vec![e.as_inner().to_string()];
    let mut source = e.as_inner().source();
    while let Some(s) = source {
        chain.push(s.to_string());
        source = s.source();
    }
    let message = plain_words(chain.last().expect("chain starts non-empty"));
    let mut d = Diagnostic::error(crate::diag::Code::NagaValidation, message, loc);
    if !label.starts_with("naga::") {
        d = d.with_label(label);
    }
    // The outer errors only say where ("Expression [37] is invalid",
    // "Function [0] 'main' is invalid"): the function's name is kept.
    for outer in chain[..chain.len() - 1].iter().rev() {
        let words = plain_words(outer);
        if words == "An expression is invalid" {
            continue;
        }
        d = d.with_note(match words.strip_prefix("A function '") {
            Some(rest) => format!("in function `{}`", rest.trim_end_matches("' is invalid")),
            None => words,
        });
    }
    d
}

/// A naga message in the user's terms: its IR types as GLSL names, and
/// its arena handles (`[9]`, an index into naga's IR that names nothing the
/// user wrote) left out, since the location already points at the
/// construct.
pub fn plain_words(msg: &str) -> String {
    let msg = pretty_types(msg);
    if let Some(m) = operator_words(&msg) {
        return m;
    }
    // "Accessing index 8 is out of [9] bounds": [9] is the array.
    if let Some(rest) = msg.strip_prefix("Accessing index ") {
        if let Some((index, _)) = rest.split_once(" is out of [") {
            return format!("index {index} is out of the array's bounds");
        }
    }
    let mut out = String::with_capacity(msg.len());
    let mut rest = msg.as_str();
    while let Some(i) = rest.find('[') {
        let (before, from) = rest.split_at(i);
        let digits = from[1..].chars().take_while(char::is_ascii_digit).count();
        let handle =
            digits > 0 && from[1 + digits..].starts_with(']') && !before.ends_with("Argument ");
        if !handle {
            out.push_str(before);
            out.push('[');
            rest = &from[1..];
            continue;
        }
        let before = before.trim_end();
        let article = |w: &str| match w.chars().next() {
            Some(c) if c.is_uppercase() => "A",
            _ => "a",
        };
        // "Expression [5] produced" -> "An expression produced".
        match before.rsplit_once(' ').map_or(before, |(_, w)| w) {
            w @ ("Expression" | "expression") => {
                out.push_str(&before[..before.len() - w.len()]);
                out.push_str(if w.starts_with('E') {
                    "An expression"
                } else {
                    "an expression"
                });
            }
            w @ ("Type" | "type" | "Function" | "function" | "Constant" | "constant") => {
                out.push_str(&before[..before.len() - w.len()]);
                out.push_str(&format!("{} {}", article(w), w.to_lowercase()));
            }
            _ => {
                out.push_str(before);
                out.push_str(" an expression");
            }
        }
        rest = &from[2 + digits..];
    }
    out.push_str(rest);
    out
}

/// "Operation Multiply can't work with [34] (of type mat3) and [36] (of
/// type vec4)" as GLSL says it: no operation `*` takes a `mat3` and a
/// `vec4`.
fn operator_words(msg: &str) -> Option<String> {
    let rest = msg.strip_prefix("Operation ")?;
    let (op, rest) = rest.split_once(" can't work with ")?;
    let glsl = match op {
        "Add" => "+",
        "Subtract" => "-",
        "Multiply" => "*",
        "Divide" => "/",
        "Modulo" => "%",
        "Equal" => "==",
        "NotEqual" => "!=",
        "Less" => "<",
        "LessEqual" => "<=",
        "Greater" => ">",
        "GreaterEqual" => ">=",
        "And" => "&",
        "ExclusiveOr" => "^",
        "InclusiveOr" => "|",
        "LogicalAnd" => "&&",
        "LogicalOr" => "||",
        "ShiftLeft" => "<<",
        "ShiftRight" => ">>",
        _ => return None,
    };
    let types: Vec<&str> = rest
        .split("(of type ")
        .skip(1)
        .filter_map(|t| t.split_once(')').map(|(t, _)| t))
        .collect();
    match types.as_slice() {
        [a, b] => Some(format!("no operation `{glsl}` takes a `{a}` and a `{b}`")),
        _ => None,
    }
}

/// Rewrites naga's debug spelling of IR types (`Matrix { columns: Tri, rows:
/// Tri, scalar: Scalar { kind: Float, width: 4 } }`) as GLSL type names.
pub fn pretty_types(msg: &str) -> String {
    let dim = |s: &str| match s {
        "Bi" => "2",
        "Tri" => "3",
        "Quad" => "4",
        _ => "?",
    };
    let prefix = |kind: &str| match kind {
        "Sint" => "i",
        "Uint" => "u",
        "Bool" => "b",
        _ => "",
    };
    let scalar = |kind: &str| match kind {
        "Sint" => "int",
        "Uint" => "uint",
        "Bool" => "bool",
        _ => "float",
    };
    let mut out = msg.to_string();
    for kind in ["Float", "Sint", "Uint", "Bool"] {
        for w in ["4", "8", "1"] {
            let sc = format!("Scalar {{ kind: {kind}, width: {w} }}");
            for c in ["Bi", "Tri", "Quad"] {
                for r in ["Bi", "Tri", "Quad"] {
                    let m = format!("Matrix {{ columns: {c}, rows: {r}, scalar: {sc} }}");
                    let name = if c == r {
                        format!("mat{}", dim(c))
                    } else {
                        format!("mat{}x{}", dim(c), dim(r))
                    };
                    out = out.replace(&m, &name);
                }
                let v = format!("Vector {{ size: {c}, scalar: {sc} }}");
                out = out.replace(&v, &format!("{}vec{}", prefix(kind), dim(c)));
            }
            out = out.replace(&format!("Scalar({sc})"), scalar(kind));
        }
    }
    out
}

/// Where in the original source the construct is that naga's WGSL writer
/// could not write: the first expression (or global) of the IR that is
/// what the error names, mapped back through the port's source map. The
/// writer's error carries no span of its own.
fn writer_error_location(p: &Ported, m: &naga::Module, e: &naga::back::wgsl::Error) -> Location {
    use naga::back::wgsl::Error as W;
    let is: Box<dyn Fn(&naga::Expression) -> bool> = match e {
        W::UnsupportedRelationalFunction(f) => {
            let f = *f;
            Box::new(move |x| matches!(x, naga::Expression::Relational { fun, .. } if *fun == f))
        }
        W::Unsupported { value, .. } => {
            let value = value.clone();
            Box::new(move |x| format!("{x:?}").contains(&value))
        }
        _ => return Location::file(p.source.name()),
    };
    let functions = m
        .functions
        .iter()
        .map(|(_, f)| f)
        .chain(m.entry_points.iter().map(|e| &e.function));
    let in_functions = functions.flat_map(|f| {
        f.expressions
            .iter()
            .filter(|(_, x)| is(x))
            .map(move |(h, _)| expression_span(f, h))
    });
    let globals = m.global_variables.iter().filter_map(|(h, g)| {
        let hit = matches!(e, W::Unsupported { value, .. } if format!("{g:?}").contains(value));
        hit.then(|| m.global_variables.get_span(h))
    });
    in_functions
        .chain(globals)
        .find_map(|s| s.to_range())
        .map(|r| p.original_location(r))
        .unwrap_or_else(|| Location::file(p.source.name()))
}

/// An expression's span, or, where naga's GLSL front end gave it none (a
/// built-in function's call), the span its operands cover.
fn expression_span(f: &naga::Function, h: naga::Handle<naga::Expression>) -> naga::Span {
    let own = f.expressions.get_span(h);
    if own.is_defined() {
        return own;
    }
    operands(&f.expressions[h])
        .into_iter()
        .map(|o| expression_span(f, o))
        .filter(naga::Span::is_defined)
        .reduce(|a, b| a.until(&b))
        .unwrap_or_default()
}

fn whole_file(p: &Ported, code: crate::diag::Code, msg: String) -> Diagnostic {
    Diagnostic::error(code, msg, Location::file(p.source.name()))
}

/// The WGSL must mean something to naga's own WGSL front end and validator.
/// A failure is reported at the GLSL declaration the failing WGSL came from
/// (a block's struct, a function), with the WGSL excerpt as a note.
fn check_round_trip(p: &Ported, wgsl: &str) -> Result<naga::Module, Vec<Diagnostic>> {
    let at = |range: Option<std::ops::Range<usize>>, what: &str, note: String| {
        let location = range
            .and_then(|r| declaration_of(p, wgsl, r.start))
            .unwrap_or_else(|| Location::file(p.source.name()));
        vec![Diagnostic::error(
            crate::diag::Code::NagaWgslRoundtrip,
            format!("the emitted WGSL does not {what}"),
            location,
        )
        .with_note(note)]
    };
    let module = naga::front::wgsl::parse_str(wgsl).map_err(|e| {
        let range = e.labels().next().and_then(|(s, _)| s.to_range());
        at(range, "parse", e.emit_to_string(wgsl))
    })?;
    validator().validate(&module).map_err(|e| {
        let range = e.spans().next().and_then(|(s, _)| s.to_range());
        at(range, "validate", e.emit_to_string(wgsl))
    })?;
    Ok(module)
}

/// The GLSL declaration a byte of the emitted WGSL belongs to: the item
/// (`struct NAME`, `fn NAME`) it lies in, found by name in the original
/// (naga names the GLSL `main` `main_1`).
pub fn declaration_of(p: &Ported, wgsl: &str, offset: usize) -> Option<Location> {
    match declaration_in(p, wgsl, offset)? {
        Declaration::Block(l) => Some(l),
        Declaration::Struct(r) | Declaration::Function(r) => Some(Location::new(&p.source, r)),
    }
}

/// Where a WGSL item's GLSL declaration is.
pub enum Declaration {
    /// A uniform block, at its location.
    Block(Location),
    /// A struct's `struct NAME`, as a range of the original text.
    Struct(std::ops::Range<usize>),
    /// A function's name, as a range of the original text.
    Function(std::ops::Range<usize>),
}

/// [`declaration_of`], as where in the original text it is.
pub fn declaration_in(p: &Ported, wgsl: &str, offset: usize) -> Option<Declaration> {
    let before = wgsl.get(..offset.min(wgsl.len()))?;
    let item = before
        .rmatch_indices('\n')
        .map(|(i, _)| &wgsl[i + 1..])
        .chain(std::iter::once(wgsl))
        .find_map(|line| {
            let line = line.lines().next().unwrap_or("");
            let name = |kw: &str| {
                line.strip_prefix(kw).map(|rest| {
                    rest.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                        .next()
                        .unwrap_or("")
                        .to_string()
                })
            };
            name("struct ")
                .map(|n| (true, n))
                .or_else(|| name("fn ").map(|n| (false, n)))
        })?;
    let (is_struct, name) = item;
    let text = &p.source.text;
    if is_struct {
        if let Some(b) = p.blocks.iter().find(|b| b.id.name == name) {
            return Some(Declaration::Block(b.location.clone()));
        }
        let decl = format!("struct {name}");
        return text
            .find(&decl)
            .map(|i| Declaration::Struct(i..i + decl.len()));
    }
    // A function definition: its name after a type, before `(`.
    let glsl_name = name.strip_suffix("_1").unwrap_or(&name);
    let word = |c: char| c.is_alphanumeric() || c == '_';
    let (i, _) = text.match_indices(glsl_name).find(|(i, _)| {
        let after = text[i + glsl_name.len()..].trim_start();
        let before = text[..*i].trim_end();
        !text[..*i].ends_with(word) && after.starts_with('(') && before.ends_with(word)
    })?;
    Some(Declaration::Function(i..i + glsl_name.len()))
}

/// SPIR-V for Vulkan. naga's default options flip Y
/// (`ADJUST_COORDINATE_SPACE`), so that a GL-style projection gives the same
/// image under Vulkan's downward Y; wgpu's own path does not use this output.
fn to_spirv(
    p: &Ported,
    module: &naga::Module,
    info: &ModuleInfo,
) -> Result<Vec<u32>, Vec<Diagnostic>> {
    let options = naga::back::spv::Options::default();
    let pipeline = naga::back::spv::PipelineOptions {
        shader_stage: p.stage.naga(),
        entry_point: ENTRY_POINT.to_string(),
    };
    naga::back::spv::write_vec(module, info, &options, Some(&pipeline)).map_err(|e| {
        vec![whole_file(
            p,
            crate::diag::Code::NagaSpvOut,
            format!("SPIR-V writer failed: {e}"),
        )]
    })
}

/// SPIR-V words as the bytes of a `.spv` file (little-endian).
pub fn spirv_bytes(words: &[u32]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}

#[cfg(test)]
mod tests {
    use super::plain_words;

    #[test]
    fn naga_s_handles_never_reach_the_user() {
        for (naga, plain) in [
            (
                "Accessing index 8 is out of [9] bounds",
                "index 8 is out of the array's bounds",
            ),
            (
                "Expression [5] produced non-uniform result, and control flow depends on it",
                "An expression produced non-uniform result, and control flow depends on it",
            ),
            (
                "Composing of type [3] can't be done",
                "Composing of a type can't be done",
            ),
            (
                "Argument [1] to Min as expression [7] has an invalid type.",
                "Argument [1] to Min as an expression has an invalid type.",
            ),
            (
                "Loading of [4] can't be done",
                "Loading of an expression can't be done",
            ),
            ("a[i] is fine", "a[i] is fine"),
            (
                "Operation Multiply can't work with [34] (of type mat3) and [36] (of type vec4)",
                "no operation `*` takes a `mat3` and a `vec4`",
            ),
        ] {
            assert_eq!(plain_words(naga), plain);
        }
    }
}
