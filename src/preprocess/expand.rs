//! Directives and macro expansion, line for line: every line of the file
//! becomes one line of the result (a directive an empty one, a function-like
//! macro's call over several lines its expansion followed by the line
//! breaks it spanned), so the port and naga see the user's line numbers.
//! An included file is expanded onto the line of its `#include`, with its
//! bytes still mapped to its own lines ([`crate::source::Origin`]).
//!
//! Expansion is C's (GLSL 4.60 section 3.3 defers to C++): arguments are
//! expanded before substitution, the result is rescanned, and each token
//! carries the macros that produced it so none expands itself again.

use std::collections::{HashMap, VecDeque};
use std::rc::Rc;

use super::expr;
use super::lex::{self, Kind, Tok};
use super::Options;
use crate::diag::{Code, Diagnostic, Location};
use crate::source::{MacroRecord, OriginSpan, SourceFile};

/// How deep `#include` may nest (a cycle ends here).
const MAX_DEPTH: usize = 16;
/// How many files one shader may include in all (a fan-out of includes
/// grows as its breadth to the power of its depth).
pub const MAX_INCLUDES: usize = 256;
/// How many tokens macro expansion may produce for one shader (an
/// exponential expansion stops here).
pub const MAX_EXPANDED: usize = 1 << 20;
/// How deeply macro calls may nest in the arguments of macro calls (each
/// argument is expanded by a recursive call).
pub const MAX_CALL_DEPTH: usize = 64;
/// The extensions whose features GLSL 4.50 includes (and the include
/// directive the preprocessor implements): `#extension X : require` of
/// any other cannot be honoured by a translation that reads GLSL 4.50.
const IN_GLSL_450: &[&str] = &[
    "GL_ARB_arrays_of_arrays",
    "GL_ARB_compute_shader",
    "GL_ARB_conservative_depth",
    "GL_ARB_cull_distance",
    "GL_ARB_derivative_control",
    "GL_ARB_draw_buffers",
    "GL_ARB_draw_instanced",
    "GL_ARB_enhanced_layouts",
    "GL_ARB_explicit_attrib_location",
    "GL_ARB_explicit_uniform_location",
    "GL_ARB_fragment_coord_conventions",
    "GL_ARB_fragment_layer_viewport",
    "GL_ARB_gpu_shader5",
    "GL_ARB_gpu_shader_fp64",
    "GL_ARB_sample_shading",
    "GL_ARB_separate_shader_objects",
    "GL_ARB_shader_atomic_counters",
    "GL_ARB_shader_bit_encoding",
    "GL_ARB_shader_image_load_store",
    "GL_ARB_shader_storage_buffer_object",
    "GL_ARB_shader_texture_lod",
    "GL_ARB_shading_language_420pack",
    "GL_ARB_shading_language_packing",
    "GL_ARB_texture_cube_map_array",
    "GL_ARB_texture_gather",
    "GL_ARB_texture_multisample",
    "GL_ARB_texture_query_levels",
    "GL_ARB_texture_query_lod",
    "GL_ARB_uniform_buffer_object",
    "GL_ARB_viewport_array",
    "GL_EXT_gpu_shader4",
    "GL_EXT_texture_array",
    "GL_EXT_shader_texture_lod",
    "GL_EXT_frag_depth",
    "GL_OES_standard_derivatives",
    "GL_GOOGLE_include_directive",
    "GL_GOOGLE_cpp_style_line_directive",
];

/// How deeply `#if` may nest.
pub const MAX_CONDITIONALS: usize = 1024;

struct Macro {
    id: u32,
    params: Option<Vec<String>>,
    body: Vec<Tok>,
}

struct Cond {
    /// Every enclosing conditional is active.
    parent: bool,
    /// A branch has been taken (so the rest are skipped).
    taken: bool,
    active: bool,
    in_else: bool,
    file: u32,
    at: usize,
}

pub struct Pp<'o> {
    opts: &'o Options,
    pub files: Vec<SourceFile>,
    pub records: Vec<MacroRecord>,
    macros: HashMap<String, Macro>,
    pub out: String,
    pub spans: Vec<OriginSpan>,
    pub diags: Vec<Diagnostic>,
    version: i64,
    depth: usize,
    /// Files included so far.
    includes: usize,
    /// Tokens produced by macro expansion so far.
    expanded: usize,
    /// Nested argument expansions.
    call_depth: usize,
    /// A limit was met: nothing more is expanded or included.
    stopped: bool,
    line_delta: i64,
    /// The expansion being emitted (for the spans).
    expansion: Option<u32>,
    /// Inside `layout(...)`: its depth (qualifier names are not renamed).
    layout_depth: usize,
    after_layout: bool,
    /// Something other than comments and blank lines has been read (so a
    /// `#version` now is misplaced).
    started: bool,
}

