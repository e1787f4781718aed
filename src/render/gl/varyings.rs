//! The manifest's `varyings` on the GL side. GL connects a vertex output
//! to a fragment input by name only (a block by its block name), so a
//! fragment input that the manifest connects to a differently named
//! output (`normalV = "Data.normal"`: a loose input fed by a block member)
//! reads nothing on GL as written. Where the manifest says so, the
//! fragment shader's text is changed as little as possible: the input's
//! declaration becomes the vertex stage's block (or the output's name),
//! and its uses the member. Lines are kept, so GL's messages still point
//! at the user's lines; each change is reported.

use std::collections::BTreeMap;
use std::ops::Range;

/// A token of GLSL text: an identifier or number, or one other character.
struct Token {
    range: Range<usize>,
    word: bool,
}

/// The tokens of `text`, comments and preprocessor lines skipped.
fn tokens(text: &str) -> Vec<Token> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut line_start = true;
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            line_start = true;
            i += 1;
        } else if c.is_ascii_whitespace() {
            i += 1;
        } else if line_start && c == b'#' {
            while i < b.len() && b[i] != b'\n' {
                // A directive continued on the next line.
                if b[i] == b'\\' && b.get(i + 1) == Some(&b'\n') {
                    i += 1;
                }
                i += 1;
            }
        } else if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let end = text[i + 2..].find("*/").map_or(b.len(), |e| i + 2 + e + 2);
            i = end;
        } else if c.is_ascii_alphanumeric() || c == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push(Token {
                range: start..i,
                word: true,
            });
            line_start = false;
        } else {
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            out.push(Token {
                range: i..i + len,
                word: false,
            });
            i += len;
            line_start = false;
        }
    }
    out
}

/// The members of the vertex stage's output block `block`, as GLSL text
/// on one line (comments dropped), or `None` where it has none.
fn block_members(vertex: &str, block: &str) -> Option<String> {
    let t = tokens(vertex);
    let at = |k: usize| t.get(k).map(|x| &vertex[x.range.clone()]);
    let open = (0..t.len())
        .find(|&k| at(k) == Some("out") && at(k + 1) == Some(block) && at(k + 2) == Some("{"))?
        + 2;
    let close = (open..t.len()).find(|&k| at(k) == Some("}"))?;
    let words: Vec<&str> = (open + 1..close).filter_map(at).collect();
    Some(words.join(" ").replace(" ;", ";"))
}

/// Where a top-level declaration of input `name` lies (the whole
/// statement), if it is one (`in`/`varying`, declaring only `name`).
fn declaration(text: &str, t: &[Token], name: &str) -> Option<Range<usize>> {
    let mut depth = 0i32;
    let mut start = 0usize;
    for (k, tok) in t.iter().enumerate() {
        let s = &text[tok.range.clone()];
        match s {
            "{" => depth += 1,
            "}" => {
                depth -= 1;
                start = k + 1;
            }
            ";" if depth == 0 => {
                let stmt = &t[start..k];
                let words: Vec<&str> = stmt.iter().map(|x| &text[x.range.clone()]).collect();
                let input = words.iter().any(|w| *w == "in" || *w == "varying");
                if input && words.last() == Some(&name) && !words.contains(&",") {
                    return Some(stmt.first()?.range.start..tok.range.end);
                }
                start = k + 1;
            }
            _ => {}
        }
    }
    None
}

