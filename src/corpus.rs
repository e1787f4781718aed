//! The corpus manifest (`glsl/programs.toml`): which vertex and fragment
//! shaders form a program, what lighting model each implements, and what the
//! tool is expected to find where the notes' own listing is defective.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::diag::{Diagnostic, Location};
pub use crate::model::quantity::Quantity;
pub use crate::model::{
    AlphaOut, Ambient, CutoffTest, GlModel, Guard, LightKind, LightingModel, Shading, SpecularForm,
    SpecularGate, Term, TextureMode, TextureModel,
};
use crate::source::SourceFile;
use crate::Stage;

pub const MANIFEST_NAME: &str = "programs.toml";

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Default sources of uniform block members for every program
    /// (`"Block.member" = source`), overridden per program and per scene.
    #[serde(default)]
    pub uniforms: BTreeMap<String, UniformSource>,
    /// Vertex input name to mesh attribute (`position`, `normal`).
    #[serde(default)]
    pub attributes: BTreeMap<String, String>,
    #[serde(rename = "program", default)]
    pub programs: Vec<ProgramSpec>,
    /// Directory the manifest was read from (shader paths are relative to it).
    #[serde(skip)]
    pub dir: PathBuf,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ProgramSpec {
    pub name: String,
    /// Where the program comes from (a section of the course notes).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub section: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub title: String,
    pub vertex: String,
    pub fragment: String,
    /// The lighting model the program implements, for the CPU reference;
    /// a program without one is checked by the other oracles only.
    #[serde(default)]
    pub model: Option<LightingModel>,
    /// Fragment input (`normalV`, or `Data.normal` for a block member) to the
    /// vertex output it reads, where the names differ.
    #[serde(default)]
    pub varyings: BTreeMap<String, String>,
    /// A known defect of the listing, reported as expected.
    #[serde(default)]
    pub expect: Option<Expectation>,
    /// Uniform sources of this program, over the manifest's defaults.
    #[serde(default)]
    pub uniforms: BTreeMap<String, UniformSource>,
}

impl ProgramSpec {
    /// "section 3.3: Phong" as the manifest gives it, or the name alone.
    pub fn heading(&self) -> String {
        match (self.section.is_empty(), self.title.is_empty()) {
            (false, false) => format!("section {}: {}", self.section, self.title),
            (false, true) => format!("section {}", self.section),
            (true, false) => self.title.clone(),
            (true, true) => self.name.clone(),
        }
    }

    /// The lighting model, or why a command that evaluates it cannot run.
    pub fn model_or_error(&self, at: Location) -> Result<&LightingModel, Diagnostic> {
        self.model.as_ref().ok_or_else(|| {
            Diagnostic::error(
                crate::diag::Code::InputProgram,
                format!(
                    "program `{}` declares no lighting `model` in its manifest: the CPU \
                    reference has no equations to evaluate",
                    self.name
                ),
                at,
            )
            .with_note("declare one (see the manifest format in the README)")
        })
    }
}

/// Where a uniform member's value comes from: a scene quantity by name
/// (`pvm`, `normal_matrix`, `light.direction`, `light.spot_direction@camera`,
/// `material.diffuse`, ...; see [`Quantity`]), or a constant. A name is
/// parsed when the file is read, so a typo is an error at its line.
#[derive(Debug, Clone, PartialEq)]
pub enum UniformSource {
    Number(f64),
    Vector(Vec<f64>),
    Quantity(Quantity),
}

impl Serialize for UniformSource {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            UniformSource::Number(x) => s.serialize_f64(*x),
            UniformSource::Vector(v) => v.serialize(s),
            UniformSource::Quantity(q) => s.serialize_str(&q.to_string()),
        }
    }
}

impl<'de> Deserialize<'de> for UniformSource {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = UniformSource;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number, a list of numbers, or a quantity name such as \"pvm\"")
            }
            fn visit_f64<E>(self, x: f64) -> Result<UniformSource, E> {
                Ok(UniformSource::Number(x))
            }
            fn visit_i64<E>(self, x: i64) -> Result<UniformSource, E> {
                Ok(UniformSource::Number(x as f64))
            }
            fn visit_u64<E>(self, x: u64) -> Result<UniformSource, E> {
                Ok(UniformSource::Number(x as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<UniformSource, E> {
                v.parse().map(UniformSource::Quantity).map_err(E::custom)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut a: A,
            ) -> Result<UniformSource, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = a.next_element::<f64>()? {
                    v.push(x);
                }
                Ok(UniformSource::Vector(v))
            }
        }
        d.deserialize_any(V)
    }
}

