//! Preprocessing tokens of GLSL (section 3.3 of the GLSL 4.60 specification):
//! what the directives and the macro expander work on. Whitespace and
//! comments are tokens too, so an unexpanded line is written back byte for
//! byte.

use std::ops::Range;
use std::rc::Rc;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Ident,
    Number,
    Punct,
    /// Spaces, tabs, a comment without a line break.
    Space,
    /// A block comment that spans lines (counts its line breaks).
    Comment,
    Newline,
    /// `\` at the end of a line: joins the lines of a directive.
    Splice,
}

/// A token and where it was written. Tokens of a macro's body carry the
/// place of the invocation instead (`generated`), so that a diagnostic in
/// an expansion points at the line the user wrote.
#[derive(Debug, Clone)]
pub struct Tok {
    pub kind: Kind,
    pub text: Rc<str>,
    pub file: u32,
    pub at: usize,
    pub generated: bool,
    /// The macros whose expansion produced it (not expanded again).
    pub hide: Rc<[u32]>,
}

impl Tok {
    pub fn is(&self, s: &str) -> bool {
        self.kind == Kind::Punct && &*self.text == s
    }

    pub fn is_space(&self) -> bool {
        matches!(self.kind, Kind::Space | Kind::Comment | Kind::Splice)
    }

    /// Line breaks inside the token.
    pub fn breaks(&self) -> usize {
        match self.kind {
            Kind::Newline | Kind::Splice => 1,
            Kind::Comment => self.text.matches('\n').count(),
            _ => 0,
        }
    }
}

const PUNCT3: [&str; 2] = ["<<=", ">>="];
const PUNCT2: [&str; 19] = [
    "##", "<<", ">>", "<=", ">=", "==", "!=", "&&", "||", "^^", "++", "--", "+=", "-=", "*=", "/=",
    "%=", "&=", "|=",
];

fn ident_start(c: u8) -> bool {
    c.is_ascii_alphabetic() || c == b'_'
}

fn ident_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// Splits `text` into tokens (every byte belongs to one).
pub fn lex(text: &str, file: u32) -> Vec<Tok> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let none: Rc<[u32]> = Rc::from(Vec::new());
    while i < b.len() {
        let (kind, end) = token_at(b, i);
        out.push(Tok {
            kind,
            text: Rc::from(&text[i..end]),
            file,
            at: i,
            generated: false,
            hide: none.clone(),
        });
        i = end;
    }
    out
}

fn token_at(b: &[u8], i: usize) -> (Kind, usize) {
    let c = b[i];
    let at = |k: usize| b.get(i + k).copied().unwrap_or(0);
    match c {
        b'\n' => (Kind::Newline, i + 1),
        b'\r' if at(1) == b'\n' => (Kind::Newline, i + 2),
        b'\\' if at(1) == b'\n' => (Kind::Splice, i + 2),
        b'\\' if at(1) == b'\r' && at(2) == b'\n' => (Kind::Splice, i + 3),
        b' ' | b'\t' | b'\r' | b'\x0b' | b'\x0c' => {
            let end = scan(b, i, |c| matches!(c, b' ' | b'\t' | b'\x0b' | b'\x0c')).max(i + 1);
            (Kind::Space, end)
        }
        b'/' if at(1) == b'/' => (Kind::Space, scan(b, i, |c| c != b'\n' && c != b'\r')),
        b'/' if at(1) == b'*' => {
            let end = find(b, i + 2, b"*/").map_or(b.len(), |e| e + 2);
            let kind = if b[i..end].contains(&b'\n') {
                Kind::Comment
            } else {
                Kind::Space
            };
            (kind, end)
        }
        c if ident_start(c) => (Kind::Ident, scan(b, i, ident_char)),
        c if c.is_ascii_digit() || (c == b'.' && at(1).is_ascii_digit()) => {
            (Kind::Number, number_end(b, i))
        }
        _ => (Kind::Punct, punct_end(b, i)),
    }
}

fn scan(b: &[u8], i: usize, f: impl Fn(u8) -> bool) -> usize {
    i + b[i..].iter().take_while(|&&c| f(c)).count()
}

fn find(b: &[u8], from: usize, pat: &[u8]) -> Option<usize> {
    b.get(from..)?
        .windows(pat.len())
        .position(|w| w == pat)
        .map(|p| p + from)
}

/// A pp-number: digits, letters, `.`, and a sign after an exponent.
fn number_end(b: &[u8], mut i: usize) -> usize {
    let start = i;
    while i < b.len() {
        let c = b[i];
        let signed = (c == b'+' || c == b'-')
            && i > start
            && matches!(b[i - 1], b'e' | b'E')
            && !b[start..i].starts_with(b"0x")
            && !b[start..i].starts_with(b"0X");
        if ident_char(c) || c == b'.' || signed {
            i += 1;
        } else {
            break;
        }
    }
    i
}

fn punct_end(b: &[u8], i: usize) -> usize {
    let rest = &b[i..];
    if PUNCT3.iter().any(|p| rest.starts_with(p.as_bytes())) {
        return i + 3;
    }
    if PUNCT2.iter().any(|p| rest.starts_with(p.as_bytes())) {
        return i + 2;
    }
    // One character (a whole UTF-8 sequence for non-ASCII bytes, which
    // the GLSL parser then rejects at its place).
    let len = match b[i] {
        c if c < 0x80 => 1,
        c if c >= 0xf0 => 4,
        c if c >= 0xe0 => 3,
        _ => 2,
    };
    (i + len).min(b.len())
}

/// The byte range of a token's text in its file.
pub fn range(t: &Tok) -> Range<usize> {
    t.at..t.at + t.text.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(s: &str) -> Vec<(Kind, String)> {
        lex(s, 0)
            .into_iter()
            .map(|t| (t.kind, t.text.to_string()))
            .collect()
    }

    #[test]
    fn every_byte_is_in_a_token() {
        let s = "#define F(x) ((x)<<=2) // c\nvec3 a = 1.5e-3 * F(b);\r\n/* a\n b */x";
        let text: String = lex(s, 0).iter().map(|t| &*t.text).collect();
        assert_eq!(text, s);
    }

    #[test]
    fn numbers_operators_and_comments() {
        let k = kinds("1.5e-3+x<<=/*\n*/\\\n");
        assert_eq!(k[0], (Kind::Number, "1.5e-3".into()));
        assert_eq!(k[1], (Kind::Punct, "+".into()));
        assert_eq!(k[3], (Kind::Punct, "<<=".into()));
        assert_eq!(k[4].0, Kind::Comment);
        assert_eq!(k[5].0, Kind::Splice);
    }
}
