//! Translating shaders, from files or from memory, alone or as a program.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::diag::{Code, Diagnostic, Location};
use crate::layout::ProgramLayout;
use crate::port::{PortOptions, Rewrite};
use crate::program::{Program, ProgramStage};
use crate::source::SourceFile;
use crate::Stage;

use super::Diagnostics;

/// A shader to translate: its text, the stage it is, and the path that
/// names it in diagnostics and anchors its `#include`s.
#[derive(Debug, Clone)]
pub struct Shader {
    /// Which stage the text is.
    pub stage: Stage,
    /// The text, and the path that names it.
    pub source: SourceFile,
}

impl Shader {
    /// A shader in memory. `name` need not exist: it is what diagnostics
    /// call the text, and where relative `#include`s are looked for. Its
    /// lines end as a file's do (a lone carriage return ends one).
    pub fn new(name: impl Into<PathBuf>, stage: Stage, text: impl Into<String>) -> Shader {
        Shader {
            stage,
            source: SourceFile::shader(name, text),
        }
    }

    /// A text in memory is held to the size of a file that may be read.
    fn within_limit(&self) -> Result<(), Diagnostics> {
        let limit = crate::source::MAX_TEXT_BYTES;
        if self.source.text.len() as u64 <= limit {
            return Ok(());
        }
        let name = self.source.name();
        let msg = format!("{name}: cannot read: larger than the {limit}-byte limit");
        let d = Diagnostic::error(Code::InputIo, msg, Location::file(name));
        Err(Diagnostics::new(vec![d]))
    }

    /// Reads a shader file; its stage comes from the extension (`.vert`,
    /// `.frag`, `.vs`, `.fs`, ...).
    pub fn read(path: impl AsRef<Path>) -> Result<Shader, Diagnostics> {
        let path = path.as_ref();
        let at = Location::file(path.display().to_string());
        let stage = Stage::from_path(path)
            .ok_or_else(|| Diagnostics::new(vec![crate::jobs::unknown_stage(path)]))?;
        let source = SourceFile::read_shader(path)
            .map_err(|e| Diagnostics::new(vec![Diagnostic::error(Code::InputIo, e, at)]))?;
        Ok(Shader { stage, source })
    }
}

/// How to translate: the preprocessor's include folders and macros (the
/// preprocessor always runs, as a GL driver's would).
#[derive(Debug, Clone, Default)]
pub struct TranslateOptions {
    /// Folders `#include` looks in after the including file's own.
    pub include: Vec<PathBuf>,
    /// `NAME` to value, as `-D NAME=VALUE`.
    pub defines: Vec<(String, String)>,
}

impl TranslateOptions {
    fn port(&self) -> PortOptions {
        let mut o = PortOptions::default();
        o.preprocess.include = self.include.clone();
        o.preprocess.defines = self.defines.clone();
        o
    }
}

/// One shader translated.
#[derive(Debug, Clone, Serialize)]
pub struct Translated {
    /// The file as named by the [`Shader`].
    pub file: String,
    /// The stage translated.
    pub stage: Stage,
    /// The WGSL written, read back by naga's WGSL front end and validated.
    pub wgsl: String,
    /// SPIR-V words (not serialized: binary).
    #[serde(skip)]
    pub spirv: Vec<u32>,
    /// What the port rewrote, each at the line it came from.
    pub rewrites: Vec<Rewrite>,
    /// The port's warnings, at the lines of the original source.
    pub warnings: Vec<Diagnostic>,
}

/// Both stages of a program, translated together: their uniform blocks
/// get distinct bindings and their varyings one location each.
#[derive(Debug, Clone, Serialize)]
pub struct ProgramTranslation {
    /// The vertex stage, its bindings and locations linked with the fragment's.
    pub vertex: Translated,
    /// The fragment stage.
    pub fragment: Translated,
    /// Uniform blocks as GL lays them out against what the WGSL reads, and
    /// the stage interface.
    pub layout: ProgramLayout,
}