#[derive(Debug, Clone, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Expectation {
    /// The stage whose translation must fail.
    pub file: String,
    pub line: usize,
    /// Diagnostic code expected there (e.g. `naga::validation`).
    pub code: String,
    pub reason: String,
}

impl Expectation {
    /// Whether a shader's diagnostics are the expected failure: this code at
    /// this line of this file.
    pub fn is_met_by(&self, diags: &[Diagnostic]) -> bool {
        diags.iter().any(|d| {
            d.is_error()
                && d.code == self.code
                && d.location.line == self.line
                && d.location.file.ends_with(&self.file)
        })
    }
}

impl Manifest {
    /// Reads a manifest. Errors name the file, the line and the field path.
    pub fn load(path: &Path) -> Result<Manifest, Diagnostic> {
        let src = SourceFile::read(path).map_err(|e| {
            Diagnostic::error(
                crate::diag::Code::ManifestIo,
                e,
                Location::file(path.display().to_string()),
            )
        })?;
        Self::parse(&src)
    }

    pub fn parse(src: &SourceFile) -> Result<Manifest, Diagnostic> {
        let mut m: Manifest = parse_toml(src, crate::diag::Code::ManifestParse)?;
        m.dir = src.path.parent().map(Path::to_path_buf).unwrap_or_default();
        m.check(src)?;
        Ok(m)
    }

    fn check(&self, src: &SourceFile) -> Result<(), Diagnostic> {
        let err = |msg: String| {
            Diagnostic::error(
                crate::diag::Code::ManifestInvalid,
                msg,
                Location::file(src.name()),
            )
        };
        if self.programs.is_empty() {
            return Err(err("the manifest declares no `[[program]]`".to_string()));
        }
        let mut seen = std::collections::BTreeSet::new();
        for p in &self.programs {
            if !seen.insert(&p.name) {
                return Err(err(format!("program `{}` is declared twice", p.name)));
            }
            for (file, stage) in [(&p.vertex, Stage::Vertex), (&p.fragment, Stage::Fragment)] {
                let path = self.dir.join(file);
                if !path.is_file() {
                    return Err(err(format!(
                        "program `{}`: {} shader `{}` does not exist",
                        p.name,
                        stage.name(),
                        path.display()
                    )));
                }
                if Stage::from_path(&path) != Some(stage) {
                    return Err(err(format!(
                        "program `{}`: `{file}` is not a {} shader (.vert/.frag)",
                        p.name,
                        stage.name()
                    )));
                }
            }
            if let Some(e) = &p.expect {
                if e.file != p.vertex && e.file != p.fragment {
                    return Err(err(format!(
                        "program `{}`: expectation names `{}`, which is not one of its shaders",
                        p.name, e.file
                    )));
                }
            }
        }
        Ok(())
    }

    /// The manifest for a file or folder nothing else names one for: a
    /// `programs.toml` beside it or in a folder above it, or the
    /// `glsl/programs.toml` of one of those folders (this repository's
    /// layout: `scenes/` beside `glsl/`). The nearest wins.
    pub fn locate(from: &Path) -> Option<PathBuf> {
        let start = std::path::absolute(from).ok()?;
        let start = if start.is_dir() {
            start
        } else {
            start.parent()?.to_path_buf()
        };
        let found = start.ancestors().take(32).find_map(|d| {
            [d.join(MANIFEST_NAME), d.join("glsl").join(MANIFEST_NAME)]
                .into_iter()
                .find(|m| m.is_file())
        })?;
        // Named as the user would: relative to the current folder when in it.
        let cwd = std::env::current_dir().ok();
        Some(
            match cwd.as_ref().and_then(|c| found.strip_prefix(c).ok()) {
                Some(rel) => rel.to_path_buf(),
                None => found,
            },
        )
    }

    /// The manifest of a folder of shaders: in it, or in its parent (a
    /// folder of variants such as `glsl/stable/` beside the corpus).
    pub fn find(dir: &Path) -> Result<Option<Manifest>, Diagnostic> {
        let here = dir.join(MANIFEST_NAME);
        let parent = match dir.parent().filter(|p| !p.as_os_str().is_empty()) {
            Some(p) => p.join(MANIFEST_NAME),
            None => dir.join("..").join(MANIFEST_NAME),
        };
        if here.is_file() {
            return Self::load(&here).map(Some);
        }
        match Self::load(&parent) {
            Ok(m) if parent.is_file() => {
                // Only if it names a shader of this folder.
                let name = dir.file_name().map(|n| n.to_string_lossy().into_owned());
                let names_one = name.is_some_and(|n| {
                    let prefix = format!("{n}/");
                    m.programs
                        .iter()
                        .any(|p| p.vertex.starts_with(&prefix) || p.fragment.starts_with(&prefix))
                });
                Ok(names_one.then_some(m))
            }
            Ok(_) => Ok(None),
            Err(_) if !parent.is_file() => Ok(None),
            Err(d) => Err(d),
        }
    }