/// Words that are identifiers in older GLSL and keywords since a version
/// (GLSL 4.60 section 3.6): the port targets 450, so an older shader's
/// variable `sample` would no longer parse. Such a word becomes `word_`.
const NEWER_KEYWORDS: &[(&str, i64)] = &[
    ("sample", 400),
    ("patch", 400),
    ("subroutine", 400),
    ("precise", 400),
    ("coherent", 420),
    ("volatile", 420),
    ("restrict", 420),
    ("readonly", 420),
    ("writeonly", 420),
    ("buffer", 430),
    ("shared", 430),
];

/// Whether the text has a word that is a keyword only in newer GLSL.
pub fn has_newer_keyword(text: &str) -> bool {
    NEWER_KEYWORDS.iter().any(|(w, _)| {
        text.match_indices(w).any(|(i, _)| {
            let b = text.as_bytes();
            let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
            (i == 0 || !ident(b[i - 1])) && b.get(i + w.len()).is_none_or(|c| !ident(*c))
        })
    })
}

fn none() -> Rc<[u32]> {
    Rc::from(Vec::new())
}

impl<'o> Pp<'o> {
    pub fn new(src: &SourceFile, opts: &'o Options) -> Self {
        let mut pp = Pp {
            opts,
            files: vec![SourceFile::new(&src.path, src.text.clone())],
            records: Vec::new(),
            macros: HashMap::new(),
            out: String::with_capacity(src.text.len()),
            spans: Vec::new(),
            diags: Vec::new(),
            version: 110,
            depth: 0,
            includes: 0,
            expanded: 0,
            call_depth: 0,
            stopped: false,
            line_delta: 0,
            expansion: None,
            layout_depth: 0,
            after_layout: false,
            started: false,
        };
        for (name, value) in &opts.defines {
            let body = lex::lex(value, 0)
                .into_iter()
                .filter(|t| !t.is_space())
                .map(|t| Tok {
                    generated: true,
                    ..t
                })
                .collect();
            let id = pp.records.len() as u32;
            pp.records.push(MacroRecord {
                name: name.clone(),
                file: 0,
                at: 0,
            });
            pp.macros.insert(
                name.clone(),
                Macro {
                    id,
                    params: None,
                    body,
                },
            );
        }
        pp
    }

    fn error(&mut self, code: Code, file: u32, range: std::ops::Range<usize>, msg: String) {
        let f = &self.files[file as usize];
        let range = range.start.min(f.text.len())..range.end.min(f.text.len());
        self.diags
            .push(Diagnostic::error(code, msg, Location::new(f, range)));
    }

    fn push(&mut self, text: &str, file: u32, at: usize, copied: bool) {
        if text.is_empty() {
            return;
        }
        let glue = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
        if self.out.as_bytes().last().is_some_and(|&c| glue(c)) && glue(text.as_bytes()[0]) {
            self.push_raw(" ", file, at, false);
        }
        self.push_raw(text, file, at, copied);
    }

    fn push_raw(&mut self, text: &str, file: u32, at: usize, copied: bool) {
        let start = self.out.len();
        self.out.push_str(text);
        let expansion = self.expansion;
        if let Some(last) = self.spans.last_mut() {
            let contiguous = last.copied
                && copied
                && last.file == file
                && last.at + last.out.len() == at
                && last.out.end == start
                && last.expansion.is_none()
                && expansion.is_none();
            if contiguous {
                last.out.end = self.out.len();
                return;
            }
        }
        self.spans.push(OriginSpan {
            out: start..self.out.len(),
            file,
            at,
            copied,
            expansion,
        });
    }

    /// Writes one token: as written in the file itself; on the line of
    /// its `#include` (line breaks and comments a space) when included.
    fn emit(&mut self, t: &Tok, inline: bool) {
        self.started |= matches!(t.kind, Kind::Ident | Kind::Number | Kind::Punct);
        let separator = matches!(t.kind, Kind::Newline | Kind::Splice | Kind::Comment)
            || (t.kind == Kind::Space && t.text.starts_with('/'));
        if inline && separator {
            self.push_raw(" ", t.file, t.at, false);
        } else if let Some(renamed) = self.renamed(t) {
            self.push(&renamed, t.file, t.at, false);
        } else {
            self.push(&t.text.clone(), t.file, t.at, !t.generated);
        }
    }

