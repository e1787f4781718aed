//! The preprocessor, the first stage of the data flow: `#define` (object-
//! and function-like macros, `##`), `#undef`, `#if`/`#ifdef`/`#ifndef`/
//! `#elif`/`#else`/`#endif`, `#error`, `#line`, `#include` (the including
//! file's folder, then the include path), and `__LINE__`, `__FILE__`,
//! `__VERSION__`, expanded before the port, because neither glsl-lang's
//! parser nor naga expands them.
//!
//! The expansion keeps every line where it was (`expand`), and the
//! result carries an [`crate::source::Origin`] that maps each byte back
//! to the file and line the user wrote, so every later diagnostic (the
//! port's, naga's) is reported there, inside a macro's expansion too.
//! `#version`, `#extension` and `#pragma` are passed through as written.
//! A word that is an identifier in the shader's version but a keyword in
//! the GLSL 450 the port targets (`sample` before 4.00, `buffer` before
//! 4.30, ...) is renamed `word_` here, where the tokens are.

mod expand;
mod expr;
mod lex;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::diag::{Code, Diagnostic, Location};
use crate::source::{Origin, SourceFile};

/// What a user passes to the preprocessor (`-I`, `-D`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Options {
    /// Folders searched for `#include` after the including file's own.
    pub include: Vec<PathBuf>,
    /// Macros defined before the first line (`NAME` or `NAME=VALUE`).
    pub defines: Vec<(String, String)>,
}

impl Options {
    /// Parses a `-D` argument: `NAME` (defined as 1) or `NAME=VALUE`.
    pub fn define(arg: &str) -> Result<(String, String), String> {
        let (name, value) = arg.split_once('=').unwrap_or((arg, "1"));
        let ident = name
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if ident {
            Ok((name.to_string(), value.to_string()))
        } else {
            Err(format!("`{arg}` is not NAME or NAME=VALUE"))
        }
    }
}

/// Whether a text needs the preprocessor at all: a directive other than
/// `#version`, `#extension`, `#pragma`, or a predefined macro's name.
fn needs(text: &str, opts: &Options) -> bool {
    !opts.defines.is_empty()
        || text.contains("__")
        || expand::has_newer_keyword(text)
        || text.lines().any(|l| {
            let l = l.trim_start();
            l.starts_with('#') && {
                let d = l[1..].trim_start();
                !["version", "extension", "pragma"]
                    .iter()
                    .any(|k| d.starts_with(k))
            }
        })
}

/// Expands a shader. The result is `src` itself when it has nothing to
/// expand; else its text expanded, with an origin for every byte. Either
/// way its directives are checked.
pub fn preprocess(src: &SourceFile, opts: &Options) -> Result<SourceFile, Vec<Diagnostic>> {
    // Every text is read, so that `#version` and `#extension` are checked
    // even where nothing is expanded.
    let mut pp = expand::Pp::new(src, opts);
    pp.file(0, false);
    if pp.diags.iter().any(Diagnostic::is_error) {
        return Err(pp.diags);
    }
    if !needs(&src.text, opts) {
        return Ok(src.clone());
    }
    let origin = Origin {
        files: pp.files,
        spans: pp.spans,
        macros: pp.records,
    };
    Ok(SourceFile {
        path: src.path.clone(),
        text: pp.out,
        origin: Some(Arc::new(origin)),
    })
}

/// Reads and expands a shader; the error is the reading's (bad input) or
/// the expansion's diagnostics, with the file as written.
pub fn read(path: &Path, opts: &Options) -> Result<SourceFile, ReadError> {
    let src = SourceFile::read_shader(path).map_err(|e| {
        ReadError::Io(Diagnostic::error(
            Code::InputIo,
            e,
            Location::file(path.display().to_string()),
        ))
    })?;
    preprocess(&src, opts).map_err(|d| ReadError::Shader(src, d))
}

/// Why [`read`] failed.
#[derive(Debug)]
pub enum ReadError {
    Io(Diagnostic),
    Shader(SourceFile, Vec<Diagnostic>),
}

/// The file an `#include` names, as the preprocessor and the OpenGL
/// oracle both resolve it: `"name"` in the including file's folder, then
/// each `-I` folder, `<name>` in the `-I` folders; the first that exists
/// (one that is not a regular file is then refused by its read). It must
/// lie in the shader's (`top`'s) own folder or an `-I` folder, after `..`
/// and links are resolved: a shader does not read the rest of the disk.
pub fn locate_include(
    including: &Path,
    top: &Path,
    name: &str,
    local: bool,
    opts: &Options,
) -> Result<PathBuf, String> {
    let mut dirs: Vec<PathBuf> = Vec::new();
    if local {
        dirs.push(including.parent().map(PathBuf::from).unwrap_or_default());
    }
    dirs.extend(opts.include.iter().cloned());
    let Some(path) = dirs.iter().map(|d| d.join(name)).find(|p| p.exists()) else {
        let searched: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
        return Err(format!(
            "cannot find `{name}` to include (searched: {})",
            if searched.is_empty() {
                "no include directory; pass one with -I".into()
            } else {
                searched.join(", ")
            }
        ));
    };
    let real = |p: &Path| std::fs::canonicalize(p).ok();
    let file = real(&path).ok_or_else(|| format!("cannot read `{name}`"))?;
    let top_dir = top.parent().map(|d| {
        if d.as_os_str().is_empty() {
            Path::new(".")
        } else {
            d
        }
    });
    let roots = top_dir
        .into_iter()
        .chain(opts.include.iter().map(PathBuf::as_path));
    if roots.filter_map(real).any(|r| file.starts_with(r)) {
        Ok(path)
    } else {
        Err(format!(
            "`{name}` lies outside the shader's folder and the -I folders: pass its \
             folder with -I to include it"
        ))
    }
}

/// Adds to each diagnostic inside a macro's expansion where the macro is
/// defined (its location is the call the user wrote).
pub fn explain(diags: &mut [Diagnostic], src: &SourceFile) {
    let Some(o) = &src.origin else {
        return;
    };
    for d in diags {
        if let Some((m, def)) = o.macro_at(&d.location) {
            let msg = format!("in the expansion of macro `{}`, defined here", m.name);
            if !d.related.iter().any(|r| r.message == msg) {
                d.related.push(crate::diag::Related {
                    location: def,
                    message: msg,
                });
            }
        }
    }
}

/// Where identifier `name` is written in `text`, comments skipped, by the
/// preprocessor's own tokens (for a later pass that looks for a name).
pub fn identifier_positions(text: &str, name: &str) -> Vec<usize> {
    lex::lex(text, 0)
        .iter()
        .filter(|t| t.kind == lex::Kind::Ident && &*t.text == name)
        .map(|t| t.at)
        .collect()
}