    pub fn program(&self, name: &str) -> Option<&ProgramSpec> {
        self.programs.iter().find(|p| p.name == name)
    }

    /// The first program that uses a shader file (by file name).
    pub fn program_of(&self, file: &str) -> Option<&ProgramSpec> {
        self.programs
            .iter()
            .find(|p| p.vertex == file || p.fragment == file)
    }

    /// The known defect of a shader, if a program records one.
    pub fn expectation_for(&self, file: &str) -> Option<&Expectation> {
        self.programs
            .iter()
            .filter_map(|p| p.expect.as_ref())
            .find(|e| e.file == file)
    }

    pub fn path(&self, file: &str) -> PathBuf {
        self.dir.join(file)
    }
}

/// The first float of a TOML text that is not finite or beyond f32's
/// range, with its key path and span. Every file of numbers here (a
/// scene, a manifest, a case table) ends as f32s on the GPU, so one walk
/// refuses them all, whatever field they are in.
fn unfit_number(text: &str) -> Option<(String, f64, std::ops::Range<usize>)> {
    use toml_edit::{Item, Value};
    fn value(v: &Value, path: &str) -> Option<(String, f64, std::ops::Range<usize>)> {
        match v {
            Value::Float(f) => {
                let x = *f.value();
                let fits = x.is_finite() && x.abs() <= f64::from(f32::MAX);
                (!fits).then(|| (path.to_string(), x, f.span().unwrap_or(0..0)))
            }
            Value::Array(a) => a
                .iter()
                .enumerate()
                .find_map(|(i, v)| value(v, &format!("{path}[{i}]"))),
            Value::InlineTable(t) => t.iter().find_map(|(k, v)| value(v, &join(path, k))),
            _ => None,
        }
    }
    fn join(path: &str, key: &str) -> String {
        if path.is_empty() {
            key.to_string()
        } else {
            format!("{path}.{key}")
        }
    }
    fn item(i: &Item, path: &str) -> Option<(String, f64, std::ops::Range<usize>)> {
        match i {
            Item::Value(v) => value(v, path),
            Item::Table(t) => t.iter().find_map(|(k, v)| item(v, &join(path, k))),
            Item::ArrayOfTables(a) => a.iter().enumerate().find_map(|(n, t)| {
                t.iter()
                    .find_map(|(k, v)| item(v, &join(&format!("{path}[{n}]"), k)))
            }),
            Item::None => None,
        }
    }
    let doc = toml_edit::ImDocument::parse(text).ok()?;
    item(doc.as_item(), "")
}

/// Deserialises TOML with the line and the field path of the first error.
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    src: &SourceFile,
    code: crate::diag::Code,
) -> Result<T, Diagnostic> {
    if let Some((path, x, span)) = unfit_number(&src.text) {
        return Err(Diagnostic::error(
            code,
            format!(
                "{path}: {x:e} is not a number an f32 holds (finite, at most {:e} in \
                magnitude): every value reaches the GPU as an f32",
                f32::MAX
            ),
            Location::new(src, span),
        ));
    }
    let de = toml::Deserializer::new(&src.text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        // A `Spanned` field adds serde's private key to the path: the user
        // wrote `image.height`, not `image.height.$__serde_spanned_private_value`.
        let path = e
            .path()
            .to_string()
            .replace(".$__serde_spanned_private_value", "")
            .replace("$__serde_spanned_private_value", "");
        let inner = e.into_inner();
        let range = inner.span().unwrap_or(0..0);
        let mut msg = inner.message().trim().to_string();
        if msg.is_empty() {
            // Some syntax errors carry no message of their own (`rings = `
            // at the end of the file): say what the parser expected.
            // toml's full text ends with what it expected (`expected ...`).
            let full = inner.to_string();
            msg = full
                .lines()
                .rev()
                .map(str::trim)
                .find(|l| !l.is_empty() && !l.contains('|') && !l.starts_with('^'))
                .unwrap_or_default()
                .to_string();
        }
        if msg.is_empty() || msg.starts_with("TOML parse error") {
            msg = "expected a value here: the TOML is incomplete or invalid".into();
        }
        if path != "." && !path.is_empty() {
            msg = format!("{path}: {msg}");
        }
        let loc = if range.is_empty() && src.text.is_empty() {
            Location::file(src.name())
        } else {
            Location::new(src, range)
        };
        Diagnostic::error(code, msg, loc)
    })
}