/// The fragment shader's text with the manifest's renames applied, and a
/// sentence for each (to report); `Err` where one cannot be.
pub fn connect(
    vertex: &str,
    fragment: &str,
    renames: &BTreeMap<String, String>,
) -> Result<(String, Vec<String>), String> {
    let t = tokens(fragment);
    let mut edits: Vec<(Range<usize>, String)> = Vec::new();
    let mut said = Vec::new();
    let mut declared_blocks: Vec<String> = Vec::new();
    for (input, output) in renames {
        if input.contains('.') {
            return Err(format!(
                "the manifest connects fragment block member `{input}` to `{output}`; the \
                OpenGL side renames only loose inputs"
            ));
        }
        let Some(decl) = declaration(fragment, &t, input) else {
            return Err(format!(
                "the manifest connects fragment input `{input}`, which is not declared on its \
                own at the top level of the fragment shader"
            ));
        };
        let (declared, used) = match output.split_once('.') {
            Some((block, member)) => {
                let members = block_members(vertex, block).ok_or_else(|| {
                    format!("the vertex shader declares no output block `{block}` (the manifest connects `{input}` to `{output}`)")
                })?;
                let instance = format!("shadercheck_{block}");
                let decl_text = if declared_blocks.contains(&block.to_string()) {
                    String::new()
                } else {
                    declared_blocks.push(block.to_string());
                    format!("in {block} {{ {members} }} {instance};")
                };
                (decl_text, format!("{instance}.{member}"))
            }
            None => {
                let text = &fragment[decl.clone()];
                (replace_word(text, input, output), output.clone())
            }
        };
        said.push(format!(
            "as written, OpenGL feeds fragment input `{input}` from no vertex output (it \
            connects stages by name); as the manifest's `varyings` say, its OpenGL draw reads \
            `{output}` there"
        ));
        edits.push((
            decl.clone(),
            blank_keeping_lines(&fragment[decl.clone()], &declared),
        ));
        for tok in t
            .iter()
            .filter(|x| x.word && &fragment[x.range.clone()] == input)
        {
            if !(decl.start..decl.end).contains(&tok.range.start) {
                edits.push((tok.range.clone(), used.clone()));
            }
        }
    }
    edits.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
    let mut out = fragment.to_string();
    for (r, text) in edits {
        out.replace_range(r, &text);
    }
    Ok((out, said))
}

/// `with`, then spaces for the rest of `old` but its line breaks (so every
/// later line keeps its number).
fn blank_keeping_lines(old: &str, with: &str) -> String {
    let breaks = old.matches('\n').count();
    let mut s = with.to_string();
    s.push_str(&"\n".repeat(breaks));
    s
}

/// `text` with every whole word `from` made `to`.
fn replace_word(text: &str, from: &str, to: &str) -> String {
    let mut out = text.to_string();
    for tok in tokens(text).iter().rev() {
        if tok.word && &text[tok.range.clone()] == from {
            out.replace_range(tok.range.clone(), to);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const VERTEX: &str = "#version 330\nout Data {\n    vec3 normal; // n\n    vec3 eye;\n} DataOut;\nvoid main() {}\n";

    #[test]
    fn a_loose_input_reads_the_block_member_the_manifest_names() {
        let fragment = "#version 330\nin vec3 normalV;\nin vec3 eyeV;\nout vec4 c;\nvoid main() {\n  c = vec4(normalV + eyeV, 1.0); // normalV\n}\n";
        let renames = BTreeMap::from([
            ("normalV".to_string(), "Data.normal".to_string()),
            ("eyeV".to_string(), "Data.eye".to_string()),
        ]);
        let (out, said) = connect(VERTEX, fragment, &renames).unwrap();
        assert_eq!(said.len(), 2);
        assert_eq!(out.lines().count(), fragment.lines().count());
        assert!(
            out.contains("in Data { vec3 normal; vec3 eye; } shadercheck_Data;"),
            "{out}"
        );
        assert!(
            out.contains("c = vec4(shadercheck_Data.normal + shadercheck_Data.eye, 1.0);"),
            "{out}"
        );
        assert_eq!(out.matches("in Data").count(), 1, "{out}");
        assert!(!out.contains("in vec3 normalV"), "{out}");
    }

    #[test]
    fn a_loose_input_takes_a_loose_output_s_name() {
        let fragment = "in vec3 n2;\nvoid main() { gl_FragColor = vec4(n2, 1.0); }\n";
        let renames = BTreeMap::from([("n2".to_string(), "n".to_string())]);
        let (out, _) = connect("out vec3 n;\n", fragment, &renames).unwrap();
        assert_eq!(
            out,
            "in vec3 n;\nvoid main() { gl_FragColor = vec4(n, 1.0); }\n"
        );
    }

    #[test]
    fn what_cannot_be_renamed_says_why() {
        let renames = BTreeMap::from([("a".to_string(), "Data.normal".to_string())]);
        assert!(connect(VERTEX, "in vec3 a, b;\n", &renames)
            .unwrap_err()
            .contains("on its own"));
        assert!(connect("", "in vec3 a;\n", &renames)
            .unwrap_err()
            .contains("no output block"));
    }
}
