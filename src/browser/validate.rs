//! Tint's messages about a translation as diagnostics: at the GLSL
//! declaration (the function or block) the WGSL line belongs to, with
//! Tint's own line and excerpt.

use std::path::Path;

use crate::diag::{Code, Diagnostic, Location, Severity};
use crate::port::Ported;
use crate::translate::{declaration_in, Declaration};

use super::{Adapter, Kind, Message};

/// Tint's messages about `wgsl` (the translation of `ported`, read from
/// `file`) as diagnostics: each error or warning one, the information
/// after it (where a non-uniform value comes from) its notes.
pub fn diagnostics(
    ported: Option<&Ported>,
    wgsl: &str,
    file: &Path,
    messages: &[Message],
    adapter: &Adapter,
) -> Vec<Diagnostic> {
    let mut out: Vec<Diagnostic> = Vec::new();
    for m in messages {
        let at = format!(
            "WGSL {}:{}: {}{}",
            m.line,
            m.column,
            m.message,
            excerpt(wgsl, m.line)
        );
        let (severity, code) = match m.kind {
            Kind::Error => (Severity::Error, Code::BrowserRejects),
            Kind::Warning => (Severity::Warning, Code::BrowserWarns),
            Kind::Info => {
                if let Some(last) = out.pop() {
                    out.push(last.with_note(at));
                }
                continue;
            }
        };
        let at_byte = offset(wgsl, m.line, m.column);
        let location = ported
            .and_then(|p| {
                call_location(p, wgsl, at_byte)
                    .or_else(|| crate::translate::declaration_of(p, wgsl, at_byte))
            })
            .unwrap_or_else(|| Location::file(file.display().to_string()));
        let what = if severity == Severity::Error {
            "rejects"
        } else {
            "warns about"
        };
        out.push(
            Diagnostic::new(
                severity,
                code,
                format!(
                    "the browser's WebGPU (Tint in {}, {} {}) {what} the emitted WGSL: {}",
                    adapter.browser, adapter.vendor, adapter.architecture, m.message
                ),
                location,
            )
            .with_note(at),
        );
    }
    out
}

/// The byte offset of a 1-based line and column (in UTF-16 units, as the
/// browser counts; the WGSL naga writes is ASCII).
fn offset(text: &str, line: u32, column: u32) -> usize {
    let start: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1) as usize)
        .map(str::len)
        .sum();
    (start + column.saturating_sub(1) as usize).min(text.len())
}

fn excerpt(text: &str, line: u32) -> String {
    text.lines()
        .nth(line.saturating_sub(1) as usize)
        .map(|l| format!("\n    {}", l.trim()))
        .unwrap_or_default()
}

/// The kinds of call a uniformity message is about, by their names in
/// WGSL and in GLSL: counted in the same order in both, the k-th of one is
/// the k-th of the other.
#[derive(Clone, Copy)]
enum Calls {
    /// Texture sampling (naga writes each GLSL `texture*` call as one
    /// `textureSample*` or `textureGather*`).
    Sample,
    /// Derivatives (`dFdx` is `dpdx`, `fwidth` is `fwidth`).
    Derivative,
}

impl Calls {
    fn at(wgsl: &str) -> Option<Calls> {
        let name: String = wgsl
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if Calls::Sample.wgsl(&name) {
            Some(Calls::Sample)
        } else if Calls::Derivative.wgsl(&name) {
            Some(Calls::Derivative)
        } else {
            None
        }
    }

    fn wgsl(self, name: &str) -> bool {
        match self {
            Calls::Sample => name.starts_with("textureSample") || name.starts_with("textureGather"),
            Calls::Derivative => ["dpdx", "dpdy", "fwidth"]
                .iter()
                .any(|p| name.starts_with(p)),
        }
    }

    fn glsl(self, name: &str) -> bool {
        match self {
            Calls::Sample => {
                (name.starts_with("texture")
                    && !name.starts_with("textureSize")
                    && !name.starts_with("textureQuery"))
                    || name.starts_with("shadow")
            }
            Calls::Derivative => ["dFdx", "dFdy", "fwidth"]
                .iter()
                .any(|p| name.starts_with(p)),
        }
    }
}

