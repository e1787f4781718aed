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

mod directives;
mod macros;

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
}
