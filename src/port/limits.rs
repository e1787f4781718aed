//! Size limits checked on the raw text before anything parses it: the
//! parsers and naga's front end recurse once per nesting level, operator or
//! `else if`, and overflow the stack (an abort, not an error) at a few
//! thousand. The limits sit far below that, at naga's own WGSL front end
//! limit (127 nested braces), whose round trip a deeper shader would fail
//! with a message about WGSL instead of its own line. WGSL nests each
//! `else if` link in the `else` before it, so links count as levels.

use std::ops::Range;

use super::scan::{Direction, Scanned};
use crate::diag::{Code, Diagnostic, Location};
use crate::source::SourceFile;
use crate::types::GlslType;
use crate::Stage;

/// Nested `(`, `[` and `{`, with each `else if` of the chains they hold:
/// one under WGSL's 127, for the braces WGSL puts around an `if` body that
/// has none.
pub const MAX_NESTING: usize = 126;
/// Binary operators, commas and assignments in one statement (a flat sum of
/// N terms is a tree N deep).
pub const MAX_OPERATORS: usize = 512;
/// `else if` links in one chain at the top of a function body (one level).
pub const MAX_ELSE_IF: usize = MAX_NESTING - 1;

fn too_deep(src: &SourceFile, at: usize, what: String) -> Diagnostic {
    Diagnostic::error(Code::PortLimit, what, Location::new(src, at..at + 1))
        .with_note("split the code into functions or shorter statements")
}

/// The first limit the text exceeds, at the token that exceeds it.
pub fn check(src: &SourceFile) -> Result<(), Diagnostic> {
    let b = src.text.as_bytes();
    let (mut depth, mut ops) = (0usize, 0usize);
    // The `else if` links of the chain open in each enclosing block.
    let mut chains: Vec<usize> = vec![0];
    let mut i = 0;
    let word_at = |i: usize, w: &[u8]| {
        b[i..].starts_with(w)
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'))
            && b.get(i + w.len())
                .is_none_or(|c| !(c.is_ascii_alphanumeric() || *c == b'_'))
    };
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                    i += 1;
                }
                i += 2;
                continue;
            }
            b'#' => {
                // A preprocessor line (continued with `\`).
                while i < b.len() && !(b[i] == b'\n' && b[i.saturating_sub(1)] != b'\\') {
                    i += 1;
                }
                continue;
            }
            b'(' | b'[' | b'{' => {
                depth += 1;
                // Braces count with the chains (WGSL's blocks), parentheses
                // and brackets alone.
                let blocks = chains.len() - 1 + usize::from(b[i] == b'{');
                if depth.max(blocks + chains.iter().sum::<usize>()) > MAX_NESTING {
                    return Err(too_deep(
                        src,
                        i,
                        format!("nested more than {MAX_NESTING} levels deep"),
                    ));
                }
                if b[i] == b'{' {
                    ops = 0;
                    chains.push(0);
                }
            }
            b')' | b']' | b'}' => {
                depth = depth.saturating_sub(1);
                if b[i] == b'}' {
                    ops = 0;
                    if chains.len() > 1 {
                        chains.pop();
                    }
                }
            }
            b';' => {
                ops = 0;
            }
            b'+' | b'-' | b'*' | b'/' | b'%' | b'<' | b'>' | b'=' | b'&' | b'|' | b'^' | b'?'
            | b',' => {
                // A run of operator characters is one operator (`+=`, `<<`).
                let start = i;
                while i + 1 < b.len() && b"+-*/%<>=&|^!".contains(&b[i + 1]) {
                    i += 1;
                }
                ops += 1;
                if ops > MAX_OPERATORS {
                    return Err(too_deep(
                        src,
                        start,
                        format!("more than {MAX_OPERATORS} operators in one statement"),
                    ));
                }
            }
            _ if word_at(i, b"else") => {
                let mut j = i + 4;
                while j < b.len() && b[j].is_ascii_whitespace() {
                    j += 1;
                }
                let chain = chains.last_mut().expect("the outermost level stays");
                if word_at(j, b"if") {
                    *chain += 1;
                    let links = *chain;
                    if chains.len() - 1 + chains.iter().sum::<usize>() > MAX_NESTING {
                        return Err(too_deep(
                            src,
                            i,
                            format!(
                                "nested more than {MAX_NESTING} levels deep with this chain's \
                                 {links} `else if` (WGSL nests each in the one before)"
                            ),
                        ));
                    }
                    // Past the `if`: it continues the chain.
                    i = j + 2;
                } else {
                    *chain = 0;
                    i += 4;
                }
                continue;
            }
            // An `if` that follows no `else` starts a chain of its own.
            _ if word_at(i, b"if") => {
                *chains.last_mut().expect("the outermost level stays") = 0;
                i += 2;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    Ok(())
}