    /// A word that is a keyword in GLSL 450 but an identifier in the
    /// shader's version, outside `layout(...)`: renamed `word_`.
    fn renamed(&mut self, t: &Tok) -> Option<String> {
        match t.kind {
            Kind::Ident if &*t.text == "layout" => self.after_layout = true,
            Kind::Punct if t.is("(") && (self.after_layout || self.layout_depth > 0) => {
                self.layout_depth += 1;
                self.after_layout = false;
            }
            Kind::Punct if t.is(")") && self.layout_depth > 0 => self.layout_depth -= 1,
            Kind::Ident if self.layout_depth == 0 => {
                self.after_layout = false;
                let newer = NEWER_KEYWORDS
                    .iter()
                    .any(|(w, since)| **w == *t.text && self.version < *since);
                return newer.then(|| format!("{}_", t.text));
            }
            Kind::Space | Kind::Comment | Kind::Newline | Kind::Splice => {}
            _ => self.after_layout = false,
        }
        None
    }

    fn emit_breaks(&mut self, toks: &[Tok], inline: bool) {
        for t in toks {
            for _ in 0..t.breaks() {
                if inline {
                    self.push_raw(" ", t.file, t.at, false);
                } else {
                    self.push_raw("\n", t.file, t.at, false);
                }
            }
        }
    }

    /// Preprocesses file `fi` into the output.
    pub fn file(&mut self, fi: u32, inline: bool) {
        let toks = lex::lex(&self.files[fi as usize].text.clone(), fi);
        let mut conds: Vec<Cond> = Vec::new();
        let mut text: Vec<Tok> = Vec::new();
        let mut i = 0;
        while i < toks.len() {
            let j = (i..toks.len())
                .find(|&k| toks[k].kind == Kind::Newline)
                .unwrap_or(toks.len());
            let line = &toks[i..(j + 1).min(toks.len())];
            // A conditional is active only if its parent is (`Cond::parent`).
            let active = conds.last().is_none_or(|c| c.active);
            let first = line.iter().position(|t| !t.is_space());
            if first.is_some_and(|f| line[f].is("#")) {
                self.flush(&mut text, inline);
                let body = &toks[i + first.unwrap_or(0) + 1..j];
                self.directive(fi, body, &toks[i..j], active, &mut conds, inline);
                let end = (j + 1).min(toks.len());
                self.emit_breaks(&toks[i..end], inline);
            } else if active {
                text.extend_from_slice(line);
            } else {
                self.emit_breaks(line, inline);
            }
            i = j + 1;
        }
        self.flush(&mut text, inline);
        // The outermost unclosed conditional (the others end with it).
        if let Some(c) = conds.first() {
            let more = match conds.len() - 1 {
                0 => String::new(),
                n => format!(" (nor have the {n} inside it)"),
            };
            let msg = format!("this conditional has no `#endif`{more}");
            self.error(Code::Preprocess, c.file, c.at..c.at + 1, msg);
        }
    }

    fn flush(&mut self, text: &mut Vec<Tok>, inline: bool) {
        if text.is_empty() {
            return;
        }
        let toks = std::mem::take(text);
        let out = self.expand(toks);
        for t in &out {
            // The outermost macro whose expansion the token is in (an
            // argument's tokens keep their place but are in it too).
            self.expansion = t.hide.last().copied();
            self.emit(t, inline);
        }
        self.expansion = None;
    }

