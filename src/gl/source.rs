//! A shader's text as the GL driver compiles it: the file as written, with
//! only `#include` expanded (GL has none) and `-D` macros defined after
//! `#version`. Each included file is its own GLSL *source string*, marked
//! with `#line N S` (GLSL 4.60 section 3.4), so the driver's log names the
//! string and line of the file the user wrote ([`super::parse_log`]).

use std::path::{Path, PathBuf};

use crate::preprocess::{locate_include, Options};

/// How deep and how many includes: the preprocessor's limits.
const MAX_DEPTH: usize = 16;
const MAX_INCLUDES: usize = 256;

/// A composed shader: its text, and the file of each source string
/// (string 0 the shader itself).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Composed {
    pub text: String,
    pub files: Vec<PathBuf>,
}

/// Composes `path` (read as the preprocessor reads it: a regular file of
/// bounded size). The error is the reason and the file and line that
/// gave it.
pub fn compose(path: &Path, opts: &Options) -> Result<Composed, (PathBuf, usize, String)> {
    let mut c = Composer {
        top: path.to_path_buf(),
        opts,
        files: Vec::new(),
        out: String::new(),
    };
    c.file(path, 0)?;
    Ok(Composed {
        text: c.out,
        files: c.files,
    })
}

struct Composer<'a> {
    top: PathBuf,
    opts: &'a Options,
    files: Vec<PathBuf>,
    out: String,
}

/// The name an `#include` line names, and whether it is `"local"`.
fn include_of(line: &str) -> Option<(&str, bool)> {
    let rest = line.trim_start().strip_prefix('#')?.trim_start();
    let arg = rest.strip_prefix("include")?.trim();
    match (arg.chars().next(), arg.chars().last()) {
        (Some('"'), Some('"')) if arg.len() >= 2 => Some((&arg[1..arg.len() - 1], true)),
        (Some('<'), Some('>')) if arg.len() >= 2 => Some((&arg[1..arg.len() - 1], false)),
        _ => None,
    }
}

fn is_version(line: &str) -> bool {
    line.trim_start()
        .strip_prefix('#')
        .is_some_and(|r| r.trim_start().starts_with("version"))
}

impl Composer<'_> {
    fn file(&mut self, path: &Path, depth: usize) -> Result<(), (PathBuf, usize, String)> {
        let text = crate::source::SourceFile::read_shader(path)
            .map_err(|e| (path.to_path_buf(), 0, e))?
            .text;
        let string = self.files.len();
        self.files.push(path.to_path_buf());
        let mut in_comment = false;
        for (n, line) in text.lines().enumerate() {
            let number = n + 1;
            let include = (!in_comment).then(|| include_of(line)).flatten();
            in_comment = comment_state(line, in_comment);
            match include {
                Some((name, local)) => {
                    if depth >= MAX_DEPTH || self.files.len() >= MAX_INCLUDES {
                        return Err((path.to_path_buf(), number, "too many includes".into()));
                    }
                    let found = locate_include(path, &self.top, name, local, self.opts)
                        .map_err(|e| (path.to_path_buf(), number, e))?;
                    self.out
                        .push_str(&format!("#line 1 {}\n", self.files.len()));
                    self.file(&found, depth + 1)?;
                    self.out
                        .push_str(&format!("#line {} {string}\n", number + 1));
                }
                None => {
                    self.out.push_str(line);
                    self.out.push('\n');
                    if string == 0 && is_version(line) && !self.opts.defines.is_empty() {
                        for (name, value) in &self.opts.defines {
                            self.out.push_str(&format!("#define {name} {value}\n"));
                        }
                        self.out.push_str(&format!("#line {} 0\n", number + 1));
                    }
                }
            }
        }
        Ok(())
    }
}

/// Whether a block comment is open at the end of `line`, given whether one
/// was open at its start (line comments and strings aside: GLSL has no
/// strings).
fn comment_state(line: &str, mut open: bool) -> bool {
    let b = line.as_bytes();
    let mut i = 0;
    while i + 1 < b.len() {
        match (open, b[i], b[i + 1]) {
            (false, b'/', b'/') => return false,
            (false, b'/', b'*') => {
                open = true;
                i += 1;
            }
            (true, b'*', b'/') => {
                open = false;
                i += 1;
            }
            _ => {}
        }
        i += 1;
    }
    open
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn includes_become_source_strings_and_defines_follow_the_version() {
        let dir = tempfile::tempdir().unwrap();
        let lib = dir.path().join("lib.glsl");
        std::fs::write(&lib, "float k() { return 1.0; }\n").unwrap();
        let shader = dir.path().join("s.frag");
        std::fs::write(
            &shader,
            "#version 330\n/* #include \"no.glsl\" */\n#include \"lib.glsl\"\nout vec4 c;\n",
        )
        .unwrap();
        let opts = Options {
            include: Vec::new(),
            defines: vec![("N".into(), "2".into())],
        };
        let c = compose(&shader, &opts).unwrap();
        assert_eq!(
            c.text,
            "#version 330\n#define N 2\n#line 2 0\n/* #include \"no.glsl\" */\n#line 1 1\n\
             float k() { return 1.0; }\n#line 4 0\nout vec4 c;\n"
        );
        assert_eq!(c.files, vec![shader.clone(), lib]);
        // Outside the shader's folder: refused, at the line of the include.
        std::fs::write(&shader, "#version 330\n#include \"../../etc/passwd\"\n").unwrap();
        let (file, line, e) = compose(&shader, &opts).unwrap_err();
        assert_eq!((file, line), (shader, 2));
        assert!(e.contains("outside") || e.contains("cannot find"), "{e}");
    }
}
