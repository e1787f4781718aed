//! Source files and the map from rewritten text back to what the user wrote.
//!
//! Every stage that rewrites text (the port) produces a [`SourceMap`], so that
//! diagnostics raised against the rewritten text (by naga) can be reported at
//! the file and line of the original source.

use std::ops::Range;
use std::path::{Path, PathBuf};

/// A shader file as the user wrote it.
#[derive(Debug, Clone)]
pub struct SourceFile {
    /// Path as given by the user (used verbatim in diagnostics).
    pub path: PathBuf,
    pub text: String,
}

impl SourceFile {
    pub fn new(path: impl Into<PathBuf>, text: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            text: text.into(),
        }
    }

    /// Reads a file; the error names the file.
    pub fn read(path: &Path) -> Result<Self, String> {
        std::fs::read_to_string(path)
            .map(|text| Self::new(path, text))
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))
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

/// 1-based line and column of a byte offset in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = offset - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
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