    /// The directive `#` `body` (the tokens after the `#`); `line` is the
    /// whole logical line.
    fn directive(
        &mut self,
        fi: u32,
        body: &[Tok],
        line: &[Tok],
        active: bool,
        conds: &mut Vec<Cond>,
        inline: bool,
    ) {
        let mut words = body.iter().filter(|t| !t.is_space());
        let Some(name) = words.next() else {
            return; // the null directive
        };
        let at = line
            .iter()
            .find(|t| !t.is_space())
            .map_or(name.at, |t| t.at);
        let rest: Vec<Tok> = body
            .iter()
            .skip_while(|t| !std::ptr::eq(*t, name))
            .skip(1)
            .cloned()
            .collect();
        let whole = at..line.last().map_or(at + 1, |t| lex::range(t).end);
        if active && !inline {
            match &*name.text {
                "version" => self.version_line(fi, &rest, whole.clone()),
                "extension" => self.extension_line(fi, &rest, whole.clone()),
                _ => {}
            }
        }
        if &*name.text != "version" {
            self.started = true;
        }
        match &*name.text {
            "if" | "ifdef" | "ifndef" if conds.len() >= MAX_CONDITIONALS => {
                let msg = format!("`#if` nested more than {MAX_CONDITIONALS} deep (the limit)");
                self.stop(Code::PreprocessLimit, fi, whole, msg);
            }
            "if" | "ifdef" | "ifndef" => {
                let v = if active {
                    self.condition(fi, &name.text, &rest, whole.clone())
                } else {
                    false
                };
                conds.push(Cond {
                    parent: active,
                    taken: v,
                    active: active && v,
                    in_else: false,
                    file: fi,
                    at,
                });
            }
            "elif" | "else" => {
                let Some(c) = conds.last_mut() else {
                    let msg = format!("`#{}` without `#if`", name.text);
                    return self.error(Code::Preprocess, fi, whole, msg);
                };
                if c.in_else {
                    let msg = format!("`#{}` after `#else`", name.text);
                    return self.error(Code::Preprocess, fi, whole, msg);
                }
                let (parent, taken) = (c.parent, c.taken);
                let v = if &*name.text == "else" {
                    conds.last_mut().expect("checked").in_else = true;
                    true
                } else if parent && !taken {
                    self.condition(fi, "if", &rest, whole)
                } else {
                    false
                };
                let c = conds.last_mut().expect("checked");
                c.active = parent && !taken && v;
                c.taken |= v;
            }
            "endif" => {
                if conds.pop().is_none() {
                    self.error(Code::Preprocess, fi, whole, "`#endif` without `#if`".into());
                }
            }
            _ if !active => {}
            "define" => self.define(fi, &rest, whole),
            "undef" => match rest.iter().find(|t| !t.is_space()) {
                Some(t) if t.kind == Kind::Ident => {
                    self.macros.remove(&*t.text);
                }
                _ => self.error(Code::Preprocess, fi, whole, "`#undef` needs a name".into()),
            },
            "error" => {
                let msg: String = rest.iter().map(|t| &*t.text).collect();
                self.error(
                    Code::PreprocessError,
                    fi,
                    whole,
                    format!("#error {}", msg.trim()),
                );
            }
            "version" | "extension" | "pragma" if !inline => {
                if &*name.text == "version" {
                    if let Some(v) = rest.iter().find(|t| t.kind == Kind::Number) {
                        self.version = v.text.parse().unwrap_or(110);
                    }
                }
                // As written, on one line (the caller writes its breaks).
                for t in line {
                    if t.breaks() > 0 {
                        self.push_raw(" ", t.file, t.at, false);
                    } else {
                        self.emit(t, false);
                    }
                }
            }
            "pragma" => {}
            "version" | "extension" => self.error(
                Code::Preprocess,
                fi,
                whole,
                format!(
                    "`#{}` in an included file: it must stand at the top of the shader",
                    name.text
                ),
            ),
            "line" => self.line(fi, &rest, line, whole),
            "include" => self.include(fi, whole),
            other => self.error(
                Code::Preprocess,
                fi,
                whole,
                format!("unknown preprocessor directive `#{other}`"),
            ),
        }
    }

    fn condition(
        &mut self,
        fi: u32,
        kind: &str,
        rest: &[Tok],
        whole: std::ops::Range<usize>,
    ) -> bool {
        let words: Vec<&Tok> = rest.iter().filter(|t| !t.is_space()).collect();
        if kind != "if" {
            return match words.as_slice() {
                [n] if n.kind == Kind::Ident => {
                    self.macros.contains_key(&*n.text) == (kind == "ifdef")
                }
                _ => {
                    let msg = format!("`#{kind}` needs one macro name");
                    self.error(Code::Preprocess, fi, whole, msg);
                    false
                }
            };
        }
        // `defined X` and `defined(X)` before expansion.
        let mut resolved = Vec::new();
        let mut k = 0;
        while k < words.len() {
            let t = words[k];
            if t.kind == Kind::Ident && &*t.text == "defined" {
                let (name, next) = match (words.get(k + 1), words.get(k + 2), words.get(k + 3)) {
                    (Some(o), Some(n), Some(c)) if o.is("(") && c.is(")") => (Some(*n), k + 4),
                    (Some(n), _, _) if n.kind == Kind::Ident => (Some(*n), k + 2),
                    _ => (None, k + 1),
                };
                let Some(name) = name else {
                    self.error(Code::Preprocess, fi, whole, "`defined` needs a name".into());
                    return false;
                };
                let v = if self.macros.contains_key(&*name.text) {
                    "1"
                } else {
                    "0"
                };
                resolved.push(Tok {
                    kind: Kind::Number,
                    text: Rc::from(v),
                    ..t.clone()
                });
                k = next;
            } else {
                resolved.push(t.clone());
                k += 1;
            }
        }
        let expanded = self.expand(resolved);
        match expr::evaluate(&expanded) {
            Ok(v) => v != 0,
            Err(e) => {
                self.error(Code::Preprocess, fi, whole, format!("in `#if`: {e}"));
                false
            }
        }
    }

