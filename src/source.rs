//! Source files and the map from rewritten text back to what the user wrote.
//!
//! Every stage that rewrites text (the port) produces a [`SourceMap`], so that
//! diagnostics raised against the rewritten text (by naga) can be reported at
//! the file and line of the original source.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Serialize;

/// A shader file as the user wrote it, or as the preprocessor expanded it
/// (then `origin` says where each byte was written).
#[derive(Debug, Clone)]
pub struct SourceFile {
    /// Path as given by the user (used verbatim in diagnostics).
    pub path: PathBuf,
    pub text: String,
    pub origin: Option<Arc<Origin>>,
}

impl SourceFile {
    pub fn new(path: impl Into<PathBuf>, text: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            text: text.into(),
            origin: None,
        }
    }

    /// The files as the user wrote them: itself, or the files its
    /// preprocessed text came from (it and its includes).
    pub fn originals(&self) -> Vec<&SourceFile> {
        match &self.origin {
            Some(o) => o.files.iter().collect(),
            None => vec![self],
        }
    }

    /// Reads a file; the error names the file.
    /// Only a regular file of at most [`MAX_TEXT_BYTES`] is read: a FIFO
    /// would block, `/dev/zero` would never end.
    pub fn read(path: &Path) -> Result<Self, String> {
        let bytes = read_bounded(path, MAX_TEXT_BYTES)?;
        String::from_utf8(bytes)
            .map(|text| Self::new(path, text))
            .map_err(|e| {
                let at = e.utf8_error().valid_up_to();
                let line = e.as_bytes()[..at].iter().filter(|b| **b == b'\n').count() + 1;
                format!(
                    "{}:{line}: cannot read: not UTF-8 text (byte {at} is invalid)",
                    path.display()
                )
            })
    }

    /// Reads a shader as GLSL compilers do: a lone carriage return ends a
    /// line, and bytes that are not UTF-8 are allowed inside comments (a
    /// Latin-1 author's name). Both become ASCII of the same length, so
    /// every offset, line and column stays that of the file.
    pub fn read_shader(path: &Path) -> Result<Self, String> {
        let bytes = read_bounded(path, MAX_TEXT_BYTES)?;
        shader_text(bytes)
            .map(|text| Self::new(path, text))
            .map_err(|(at, text)| {
                let (line, col) = line_col(&text, at);
                format!(
                    "{}:{line}:{col}: cannot read: a byte that is not UTF-8 outside a comment \
                 (GLSL allows other characters only in comments)",
                    path.display()
                )
            })
    }

    /// A shader held in memory, its lines ended as [`Self::read_shader`]
    /// ends a file's (a lone carriage return ends a line).
    pub fn shader(path: impl Into<PathBuf>, text: impl Into<String>) -> Self {
        let text = shader_text(text.into().into_bytes()).expect("a String is UTF-8");
        Self::new(path, text)
    }

    /// Display name used in diagnostics.
    pub fn name(&self) -> String {
        self.path.display().to_string()
    }

    /// 1-based line and column of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        line_col(&self.text, offset)
    }
}

/// A shader's bytes as text (see [`SourceFile::read_shader`]); the error is
/// the offset of a byte that is not UTF-8 outside a comment, with the text
/// up to there for its line.
fn shader_text(mut bytes: Vec<u8>) -> Result<String, (usize, String)> {
    for i in 0..bytes.len() {
        if bytes[i] == b'\r' && bytes.get(i + 1) != Some(&b'\n') {
            bytes[i] = b'\n';
        }
    }
    let bad = match std::str::from_utf8(&bytes) {
        Ok(_) => Vec::new(),
        Err(_) => invalid_bytes(&bytes),
    };
    if !bad.is_empty() {
        let comments = comment_ranges(&bytes);
        for &i in &bad {
            if !comments.iter().any(|r| r.contains(&i)) {
                let text = String::from_utf8_lossy(&bytes[..i]).into_owned();
                return Err((text.len(), text));
            }
            bytes[i] = b'?';
        }
    }
    Ok(String::from_utf8(bytes).expect("every invalid byte replaced"))
}