/// Ports and translates one shader on its own. `Err`: why it does not
/// translate, each diagnostic at the line the user wrote.
pub fn translate(shader: &Shader, opts: &TranslateOptions) -> Result<Translated, Diagnostics> {
    shader.within_limit()?;
    let p = Program::of_source(&shader.source, shader.stage, opts.port());
    let stage = p.stage(shader.stage);
    translated(stage, shader).map_err(|d| Diagnostics::with_sources(d, &[&shader.source]))
}

/// Ports and translates a vertex and a fragment shader as one program,
/// and checks its layout (`layout` errors fail it too).
pub fn translate_program(
    vertex: &Shader,
    fragment: &Shader,
    opts: &TranslateOptions,
) -> Result<ProgramTranslation, Diagnostics> {
    vertex.within_limit()?;
    fragment.within_limit()?;
    let sources = [&vertex.source, &fragment.source];
    for (s, want) in [(vertex, Stage::Vertex), (fragment, Stage::Fragment)] {
        if s.stage != want {
            let msg = format!(
                "expected a {} shader, got a {} one",
                want.name(),
                s.stage.name()
            );
            let d = Diagnostic::error(Code::InputStage, msg, Location::file(s.source.name()));
            return Err(Diagnostics::new(vec![d]));
        }
    }
    let name = program_name(&vertex.source.path);
    let p = Program::of_sources(&name, &vertex.source, &fragment.source, opts.port());
    let v = translated(&p.vertex, vertex);
    let f = translated(&p.fragment, fragment);
    let (v, f) = match (v, f) {
        (Ok(v), Ok(f)) => (v, f),
        (v, f) => {
            let errs = [v.err(), f.err()].into_iter().flatten().flatten().collect();
            return Err(Diagnostics::with_sources(errs, &sources));
        }
    };
    let layout = crate::jobs::layout_program(&p, false);
    if layout.diagnostics.iter().any(Diagnostic::is_error) {
        let errs = layout.diagnostics.iter().filter(|d| d.is_error()).cloned();
        return Err(Diagnostics::with_sources(errs.collect(), &sources));
    }
    Ok(ProgramTranslation {
        vertex: v,
        fragment: f,
        layout,
    })
}

fn program_name(vertex: &Path) -> String {
    vertex
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "program".into())
}