    /// `#version N [profile]`: first in the shader, a version GLSL has, with
    /// a profile that version takes (GLSL 4.60 section 3.3).
    fn version_line(&mut self, fi: u32, rest: &[Tok], whole: std::ops::Range<usize>) {
        if self.started {
            let msg = "`#version` must come first: only comments and blank lines may precede \
                it (GLSL 4.60 section 3.3)";
            return self.error(Code::Preprocess, fi, whole, msg.into());
        }
        let words: Vec<&str> = rest
            .iter()
            .filter(|t| !t.is_space() && t.kind != Kind::Newline)
            .map(|t| &*t.text)
            .collect();
        let (number, profile) = match words.as_slice() {
            [n] => (*n, None),
            [n, p] => (*n, Some(*p)),
            _ => {
                let msg = "`#version` takes a number and an optional profile".to_string();
                return self.error(Code::Preprocess, fi, whole, msg);
            }
        };
        let valid = match (number, profile) {
            ("100", None | Some("es")) => true,
            ("300" | "310" | "320", Some("es")) => true,
            ("110" | "120" | "130" | "140", None) => true,
            ("150" | "330" | "400" | "410" | "420" | "430" | "440" | "450" | "460", p) => {
                matches!(p, None | Some("core" | "compatibility"))
            }
            _ => false,
        };
        if !valid {
            let written = words.join(" ");
            let msg = format!(
                "`#version {written}` is not a version of GLSL: desktop GLSL is 110, 120, \
                 130, 140, then 150, 330, 400-460 with an optional `core` or \
                 `compatibility`; GLSL ES is 100, 300 es, 310 es, 320 es"
            );
            self.error(Code::Preprocess, fi, whole, msg);
        }
    }

    /// `#extension NAME : require` of an extension the translation cannot
    /// honour: naga reads GLSL 4.50, so only what 4.50 itself includes (or
    /// the include directive the preprocessor implements) is there.
    fn extension_line(&mut self, fi: u32, rest: &[Tok], whole: std::ops::Range<usize>) {
        let words: Vec<&str> = rest
            .iter()
            .filter(|t| !t.is_space() && t.kind != Kind::Newline)
            .map(|t| &*t.text)
            .collect();
        let [name, ":", behavior] = words.as_slice() else {
            let msg = "`#extension` takes `NAME : behavior`".to_string();
            return self.error(Code::Preprocess, fi, whole, msg);
        };
        let msg = match (*name, *behavior) {
            (_, b) if !matches!(b, "require" | "enable" | "warn" | "disable") => format!(
                "`{b}` is not an extension behavior: `require`, `enable`, `warn` or `disable`"
            ),
            ("all", "require" | "enable") => {
                format!("`#extension all` takes only `warn` or `disable`, not `{behavior}`")
            }
            (n, "require") if !IN_GLSL_450.contains(&n) => format!(
                "`#extension {n} : require`: the translation reads GLSL 4.50, which does not \
                 include `{n}`, so it cannot honour it"
            ),
            _ => return,
        };
        self.error(Code::Preprocess, fi, whole, msg);
    }