/// The offsets of the bytes that are not part of valid UTF-8.
fn invalid_bytes(bytes: &[u8]) -> Vec<usize> {
    let mut out = Vec::new();
    let mut at = 0;
    for chunk in bytes.utf8_chunks() {
        at += chunk.valid().len();
        out.extend(at..at + chunk.invalid().len());
        at += chunk.invalid().len();
    }
    out
}

/// The byte ranges of `//` and `/* */` comments (a `/*` left open runs to
/// the end).
fn comment_ranges(b: &[u8]) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i + 1 < b.len() {
        match (b[i], b[i + 1]) {
            (b'/', b'/') => {
                let end = b[i..]
                    .iter()
                    .position(|c| *c == b'\n')
                    .map_or(b.len(), |n| i + n);
                out.push(i..end);
                i = end;
            }
            (b'/', b'*') => {
                let end = b[i + 2..]
                    .windows(2)
                    .position(|w| w == b"*/")
                    .map_or(b.len(), |n| i + 2 + n + 2);
                out.push(i..end);
                i = end;
            }
            _ => i += 1,
        }
    }
    out
}

/// The largest text file read (a shader, a scene, a manifest, a case
/// table): far above any real one, far below what would exhaust memory.
pub const MAX_TEXT_BYTES: u64 = 16 << 20;

/// Reads a regular file of at most `limit` bytes; anything else (missing,
/// a folder, a FIFO, a device, a socket, larger) is an error naming the
/// file. The type is checked before the file is opened (opening a FIFO
/// blocks), and the read stops after `limit` bytes whatever the metadata
/// said.
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let name = path.display();
    let meta = std::fs::metadata(path).map_err(|e| format!("{name}: cannot read: {e}"))?;
    if !meta.is_file() {
        let what = if meta.is_dir() {
            "a folder"
        } else {
            "a device, a FIFO or a socket"
        };
        return Err(format!("{name}: cannot read: {what}, not a regular file"));
    }
    let too_big = || format!("{name}: cannot read: larger than the {limit}-byte limit");
    if meta.len() > limit {
        return Err(too_big());
    }
    let file = std::fs::File::open(path).map_err(|e| format!("{name}: cannot read: {e}"))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{name}: cannot read: {e}"))?;
    if bytes.len() as u64 > limit {
        return Err(too_big());
    }
    Ok(bytes)
}

/// 1-based line and column of a byte offset in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = offset - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

/// A macro the preprocessor expanded somewhere.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MacroRecord {
    pub name: String,
    /// Where it is defined: index into [`Origin::files`], byte offset.
    pub file: u32,
    pub at: usize,
}

/// A piece of preprocessed text and where it was written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OriginSpan {
    pub out: Range<usize>,
    pub file: u32,
    pub at: usize,
    /// Copied byte for byte (else generated for the place `at`: a macro's
    /// expansion at its invocation, or a separator).
    pub copied: bool,
    /// The macro whose expansion produced it.
    pub expansion: Option<u32>,
}

/// Where each byte of a preprocessed text was written: in the file
/// itself (`files[0]`) or in one it includes.
#[derive(Debug, Clone, Default)]
pub struct Origin {
    pub files: Vec<SourceFile>,
    pub spans: Vec<OriginSpan>,
    pub macros: Vec<MacroRecord>,
}

impl Origin {
    fn span(&self, offset: usize) -> Option<&OriginSpan> {
        let i = self.spans.partition_point(|s| s.out.end <= offset);
        self.spans.get(i).or(self.spans.last())
    }

    /// The file and offset a preprocessed offset was written at.
    pub fn original(&self, offset: usize) -> (u32, usize) {
        match self.span(offset) {
            Some(s) if s.copied => {
                let d = offset.saturating_sub(s.out.start).min(s.out.len());
                (s.file, s.at + d)
            }
            Some(s) => (s.file, s.at),
            None => (0, 0),
        }
    }

    /// The length of what an expansion's location covers: the macro's
    /// name at its call.
    fn call_len(&self, offset: usize) -> Option<usize> {
        let s = self.span(offset).filter(|s| !s.copied)?;
        Some(self.macros.get(s.expansion? as usize)?.name.len())
    }

