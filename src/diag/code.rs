//! Diagnostic codes: one variant per check that raises a diagnostic, each
//! with its stable text (what JSON and snapshots show) and a category that
//! decides how a command handles it (its exit status), never the text.

use serde::Serialize;

/// What kind of failure a diagnostic reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// The input cannot be used as given: a malformed or missing file, an
    /// unknown name, a value out of range (exit 2).
    Input,
    /// An output cannot be written (exit 2).
    Output,
    /// A shader defect: the port, naga, packing its uniforms (exit 1).
    Shader,
    /// A layout or stage-interface finding (exit 1).
    Layout,
    /// The GPU failed a draw (exit 1).
    Gpu,
    /// A check that verified nothing, or an oracle that disagrees (exit 1).
    Check,
    /// A bug of the tool itself (exit 1, with a request to report it).
    Internal,
}

impl Category {
    /// The exit status a command ends with when an error of this category
    /// is its worst finding.
    pub fn exit_status(self) -> i32 {
        match self {
            Category::Input | Category::Output => 2,
            Category::Shader
            | Category::Layout
            | Category::Gpu
            | Category::Check
            | Category::Internal => 1,
        }
    }
}

macro_rules! codes {
    ($($variant:ident = $text:literal, $cat:ident;)*) => {
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Code {
            $($variant,)*
        }

        impl Code {
            pub fn as_str(self) -> &'static str {
                match self {
                    $(Code::$variant => $text,)*
                }
            }

            pub fn category(self) -> Category {
                match self {
                    $(Code::$variant => Category::$cat,)*
                }
            }

            /// Every code, for documentation and tests.
            pub const ALL: &'static [Code] = &[$(Code::$variant,)*];
        }
    };
}

codes! {
    BrowserDraw = "browser::draw", Gpu;
    BrowserMismatch = "browser::mismatch", Check;
    BrowserRejects = "browser::rejects", Shader;
    BrowserUnavailable = "browser::unavailable", Check;
    BrowserWarns = "browser::warns", Shader;
    CheckEvaluated = "check::evaluated", Check;
    CheckInputs = "check::inputs", Internal;
    CheckReference = "check::reference", Input;
    CheckUnverified = "check::unverified", Check;
    GlAccepts = "gl::accepts", Check;
    GlCompile = "gl::compile", Check;
    GlCrash = "gl::crash", Check;
    GlDebug = "gl::debug", Check;
    GlInput = "gl::input", Check;
    GlLink = "gl::link", Check;
    GlRejects = "gl::rejects", Check;
    GlUnavailable = "gl::unavailable", Check;
    GpuRender = "gpu::render", Gpu;
    InputIo = "input::io", Input;
    InputManifest = "input::manifest", Input;
    InputMissing = "input::missing", Input;
    InputPair = "input::pair", Input;
    InputProgram = "input::program", Input;
    InputStage = "input::stage", Input;
    InterfaceInterpolation = "interface::interpolation", Layout;
    InterfaceLocation = "interface::location", Layout;
    InterfaceType = "interface::type", Layout;
    InterfaceUnmatched = "interface::unmatched", Layout;
    InterfaceUnused = "interface::unused", Layout;
    LayoutBinding = "layout::binding", Layout;
    LayoutBindingSize = "layout::binding-size", Layout;
    LayoutCorpus = "layout::corpus", Layout;
    LayoutGlslang = "layout::glslang", Layout;
    LayoutMismatch = "layout::mismatch", Layout;
    LayoutStageMismatch = "layout::stage-mismatch", Layout;
    ManifestExpectation = "manifest::expectation", Input;
    ManifestInvalid = "manifest::invalid", Input;
    ManifestIo = "manifest::io", Input;
    ManifestParse = "manifest::parse", Input;
    NagaGlsl = "naga::glsl", Shader;
    NagaSpvOut = "naga::spv-out", Shader;
    NagaValidation = "naga::validation", Shader;
    NagaWgslOut = "naga::wgsl-out", Shader;
    NagaWgslRoundtrip = "naga::wgsl-roundtrip", Shader;
    OutputIo = "output::io", Output;
    PackLayout = "pack::layout", Shader;
    PackNoSource = "pack::no-source", Input;
    PackUnknownMember = "pack::unknown-member", Input;
    PackValue = "pack::value", Input;
    PortInternal = "port::internal", Internal;
    PortLayout = "port::layout", Shader;
    PortLimit = "port::limit", Shader;
    PortNonUniform = "port::nonuniform", Shader;
    PortRedefinition = "port::redefinition", Shader;
    PortLegacyBuiltin = "port::legacy-builtin", Shader;
    PortPacking = "port::packing", Shader;
    PortSyntax = "port::syntax", Shader;
    PortUndeclared = "port::undeclared", Shader;
    PortVersion = "port::version", Shader;
    PortUnsupported = "port::unsupported", Shader;
    Preprocess = "preprocess::directive", Shader;
    PreprocessError = "preprocess::error", Shader;
    PreprocessInclude = "preprocess::include", Input;
    PreprocessLimit = "preprocess::limit", Shader;
    ProbeCase = "probe::case", Input;
    ProbeIo = "probe::io", Input;
    ProbeParse = "probe::parse", Input;
    ProbeProgram = "probe::program", Input;
    RenderAttribute = "render::attribute", Shader;
    RenderProgram = "render::program", Input;
    SceneIo = "scene::io", Input;
    SceneMesh = "scene::mesh", Input;
    SceneParse = "scene::parse", Input;
    SceneProgram = "scene::program", Input;
    SceneRange = "scene::range", Input;
    SceneTexture = "scene::texture", Input;
    StabilityRole = "stability::role", Shader;
    GpuProbe = "gpu::probe", Gpu;
    ProfileInternal = "profile::internal", Internal;
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for Code {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl PartialEq<str> for Code {
    fn eq(&self, o: &str) -> bool {
        self.as_str() == o
    }
}

impl PartialEq<String> for Code {
    fn eq(&self, o: &String) -> bool {
        self.as_str() == o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_exit_status_follows_the_worst_category() {
        use crate::diag::{exit_status, Diagnostic, Location};
        let d = |c: Code| Diagnostic::error(c, "x", Location::file("f"));
        assert_eq!(exit_status(&[]), 0);
        assert_eq!(exit_status(&[d(Code::NagaValidation)]), 1);
        assert_eq!(
            exit_status(&[d(Code::NagaValidation), d(Code::ProbeProgram)]),
            2
        );
        assert_eq!(exit_status(&[d(Code::OutputIo)]), 2);
        let mut w = d(Code::SceneRange);
        w.severity = crate::diag::Severity::Warning;
        assert_eq!(exit_status(&[w]), 0);
    }

    #[test]
    fn texts_are_unique_and_namespaced() {
        let mut seen = std::collections::BTreeSet::new();
        for c in Code::ALL {
            assert!(c.as_str().contains("::"), "{c}");
            assert!(seen.insert(c.as_str()), "{c} twice");
        }
    }
}