    fn define(&mut self, fi: u32, rest: &[Tok], whole: std::ops::Range<usize>) {
        let mut it = rest.iter().skip_while(|t| t.is_space()).peekable();
        let Some(name) = it.next().filter(|t| t.kind == Kind::Ident) else {
            return self.error(Code::Preprocess, fi, whole, "`#define` needs a name".into());
        };
        if name.text.starts_with("GL_")
            || matches!(
                &*name.text,
                "defined" | "__LINE__" | "__FILE__" | "__VERSION__"
            )
        {
            let msg = format!("`{}` is reserved and cannot be defined", name.text);
            return self.error(Code::Preprocess, fi, lex::range(name), msg);
        }
        let mut params = None;
        if it.peek().is_some_and(|t| t.is("(")) {
            it.next();
            let mut ps = Vec::new();
            loop {
                match it.find(|t| !t.is_space()) {
                    Some(t) if t.kind == Kind::Ident && ps.iter().any(|p| *p == *t.text) => {
                        let msg = format!(
                            "parameter `{}` of macro `{}` is named twice",
                            t.text, name.text
                        );
                        return self.error(Code::Preprocess, fi, lex::range(t), msg);
                    }
                    Some(t) if t.kind == Kind::Ident => ps.push(t.text.to_string()),
                    Some(t) if t.is(")") && ps.is_empty() => break,
                    _ => {
                        let msg = format!("malformed parameter list of macro `{}`", name.text);
                        return self.error(Code::Preprocess, fi, whole, msg);
                    }
                }
                match it.find(|t| !t.is_space()) {
                    Some(t) if t.is(",") => {}
                    Some(t) if t.is(")") => break,
                    _ => {
                        let msg = format!("malformed parameter list of macro `{}`", name.text);
                        return self.error(Code::Preprocess, fi, whole, msg);
                    }
                }
            }
            params = Some(ps);
        }
        let mut body: Vec<Tok> = Vec::new();
        for t in it {
            if t.is_space() {
                if body.last().is_some_and(|b| b.kind != Kind::Space) {
                    body.push(Tok {
                        kind: Kind::Space,
                        text: Rc::from(" "),
                        ..t.clone()
                    });
                }
            } else {
                body.push(t.clone());
            }
        }
        while body.last().is_some_and(|t| t.kind == Kind::Space) {
            body.pop();
        }
        let text = |b: &[Tok]| b.iter().map(|t| t.text.to_string()).collect::<Vec<_>>();
        if let Some(old) = self.macros.get(&*name.text) {
            if text(&old.body) != text(&body) || old.params != params {
                let r = &self.records[old.id as usize];
                let first = Location::new(&self.files[r.file as usize], r.at..r.at + r.name.len());
                let f = &self.files[fi as usize];
                self.diags.push(
                    Diagnostic::error(
                        Code::Preprocess,
                        format!("macro `{}` is redefined differently", name.text),
                        Location::new(f, lex::range(name)),
                    )
                    .with_related(first, "first defined here"),
                );
                return;
            }
        }
        let id = self.records.len() as u32;
        self.records.push(MacroRecord {
            name: name.text.to_string(),
            file: fi,
            at: name.at,
        });
        self.macros
            .insert(name.text.to_string(), Macro { id, params, body });
    }

    fn line(&mut self, fi: u32, rest: &[Tok], line: &[Tok], whole: std::ops::Range<usize>) {
        let expanded = self.expand(rest.to_vec());
        let words: Vec<&Tok> = expanded.iter().filter(|t| !t.is_space()).collect();
        let n = match words.first() {
            Some(t) if t.kind == Kind::Number => t.text.parse::<i64>().ok(),
            _ => None,
        };
        let Some(n) = n else {
            let msg = "`#line` needs a line number".to_string();
            return self.error(Code::Preprocess, fi, whole, msg);
        };
        // A line number is a GLSL `int`.
        if !(0..=i64::from(i32::MAX)).contains(&n) {
            let msg = format!("`#line {n}`: a line number is at most {}", i32::MAX);
            return self.error(Code::Preprocess, fi, whole, msg);
        }
        let f = &self.files[fi as usize];
        let end = line.last().map_or(0, |t| lex::range(t).end);
        // The physical line after the directive is reported as `n`.
        let next = f.line_col(end).0 as i64 + 1;
        self.line_delta = n - next;
    }

    fn include(&mut self, fi: u32, whole: std::ops::Range<usize>) {
        let f = &self.files[fi as usize];
        let text = f.text[whole.clone()].trim_end();
        let arg = text
            .trim_start_matches('#')
            .trim_start()
            .trim_start_matches("include")
            .trim();
        let (name, local) = match (arg.chars().next(), arg.chars().last()) {
            (Some('"'), Some('"')) if arg.len() >= 2 => (&arg[1..arg.len() - 1], true),
            (Some('<'), Some('>')) => (&arg[1..arg.len() - 1], false),
            _ => {
                let msg = "`#include` needs a \"file\" or <file> name".to_string();
                return self.error(Code::Preprocess, fi, whole, msg);
            }
        };
        if self.depth >= MAX_DEPTH {
            let msg = format!("`#include` nested more than {MAX_DEPTH} deep (an include cycle?)");
            return self.stop(Code::Preprocess, fi, whole, msg);
        }
        let path = match super::locate_include(&f.path, &self.files[0].path, name, local, self.opts)
        {
            Ok(p) => p,
            Err(msg) => return self.error(Code::PreprocessInclude, fi, whole, msg),
        };
        if self.includes >= MAX_INCLUDES {
            let msg = format!("more than {MAX_INCLUDES} files included in all (the limit)");
            return self.stop(Code::PreprocessLimit, fi, whole, msg);
        }
        self.includes += 1;
        let src = match SourceFile::read_shader(&path) {
            Ok(s) => s,
            Err(e) => return self.error(Code::PreprocessInclude, fi, whole, e),
        };
        self.files.push(src);
        let idx = (self.files.len() - 1) as u32;
        let saved = std::mem::replace(&mut self.line_delta, 0);
        self.depth += 1;
        self.file(idx, true);
        self.depth -= 1;
        self.line_delta = saved;
    }