/// What WebGPU gives every device (`wgpu::Limits::default()`), the most a
/// ported shader may use: past it wgpu refuses the pipeline, and naga's
/// GLSL front end, which revisits every global at each declaration, takes
/// seconds per thousand globals before anyone says so.
const TEXTURES_PER_STAGE: u64 = 16;
const VERTEX_ATTRIBUTES: u64 = 16;
const INTER_STAGE_VARIABLES: u64 = 16;
const COLOR_TARGETS: u64 = 8;

/// The locations a stage variable of this type takes: one per array
/// element and matrix column.
fn slots(ty: &GlslType) -> u64 {
    match ty {
        GlslType::Array {
            element,
            len: Some(n),
        } => u64::from(*n).saturating_mul(slots(element)),
        GlslType::Matrix { columns, .. } => u64::from(*columns),
        GlslType::Struct { fields, .. } => fields.iter().map(|(_, t)| slots(t)).sum(),
        _ => 1,
    }
}

/// An error at the first declaration whose running total passes `limit`.
fn over(
    src: &SourceFile,
    items: impl Iterator<Item = (u64, Range<usize>)>,
    limit: u64,
    what: &str,
) -> Option<Diagnostic> {
    let mut total = 0u64;
    for (n, range) in items {
        total = total.saturating_add(n);
        if total > limit {
            return Some(
                Diagnostic::error(
                    Code::PortLimit,
                    format!("this declaration brings the stage to {total} {what}: WebGPU allows {limit}"),
                    Location::new(src, range),
                )
                .with_note("every WebGPU device offers this many; wgpu refuses a pipeline with more"),
            );
        }
    }
    None
}

/// The stage's textures and stage variables against WebGPU's limits.
pub fn resources(s: &Scanned, stage: Stage, src: &SourceFile) -> Vec<Diagnostic> {
    let textures = s
        .samplers
        .iter()
        .map(|d| (d.array.map_or(1, u64::from), d.range.clone()));
    let mut out: Vec<Diagnostic> = over(
        src,
        textures,
        TEXTURES_PER_STAGE,
        "sampled textures (`maxSampledTexturesPerShaderStage`)",
    )
    .into_iter()
    .collect();
    for dir in [Direction::In, Direction::Out] {
        let (limit, what) = match (stage, dir) {
            (Stage::Vertex, Direction::In) => (
                VERTEX_ATTRIBUTES,
                "vertex attribute locations (`maxVertexAttributes`)",
            ),
            (Stage::Fragment, Direction::Out) => {
                (COLOR_TARGETS, "colour targets (`maxColorAttachments`)")
            }
            _ => (
                INTER_STAGE_VARIABLES,
                "inter-stage locations (`maxInterStageShaderVariables`)",
            ),
        };
        let vars = s
            .io_vars
            .iter()
            .filter(|v| v.direction == dir)
            .map(|v| (slots(&v.ty), v.range.clone()));
        let blocks = s
            .io_blocks
            .iter()
            .filter(|b| b.direction == dir && !b.name.starts_with("gl_"))
            .map(|b| {
                (
                    b.members.iter().map(|m| slots(&m.ty)).sum(),
                    b.range.clone(),
                )
            });
        out.extend(over(src, vars.chain(blocks), limit, what));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn src(body: &str) -> SourceFile {
        SourceFile::new(
            "t.frag",
            format!("#version 450\nvoid main() {{\n{body}\n}}\n"),
        )
    }

    #[test]
    fn just_under_passes_and_just_over_fails_at_its_line() {
        let nest = |n: usize| format!("{}x = 1.0;{}", "{".repeat(n), "}".repeat(n));
        assert!(check(&src(&nest(MAX_NESTING - 1))).is_ok());
        let e = check(&src(&nest(MAX_NESTING))).unwrap_err();
        assert_eq!(e.location.line, 3);
        let sum = |n: usize| format!("x = {};", vec!["y"; n].join(" + "));
        // `=` and n - 1 `+`.
        assert!(check(&src(&sum(MAX_OPERATORS))).is_ok());
        assert!(check(&src(&sum(MAX_OPERATORS + 1))).is_err());
        let ifs = |n: usize| {
            (0..=n)
                .map(|k| format!("if (a) b = {k};"))
                .collect::<Vec<_>>()
                .join(" else ")
        };
        assert!(check(&src(&ifs(MAX_ELSE_IF))).is_ok());
        assert!(check(&src(&ifs(MAX_ELSE_IF + 1))).is_err());
        // Separate chains do not add up.
        let many: Vec<String> = (0..300)
            .map(|k| format!("if (a) b = {k}; else if (c) b = 0;"))
            .collect();
        assert!(check(&src(&many.join("\n"))).is_ok());
        // A chain inside blocks adds their levels: 1 + 60 + 65 is 126.
        let inside = |n: usize| format!("{}{}{}", "{".repeat(60), ifs(n), "}".repeat(60));
        assert!(check(&src(&inside(65))).is_ok());
        assert!(check(&src(&inside(66))).is_err());
        // Comments and preprocessor lines do not count.
        assert!(check(&src(&format!("// {}\nx = 1.0;", "(".repeat(1000)))).is_ok());
    }
}
