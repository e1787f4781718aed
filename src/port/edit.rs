//! Splice edits on the original text at syntax-tree spans.
//!
//! Editing the text (rather than re-printing the tree) keeps the user's
//! comments and layout, and lets every byte of the result be traced back to
//! the original: copied bytes map one for one, generated text maps to the
//! construct it was generated for.

use std::ops::Range;

use crate::source::SourceMap;

#[derive(Debug, Clone)]
struct Edit {
    range: Range<usize>,
    /// Generated text, each piece attributed to an original offset.
    pieces: Vec<(String, usize)>,
    /// Order of creation, to keep insertions at one point in the order made.
    seq: usize,
}

/// Collects non-overlapping edits, then applies them in one pass.
#[derive(Debug)]
pub struct Editor<'a> {
    src: &'a str,
    edits: Vec<Edit>,
}

impl<'a> Editor<'a> {
    pub fn new(src: &'a str) -> Self {
        Self {
            src,
            edits: Vec::new(),
        }
    }

    /// Replaces `range` with `text`, attributed to the start of `range`.
    pub fn replace(&mut self, range: Range<usize>, text: impl Into<String>) {
        let origin = range.start;
        self.replace_from(range, text, origin);
    }

    /// Replaces `range` with `text` attributed to original offset `origin`.
    pub fn replace_from(&mut self, range: Range<usize>, text: impl Into<String>, origin: usize) {
        self.replace_pieces(range, vec![(text.into(), origin)]);
    }

    /// Replaces `range` with several pieces, each attributed to its own origin
    /// (a generated block whose members come from different declarations).
    pub fn replace_pieces(&mut self, range: Range<usize>, pieces: Vec<(String, usize)>) {
        let seq = self.edits.len();
        self.edits.push(Edit { range, pieces, seq });
    }

    /// Inserts `text` at `at`, attributed to original offset `origin`.
    pub fn insert(&mut self, at: usize, text: impl Into<String>, origin: usize) {
        self.replace_from(at..at, text, origin);
    }

    /// Applies the edits. Two rewrites of the same text are a bug of the
    /// port; they are returned as the original offset where they meet rather
    /// than a panic.
    pub fn apply(mut self) -> Result<(String, SourceMap), usize> {
        self.edits
            .sort_by_key(|e| (e.range.start, e.range.end > e.range.start, e.seq));
        let mut out = String::with_capacity(self.src.len() + 256);
        let mut map = SourceMap::default();
        let mut pos = 0;
        for e in &self.edits {
            if e.range.start < pos {
                return Err(e.range.start);
            }
            let start = out.len();
            out.push_str(&self.src[pos..e.range.start]);
            map.push_copied(start..out.len(), pos);
            for (text, origin) in &e.pieces {
                let start = out.len();
                out.push_str(text);
                map.push_generated(start..out.len(), *origin);
            }
            pos = e.range.end;
        }
        let start = out.len();
        out.push_str(&self.src[pos..]);
        map.push_copied(start..out.len(), pos);
        Ok((out, map))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlapping_edits_are_an_error() {
        let mut ed = Editor::new("in vec3 a;");
        ed.replace(0..6, "x");
        ed.replace(3..7, "y");
        assert_eq!(ed.apply().unwrap_err(), 3);
    }

    #[test]
    fn edits_apply_in_order_and_map_back() {
        let src = "in vec3 a;\nout vec3 b;\n";
        let mut ed = Editor::new(src);
        ed.insert(0, "#version 450\n", 0);
        ed.replace(0..2, "layout(location = 0) in");
        let (out, map) = ed.apply().unwrap();
        assert_eq!(
            out,
            "#version 450\nlayout(location = 0) in vec3 a;\nout vec3 b;\n"
        );
        let b = out.find("\nout").unwrap() + 1;
        assert_eq!(map.to_original(b), src.find("\nout").unwrap() + 1);
        assert_eq!(map.to_original(3), 0);
    }
}