    /// Reports a limit and stops expanding: what follows would only
    /// repeat the error.
    fn stop(&mut self, code: Code, file: u32, range: std::ops::Range<usize>, msg: String) {
        if !self.stopped {
            self.error(code, file, range, msg);
        }
        self.stopped = true;
    }

    fn builtin(&self, t: &Tok) -> Option<String> {
        match &*t.text {
            "__LINE__" => {
                let f = &self.files[t.file as usize];
                Some((f.line_col(t.at).0 as i64 + self.line_delta).to_string())
            }
            "__FILE__" => Some("0".into()),
            "__VERSION__" => Some(self.version.to_string()),
            _ => None,
        }
    }

    /// Expands every macro in `input` (rescanning each result).
    fn expand(&mut self, input: Vec<Tok>) -> Vec<Tok> {
        if self.stopped {
            return input;
        }
        if self.call_depth >= MAX_CALL_DEPTH {
            if let Some(t) = input.iter().find(|t| !t.is_space()) {
                let msg = format!(
                    "macro calls nested more than {MAX_CALL_DEPTH} deep in arguments (the limit)"
                );
                self.stop(Code::PreprocessLimit, t.file, lex::range(t), msg);
            }
            return input;
        }
        self.call_depth += 1;
        let out = self.expand_tokens(input);
        self.call_depth -= 1;
        out
    }

    /// Counts `n` more tokens of expansion at the call `t`; false (and the
    /// expansion stopped) past [`MAX_EXPANDED`].
    fn grow(&mut self, n: usize, t: &Tok) -> bool {
        self.expanded += n;
        if self.expanded > MAX_EXPANDED {
            let msg = format!(
                "macro expansion produces more than {MAX_EXPANDED} tokens (the limit), here \
                in the expansion of `{}`",
                t.text
            );
            self.stop(Code::PreprocessLimit, t.file, lex::range(t), msg);
        }
        !self.stopped
    }

    fn expand_tokens(&mut self, input: Vec<Tok>) -> Vec<Tok> {
        let mut out = Vec::with_capacity(input.len());
        let mut rest: VecDeque<Tok> = input.into();
        // Line breaks a call spanned, written after the line it ends on.
        let mut breaks: Vec<Tok> = Vec::new();
        while let Some(t) = rest.pop_front() {
            if t.kind == Kind::Newline && !breaks.is_empty() {
                out.push(t);
                out.append(&mut breaks);
                continue;
            }
            if t.kind != Kind::Ident {
                out.push(t);
                continue;
            }
            if let Some(v) = self.builtin(&t) {
                out.push(Tok {
                    kind: Kind::Number,
                    text: Rc::from(v),
                    generated: true,
                    ..t
                });
                continue;
            }
            let Some(m) = self.macros.get(&*t.text) else {
                out.push(t);
                continue;
            };
            if t.hide.contains(&m.id) {
                out.push(t);
                continue;
            }
            let (id, params, body) = (m.id, m.params.clone(), m.body.clone());
            let hide: Rc<[u32]> = {
                let mut h = vec![id];
                h.extend(t.hide.iter().copied());
                Rc::from(h)
            };
            let relocated = |b: &Tok| Tok {
                file: t.file,
                at: t.at,
                generated: true,
                hide: hide.clone(),
                ..b.clone()
            };
            let Some(params) = params else {
                if !self.grow(body.len(), &t) {
                    out.push(t);
                    out.extend(rest);
                    break;
                }
                for b in body.iter().rev() {
                    rest.push_front(relocated(b));
                }
                continue;
            };
            let open = rest
                .iter()
                .position(|r| !(r.is_space() || r.kind == Kind::Newline));
            if !open.is_some_and(|k| rest[k].is("(")) {
                out.push(t);
                continue;
            }
            let Some((args, end)) = arguments(&rest, open.unwrap_or(0) + 1) else {
                let msg = format!("the call of macro `{}` has no closing `)`", t.text);
                self.error(Code::Preprocess, t.file, lex::range(&t), msg);
                out.push(t);
                continue;
            };
            let consumed: Vec<Tok> = rest.drain(..=end).collect();
            let given = if params.is_empty() && args.len() == 1 && args[0].is_empty() {
                0
            } else {
                args.len()
            };
            if given != params.len() {
                let msg = format!(
                    "macro `{}` takes {} argument(s), but {} are given",
                    t.text,
                    params.len(),
                    given
                );
                self.error(Code::Preprocess, t.file, lex::range(&t), msg);
                out.push(t);
                continue;
            }
            let expanded: Vec<Vec<Tok>> = args.iter().map(|a| self.expand(a.clone())).collect();
            let mut result: Vec<Tok> = Vec::new();
            for (k, b) in body.iter().enumerate() {
                let pasted = |d: isize| {
                    let mut j = k as isize + d;
                    while j >= 0 && (j as usize) < body.len() && body[j as usize].is_space() {
                        j += d;
                    }
                    j >= 0 && (j as usize) < body.len() && body[j as usize].is("##")
                };
                match params
                    .iter()
                    .position(|p| b.kind == Kind::Ident && **p == *b.text)
                {
                    Some(p) if pasted(-1) || pasted(1) => result.extend(args[p].iter().cloned()),
                    Some(p) => result.extend(expanded[p].iter().cloned()),
                    None => result.push(relocated(b)),
                }
            }
            if !self.grow(result.len(), &t) {
                out.push(t);
                out.extend(rest);
                break;
            }
            let result = self.paste(result, &t);
            let spanned: usize = consumed.iter().map(Tok::breaks).sum();
            for _ in 0..spanned {
                breaks.push(Tok {
                    kind: Kind::Newline,
                    text: Rc::from("\n"),
                    generated: true,
                    hide: none(),
                    ..t.clone()
                });
            }
            for r in result.into_iter().rev() {
                let mut h: Vec<u32> = hide.to_vec();
                h.extend(r.hide.iter().copied());
                rest.push_front(Tok {
                    hide: Rc::from(h),
                    ..r
                });
            }
        }
        out.append(&mut breaks);
        out
    }