fn translated(s: &ProgramStage, shader: &Shader) -> Result<Translated, Vec<Diagnostic>> {
    let errors: Vec<Diagnostic> = s.errors().cloned().collect();
    match (&s.ported, &s.translation) {
        (Some(p), Some(t)) if errors.is_empty() => Ok(Translated {
            file: shader.source.name(),
            stage: shader.stage,
            wgsl: t.wgsl.clone(),
            spirv: t.spirv.clone(),
            rewrites: p.rewrites.clone(),
            warnings: s.diagnostics.clone(),
        }),
        _ => Err(errors),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const VERT: &str = "#version 330 core\nin vec3 aPos;\nout vec3 n;\nout vec2 uv;\n\
        uniform mat4 mvp;\nvoid main() { n = aPos; uv = aPos.xy; gl_Position = mvp * vec4(aPos, 1.0); }\n";
    const FRAG: &str = "#version 330 core\nin vec2 uv;\nin vec3 n;\nout vec4 c;\n\
        uniform vec4 tint;\nvoid main() { c = tint * vec4(n, uv.x); }\n";

    fn program() -> ProgramTranslation {
        let v = Shader::new("mem/p.vert", Stage::Vertex, VERT);
        let f = Shader::new("mem/p.frag", Stage::Fragment, FRAG);
        translate_program(&v, &f, &TranslateOptions::default()).unwrap()
    }

    #[test]
    fn a_program_s_stages_get_distinct_bindings_and_shared_locations() {
        let p = program();
        let binding = |wgsl: &str| {
            let at = wgsl.find("@binding(").expect("a uniform block") + 9;
            wgsl[at..].split(')').next().unwrap().to_string()
        };
        assert_ne!(binding(&p.vertex.wgsl), binding(&p.fragment.wgsl));
        // `uv` is the vertex stage's second output and the fragment
        // stage's first input: one location in both.
        let loc = |wgsl: &str, name: &str| {
            wgsl.split("@location(")
                .skip(1)
                .find_map(|s| {
                    let (n, rest) = s.split_once(") ")?;
                    rest.starts_with(&format!("{name}: "))
                        .then(|| n.to_string())
                })
                .unwrap_or_else(|| panic!("{name} in\n{wgsl}"))
        };
        assert_eq!(loc(&p.vertex.wgsl, "uv"), loc(&p.fragment.wgsl, "uv"));
        assert_eq!(loc(&p.vertex.wgsl, "n"), loc(&p.fragment.wgsl, "n"));
        assert!(p.layout.diagnostics.iter().all(|d| !d.is_error()));
    }

    #[test]
    fn the_preprocessor_runs_on_a_shader_in_memory() {
        let text = "#version 330 core\n#define K 0.5\nout vec4 c;\nvoid main() { c = vec4(K); }\n";
        let s = Shader::new("mem/k.frag", Stage::Fragment, text);
        let out = translate(&s, &TranslateOptions::default()).unwrap();
        assert!(out.wgsl.contains("0.5"), "{}", out.wgsl);
        let opts = TranslateOptions {
            defines: vec![("K".into(), "0.25".into())],
            ..Default::default()
        };
        let text = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(K); }\n";
        let s = Shader::new("mem/k.frag", Stage::Fragment, text);
        let out = translate(&s, &opts).unwrap();
        assert!(out.wgsl.contains("0.25"), "{}", out.wgsl);
    }

    #[test]
    fn errors_name_the_file_and_line_and_their_category() {
        let s = Shader::new(
            "mem/bad.frag",
            Stage::Fragment,
            "#version 330 core\n\nvoid main() { y = 1.0; }\n",
        );
        let err = translate(&s, &TranslateOptions::default()).unwrap_err();
        assert_eq!(err.category(), Some(crate::diag::Category::Shader));
        let text = err.to_string();
        assert!(text.contains("mem/bad.frag:3"), "{text}");
        assert!(text.contains("y = 1.0"), "the excerpt of the line: {text}");
    }

    #[test]
    fn a_text_in_memory_ends_its_lines_and_is_held_to_its_size_as_a_file_is() {
        let text = "#version 330 core\rout vec4 c;\r\rvoid main() { c = y; }\r";
        let s = Shader::new("mem/cr.frag", Stage::Fragment, text);
        let err = translate(&s, &TranslateOptions::default()).unwrap_err();
        assert!(err.to_string().contains("mem/cr.frag:4"), "{err}");
        let mut big = String::from("#version 330 core\nvoid main() {}\n");
        big.push_str(&" ".repeat(crate::source::MAX_TEXT_BYTES as usize));
        let s = Shader::new("mem/big.frag", Stage::Fragment, big);
        let err = translate(&s, &TranslateOptions::default()).unwrap_err();
        assert_eq!(err.category(), Some(crate::diag::Category::Input));
        assert!(
            err.to_string()
                .contains("mem/big.frag: cannot read: larger than"),
            "{err}"
        );
    }

    #[test]
    fn a_stage_in_the_wrong_place_or_a_file_with_no_stage_is_bad_input() {
        let v = Shader::new("mem/p.vert", Stage::Vertex, VERT);
        let err = translate_program(&v, &v, &TranslateOptions::default()).unwrap_err();
        assert_eq!(err.category(), Some(crate::diag::Category::Input));
        assert!(
            err.to_string().contains("expected a fragment shader"),
            "{err}"
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("shader.glsl");
        std::fs::write(&path, FRAG).unwrap();
        let err = Shader::read(&path).unwrap_err();
        assert_eq!(err.category(), Some(crate::diag::Category::Input));
        assert!(err.to_string().contains("shader.glsl"), "{err}");
        let err = Shader::read(dir.path().join("missing.frag")).unwrap_err();
        assert!(err.to_string().contains("missing.frag"), "{err}");
    }
}