    /// The original location of a preprocessed range: the physical line
    /// of the file the user wrote (a `#line` renumbers `__LINE__` only,
    /// so that the line reported is the line of the excerpt shown).
    pub fn locate(&self, range: Range<usize>) -> Location {
        let (file, start) = self.original(range.start);
        let (end_file, end) = self.original(range.end.saturating_sub(1).max(range.start));
        let f = &self.files[file as usize];
        let end = match self.call_len(range.start) {
            Some(n) => start + n,
            None if end_file == file && end >= start => end + 1,
            None => start + 1,
        };
        Location::new(f, start..end.min(f.text.len()).max(start))
    }

    /// The macro whose expansion a location (in an original file) is in.
    pub fn macro_at(&self, loc: &Location) -> Option<(&MacroRecord, Location)> {
        let file = self.files.iter().position(|f| f.name() == loc.file)? as u32;
        let at = loc.range.start;
        let s = self.spans.iter().find(|s| {
            let here = if s.copied {
                (s.at..s.at + s.out.len()).contains(&at)
            } else {
                s.at == at
            };
            s.expansion.is_some() && s.file == file && here
        })?;
        let m = &self.macros[s.expansion? as usize];
        let f = &self.files[m.file as usize];
        Some((m, Location::new(f, m.at..m.at + m.name.len())))
    }
}

/// One piece of rewritten text and where it came from.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Segment {
    /// Byte range in the rewritten text.
    out: Range<usize>,
    /// Start of the original text it was copied from, or that it was generated for.
    orig: usize,
    /// True when the bytes were copied one for one (offsets inside map linearly).
    copied: bool,
}

/// Maps byte offsets of rewritten text to byte offsets of the original.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SourceMap {
    segments: Vec<Segment>,
}

impl SourceMap {
    pub(crate) fn push_copied(&mut self, out: Range<usize>, orig: usize) {
        if !out.is_empty() {
            self.segments.push(Segment {
                out,
                orig,
                copied: true,
            });
        }
    }

    pub(crate) fn push_generated(&mut self, out: Range<usize>, orig: usize) {
        if !out.is_empty() {
            self.segments.push(Segment {
                out,
                orig,
                copied: false,
            });
        }
    }

    /// The original offset of a rewritten offset.
    pub fn to_original(&self, offset: usize) -> usize {
        let i = self.segments.partition_point(|s| s.out.end <= offset);
        match self.segments.get(i).or(self.segments.last()) {
            Some(s) if s.copied => s.orig + offset.saturating_sub(s.out.start).min(s.out.len()),
            Some(s) => s.orig,
            None => 0,
        }
    }

    /// The original range of a rewritten range (never empty when the input is not).
    pub fn range_to_original(&self, range: Range<usize>) -> Range<usize> {
        let start = self.to_original(range.start);
        let end = self.to_original(range.end.saturating_sub(1).max(range.start)) + 1;
        start..end.max(start + usize::from(!range.is_empty()))
    }
}

/// A place in an original source file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Location {
    pub file: String,
    pub line: usize,
    pub column: usize,
    /// Byte range in the file (for rendering the excerpt).
    #[serde(skip)]
    pub range: Range<usize>,
}

impl Location {
    pub fn new(src: &SourceFile, range: Range<usize>) -> Self {
        if let Some(o) = &src.origin {
            return o.locate(range);
        }
        let (line, column) = src.line_col(range.start);
        Self {
            file: src.name(),
            line,
            column,
            range,
        }
    }

    /// A location with no excerpt (a whole file, or a file that could not be read).
    pub fn file(file: impl Into<String>) -> Self {
        Self {
            file: file.into(),
            line: 0,
            column: 0,
            range: 0..0,
        }
    }
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.line == 0 {
            write!(f, "{}", self.file)
        } else {
            write!(f, "{}:{}:{}", self.file, self.line, self.column)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_is_one_based() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }

    #[test]
    fn map_copied_and_generated_segments() {
        let mut map = SourceMap::default();
        map.push_copied(0..5, 0); // "abcde" copied
        map.push_generated(5..12, 5); // generated for original offset 5
        map.push_copied(12..20, 9);
        assert_eq!(map.to_original(3), 3);
        assert_eq!(map.to_original(7), 5);
        assert_eq!(map.to_original(13), 10);
        assert_eq!(map.range_to_original(12..14), 9..11);
    }
}