    /// Joins the operands of every `##`.
    fn paste(&mut self, toks: Vec<Tok>, call: &Tok) -> Vec<Tok> {
        if !toks.iter().any(|t| t.is("##")) {
            return toks;
        }
        let mut out: Vec<Tok> = Vec::new();
        let mut it = toks.into_iter().peekable();
        while let Some(t) = it.next() {
            if !t.is("##") {
                out.push(t);
                continue;
            }
            while out.last().is_some_and(Tok::is_space) {
                out.pop();
            }
            let next = loop {
                match it.next() {
                    Some(n) if n.is_space() => continue,
                    n => break n,
                }
            };
            let (Some(a), Some(b)) = (out.pop(), next) else {
                let msg = "`##` needs an operand on each side".to_string();
                self.error(Code::Preprocess, call.file, lex::range(call), msg);
                continue;
            };
            let joined = format!("{}{}", a.text, b.text);
            let lexed = lex::lex(&joined, a.file);
            if lexed.len() != 1 {
                let msg = format!("`##` does not make one token of `{}`", joined);
                self.error(Code::Preprocess, call.file, lex::range(call), msg);
            }
            out.push(Tok {
                kind: lexed.first().map_or(Kind::Punct, |l| l.kind),
                text: Rc::from(joined),
                generated: true,
                file: call.file,
                at: call.at,
                ..a
            });
        }
        out
    }
}

/// The arguments of a call whose `(` is before `from`: split at the
/// top-level commas, line breaks and comments made spaces; and the index
/// of the closing `)`.
fn arguments(rest: &VecDeque<Tok>, from: usize) -> Option<(Vec<Vec<Tok>>, usize)> {
    let mut args = vec![Vec::new()];
    let mut depth = 0usize;
    for (k, t) in rest.iter().enumerate().skip(from) {
        if t.is("(") {
            depth += 1;
        } else if t.is(")") {
            if depth == 0 {
                for a in &mut args {
                    while a.first().is_some_and(|t: &Tok| t.kind == Kind::Space) {
                        a.remove(0);
                    }
                    while a.last().is_some_and(|t: &Tok| t.kind == Kind::Space) {
                        a.pop();
                    }
                }
                return Some((args, k));
            }
            depth -= 1;
        } else if t.is(",") && depth == 0 {
            args.push(Vec::new());
            continue;
        }
        let t = if t.breaks() > 0 || t.is_space() {
            Tok {
                kind: Kind::Space,
                text: Rc::from(" "),
                ..t.clone()
            }
        } else {
            t.clone()
        };
        args.last_mut().expect("one argument at least").push(t);
    }
    None
}
