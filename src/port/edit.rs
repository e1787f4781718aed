//! Splice edits on the original text at syntax-tree spans.
//!
//! Editing the text (rather than re-printing the tree) keeps the user's
//! comments and layout, and lets every byte of the result be traced back to
//! the original: copied bytes map one for one, generated text maps to the
//! construct it was generated for.
//!
//! Edits nest: a rewrite of a construct that contains another rewritten
//! construct (`gl_LightSource[int(gl_LightSource[0].diffuse.x)]`) copies
//! the inner text with [`Piece::Copy`], and the inner edits apply inside
//! that copy. Edits inside a range that is replaced without being copied
//! are dropped with it (a statement the port deletes). Only edits that
//! overlap without one containing the other are a bug of the port.

use std::ops::Range;

use crate::source::SourceMap;

/// A piece of an edit's replacement.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Piece {
    /// Generated text, attributed to an original offset.
    Text(String, usize),
    /// The original text of a range inside the edited one, with the edits
    /// that lie within it applied.
    Copy(Range<usize>),
}

#[derive(Debug, Clone)]
struct Edit {
    range: Range<usize>,
    pieces: Vec<Piece>,
    /// Order of creation, to keep insertions at one point in the order made.
    seq: usize,
}

impl Edit {
    fn is_insertion(&self) -> bool {
        self.range.is_empty()
    }

    /// Whether `inner` lies within this edit's range and is replaced by it
    /// (an insertion at either end stays outside).
    fn contains(&self, inner: &Edit) -> bool {
        !self.is_insertion()
            && self.range.start <= inner.range.start
            && inner.range.end <= self.range.end
            && !(inner.is_insertion()
                && (inner.range.start == self.range.start || inner.range.start == self.range.end))
    }
}

/// Collects edits, then applies them in one pass.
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
        let pieces = pieces.into_iter().map(|(t, o)| Piece::Text(t, o)).collect();
        self.replace_with(range, pieces);
    }

    /// Replaces `range` with generated text and copies of ranges inside it.
    pub fn replace_with(&mut self, range: Range<usize>, pieces: Vec<Piece>) {
        let seq = self.edits.len();
        self.edits.push(Edit { range, pieces, seq });
    }

    /// Inserts `text` at `at`, attributed to original offset `origin`.
    pub fn insert(&mut self, at: usize, text: impl Into<String>, origin: usize) {
        self.replace_from(at..at, text, origin);
    }

    /// Applies the edits. Two edits that overlap without one containing
    /// the other are a bug of the port; they are returned as the original
    /// offset where they meet rather than a panic.
    pub fn apply(mut self) -> Result<(String, SourceMap), usize> {
        // Insertions first at a point, then the longest edit (the outer).
        self.edits.sort_by_key(|e| {
            (
                e.range.start,
                !e.is_insertion(),
                std::cmp::Reverse(e.range.end),
                e.seq,
            )
        });
        let mut out = Render {
            src: self.src,
            text: String::with_capacity(self.src.len() + 256),
            map: SourceMap::default(),
        };
        out.range(0..self.src.len(), &self.edits)?;
        Ok((out.text, out.map))
    }
}

struct Render<'a> {
    src: &'a str,
    text: String,
    map: SourceMap,
}

impl Render<'_> {
    fn copy(&mut self, range: Range<usize>) {
        let start = self.text.len();
        self.text.push_str(&self.src[range.clone()]);
        self.map.push_copied(start..self.text.len(), range.start);
    }

    /// The original `range` with `edits` (sorted, all within it) applied.
    fn range(&mut self, range: Range<usize>, edits: &[Edit]) -> Result<(), usize> {
        let mut pos = range.start;
        let mut i = 0;
        while i < edits.len() {
            let e = &edits[i];
            if e.range.start < pos {
                return Err(e.range.start);
            }
            self.copy(pos..e.range.start);
            let mut j = i + 1;
            while j < edits.len() && !e.is_insertion() && edits[j].range.start < e.range.end {
                if !e.contains(&edits[j]) {
                    return Err(edits[j].range.start);
                }
                j += 1;
            }
            let inner = &edits[i + 1..j];
            for piece in &e.pieces {
                match piece {
                    Piece::Text(text, origin) => {
                        let start = self.text.len();
                        self.text.push_str(text);
                        self.map.push_generated(start..self.text.len(), *origin);
                    }
                    Piece::Copy(r) => {
                        let within: Vec<Edit> = inner
                            .iter()
                            .filter(|x| r.start <= x.range.start && x.range.end <= r.end)
                            .cloned()
                            .collect();
                        self.range(r.clone(), &within)?;
                    }
                }
            }
            pos = e.range.end;
            i = j;
        }
        self.copy(pos..range.end);
        Ok(())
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

    #[test]
    fn an_edit_inside_a_copied_range_applies_inside_the_copy() {
        let src = "L[int(L[0].d.x)].d";
        let mut ed = Editor::new(src);
        // The outer rewrite copies its index; the inner one is rewritten in it.
        ed.replace_with(
            0..src.len(),
            vec![
                Piece::Text("ls.d[".into(), 0),
                Piece::Copy(2..15),
                Piece::Text("]".into(), 0),
            ],
        );
        ed.replace(6..12, "ls.d[0]");
        let (out, map) = ed.apply().unwrap();
        assert_eq!(out, "ls.d[int(ls.d[0].x)]");
        // The copied `int(` maps to itself.
        let at = out.find("int(").unwrap();
        assert_eq!(map.to_original(at), 2);
    }

    #[test]
    fn an_edit_inside_a_replaced_range_goes_with_it() {
        let src = "a = 10.0 * gl_Color.x; b;";
        let mut ed = Editor::new(src);
        ed.replace(11..19, "Color");
        ed.replace(0..22, "/* dropped */");
        ed.insert(22, " /* after */", 22);
        let (out, _) = ed.apply().unwrap();
        assert_eq!(out, "/* dropped */ /* after */ b;");
    }
}