/// The GLSL call a message at WGSL byte `at` is about, where the message
/// points at a sampling or derivative call and the WGSL function and its
/// GLSL function have as many calls of that kind (else `None`: the
/// function is the place).
fn call_location(p: &Ported, wgsl: &str, at: usize) -> Option<Location> {
    let kind = Calls::at(wgsl.get(at..)?)?;
    let Declaration::Function(name) = declaration_in(p, wgsl, at)? else {
        return None;
    };
    let start = wgsl[..at].rfind("\nfn ").map_or(0, |i| i + 1);
    let end = wgsl[at..].find("\n}").map_or(wgsl.len(), |i| at + i);
    let in_wgsl = calls(&wgsl[start..end], |n| kind.wgsl(n));
    let k = in_wgsl.iter().position(|c| start + c.0 == at)?;
    let text = blank_comments(&p.source.text);
    let open = name.end + text[name.end..].find('{')?;
    let close = open + matching_brace(&text[open..])?;
    let in_glsl = calls(&text[open..close], |n| kind.glsl(n));
    if in_glsl.len() != in_wgsl.len() {
        return None;
    }
    let (c, len) = in_glsl[k];
    Some(Location::new(&p.source, open + c..open + c + len))
}

/// Each call of a name `is` accepts in `text`: its offset and length.
fn calls(text: &str, is: impl Fn(&str) -> bool) -> Vec<(usize, usize)> {
    let word = |c: char| c.is_alphanumeric() || c == '_';
    let mut out = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let rest = &text[i..];
        let Some(c) = rest.chars().next() else { break };
        if !word(c) {
            i += c.len_utf8();
            continue;
        }
        let len = rest.find(|c: char| !word(c)).unwrap_or(rest.len());
        let name = &rest[..len];
        if is(name) && rest[len..].trim_start().starts_with('(') {
            out.push((i, len));
        }
        i += len;
    }
    out
}

/// The offset of the brace that closes the one `text` opens with.
fn matching_brace(text: &str) -> Option<usize> {
    let mut depth = 0usize;
    for (i, b) in text.bytes().enumerate() {
        match b {
            b'{' => depth += 1,
            b'}' => {
                depth = depth.checked_sub(1)?;
                if depth == 0 {
                    return Some(i);
                }
            }
            _ => {}
        }
    }
    None
}

/// `text` with its comments blanked (offsets kept), so that a call named
/// in a comment is not counted.
fn blank_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find('/') {
        out.push_str(&rest[..i]);
        let tail = &rest[i..];
        let end = if tail.starts_with("//") {
            tail.find('\n').unwrap_or(tail.len())
        } else if let Some(body) = tail.strip_prefix("/*") {
            body.find("*/").map_or(tail.len(), |j| j + 4)
        } else {
            out.push('/');
            rest = &tail[1..];
            continue;
        };
        out.extend(
            tail[..end]
                .chars()
                .map(|c| if c == '\n' { '\n' } else { ' ' }),
        );
        // (Blanked by characters: a multi-byte one keeps its width.)
        let blanked: usize = tail[..end].chars().map(|c| c.len_utf8() - 1).sum();
        out.extend(std::iter::repeat_n(' ', blanked));
        rest = &tail[end..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_are_blanked_with_their_widths() {
        let t = "a // texture(x) é\nb /* dFdx(y) */ c";
        let b = blank_comments(t);
        assert_eq!(b.len(), t.len());
        assert_eq!(b.find('b'), t.find('b'));
        assert_eq!(b.find('c'), t.find(" c").map(|i| i + 1));
        assert!(!b.contains("texture") && !b.contains("dFdx"));
    }

    #[test]
    fn calls_are_found_by_name_before_a_parenthesis() {
        let c = calls(
            "texture (a); textureSize(b); mytexture(c); texture2D(d)",
            |n| Calls::Sample.glsl(n),
        );
        assert_eq!(c.iter().map(|x| x.0).collect::<Vec<_>>(), [0, 43]);
    }
}
