//! What a version and profile of GLSL no longer has, which naga (reading
//! GLSL 4.50) and the port's rewrites would otherwise accept:
//!
//! - the fixed-function state (`gl_ModelViewMatrix`, `gl_Vertex`,
//!   `gl_LightSource`, `gl_TexCoord`, `ftransform()`, ...): in the
//!   compatibility profile only from `#version 150` (where core is the
//!   default), and never in GLSL ES;
//! - what GLSL 1.30 deprecated (`varying`, `attribute`, `gl_FragColor`,
//!   `gl_FragData`, `texture2D` and the other 1.x texture functions): gone
//!   from the core profile of 4.20 and from GLSL ES 3.00;
//! - a struct defined inside another struct: gone from GLSL 1.20 and ES;
//! - `uint` types and literals before 1.30 (ES 3.00).
//!
//! And what no version allows: two members of one struct with one name
//! (GLSL 4.60 section 4.1.8; the scanner reports a block's).
//!
//! The versions are those at which Mesa 22.3 stops compiling each
//! (`tests/it/gl.rs` checks them against OpenGL); 1.40, which has no
//! profile, keeps the state as Mesa does. Each name is reported at its
//! first use.

use std::collections::BTreeSet;
use std::ops::Range;

use glsl_lang::ast;
use glsl_lang::visitor::{Host, Visit, Visitor};

use super::scan::span;
use crate::diag::{Code, Diagnostic, Location};
use crate::source::SourceFile;

/// The shader's language: its `#version` number as written (1.10 without
/// one), whether it is GLSL ES, and whether it asks for the compatibility
/// profile.
#[derive(Clone, Copy, Debug)]
pub struct Language {
    pub version: u16,
    pub es: bool,
    pub compatibility: bool,
}

impl Language {
    fn has_fixed_function(self) -> bool {
        !self.es && (self.version < 150 || self.compatibility)
    }

    fn has_deprecated(self) -> bool {
        match self.es {
            true => self.version < 300,
            false => self.version < 420 || self.compatibility,
        }
    }

    fn name(self) -> String {
        let (v, es) = (self.version, self.es);
        match es {
            true => format!("GLSL ES {}.{:02}", v / 100, v % 100),
            false => format!("GLSL {}.{:02}'s core profile", v / 100, v % 100),
        }
    }
}

/// The errors of everything `tu` uses that its language lacks.
pub fn check(
    tu: &ast::TranslationUnit,
    src: &SourceFile,
    lang: Language,
    defined: &BTreeSet<String>,
) -> Vec<Diagnostic> {
    let mut v = Lost {
        src,
        lang,
        defined,
        reported: BTreeSet::new(),
        errors: Vec::new(),
    };
    tu.visit(&mut v);
    v.errors
}

struct Lost<'a> {
    src: &'a SourceFile,
    lang: Language,
    /// The functions the shader defines (a `texture2D` of its own is fine).
    defined: &'a BTreeSet<String>,
    reported: BTreeSet<String>,
    errors: Vec<Diagnostic>,
}

/// The fixed-function state: every built-in the compatibility profile
/// alone declares.
fn fixed_function(name: &str) -> bool {
    const EXACT: &[&str] = &[
        "ftransform",
        "gl_NormalMatrix",
        "gl_NormalScale",
        "gl_ClipPlane",
        "gl_Point",
        "gl_Fog",
        "gl_Vertex",
        "gl_Normal",
        "gl_Color",
        "gl_SecondaryColor",
        "gl_FogCoord",
        "gl_FrontColor",
        "gl_BackColor",
        "gl_FrontSecondaryColor",
        "gl_BackSecondaryColor",
        "gl_TexCoord",
        "gl_FogFragCoord",
        "gl_ClipVertex",
        "gl_TextureEnvColor",
        "gl_MaxLights",
        "gl_MaxClipPlanes",
        "gl_MaxTextureUnits",
        "gl_MaxTextureCoords",
    ];
    const PREFIXES: &[&str] = &[
        "gl_ModelView",
        "gl_Projection",
        "gl_TextureMatrix",
        "gl_FrontMaterial",
        "gl_BackMaterial",
        "gl_LightSource",
        "gl_LightModel",
        "gl_FrontLight",
        "gl_BackLight",
        "gl_EyePlane",
        "gl_ObjectPlane",
        "gl_MultiTexCoord",
    ];
    EXACT.contains(&name) || PREFIXES.iter().any(|p| name.starts_with(p))
}

/// What GLSL 1.30 deprecated, by name.
fn deprecated(name: &str) -> bool {
    matches!(name, "gl_FragColor" | "gl_FragData")
        || [
            "texture1D",
            "texture2D",
            "texture3D",
            "textureCube",
            "shadow1D",
            "shadow2D",
        ]
        .iter()
        .any(|p| name.starts_with(p))
}

impl Lost<'_> {
    fn lost(&mut self, name: &str, at: Range<usize>) {
        let lang = self.lang;
        let (gone, note) = if fixed_function(name) && !lang.has_fixed_function() {
            (
                "the fixed-function state is in the compatibility profile only",
                match lang.es {
                    true => {
                        "GLSL ES never had it: pass the value as a uniform or an input".to_string()
                    }
                    false => format!(
                        "declare `#version {} compatibility`, or pass the value as a uniform \
                         or an input",
                        lang.version
                    ),
                },
            )
        } else if (deprecated(name) || name == "varying" || name == "attribute")
            && !lang.has_deprecated()
            && !self.defined.contains(name)
        {
            (
                "GLSL 1.30 deprecated it and this version removed it",
                match name {
                    "varying" | "attribute" => "use `in` and `out`",
                    "gl_FragColor" | "gl_FragData" => "declare `out vec4` outputs",
                    _ => "use `texture`, `textureProj`, `textureLod`, ...",
                }
                .to_string()
                    + &match lang.es {
                        true => ", or declare `#version 100`".to_string(),
                        false => format!(
                            ", or declare `#version 410` or `#version {} compatibility`",
                            lang.version
                        ),
                    },
            )
        } else {
            return;
        };
        if !self.reported.insert(name.to_string()) {
            return;
        }
        self.errors.push(
            Diagnostic::error(
                Code::PortVersion,
                format!("`{name}` is not in {}: {gone}", lang.name()),
                Location::new(self.src, at),
            )
            .with_note(note),
        );
    }
}

/// The sizes of the built-in arrays, as Mesa declares them (and the port:
/// `gl_MaxLights` and `gl_MaxTextureCoords` are 8, `gl_MaxDrawBuffers` 8,
/// as many as WebGPU's colour targets); a constant index past the end is
/// an error here, in GLSL's words, not naga's bounds check on its IR.
const BUILTIN_ARRAYS: &[(&str, i64)] = &[
    ("gl_FragData", 8),
    ("gl_TexCoord", 8),
    ("gl_LightSource", 8),
    ("gl_FrontLightProduct", 8),
    ("gl_BackLightProduct", 8),
    ("gl_TextureMatrix", 8),
    ("gl_TextureMatrixInverse", 8),
    ("gl_TextureMatrixTranspose", 8),
    ("gl_TextureMatrixInverseTranspose", 8),
    ("gl_ClipPlane", 8),
];

impl Lost<'_> {
    /// An error where a `uint` type or literal comes before its version.
    fn unsigned(&mut self, at: Range<usize>) {
        let has = match self.lang.es {
            true => self.lang.version >= 300,
            false => self.lang.version >= 130,
        };
        if has || !self.reported.insert("uint".into()) {
            return;
        }
        self.errors.push(
            Diagnostic::error(
                Code::PortVersion,
                format!(
                    "`uint`, `uvecN` and `u` literals need `#version {}` or later",
                    if self.lang.es { "300 es" } else { "130" }
                ),
                Location::new(self.src, at),
            )
            .with_note("use `int`, or declare the version that has `uint`"),
        );
    }

    /// An error at the second member of one name.
    fn unique<'i>(&mut self, members: impl Iterator<Item = &'i ast::ArrayedIdentifier>) {
        let mut seen: Vec<&str> = Vec::new();
        for m in members {
            let name = m.ident.0.as_str();
            if seen.contains(&name) {
                self.errors.push(Diagnostic::error(
                    Code::PortRedefinition,
                    format!("member `{name}` is declared twice in one struct"),
                    Location::new(self.src, span(&m.ident)),
                ));
            }
            seen.push(name);
        }
    }

    /// An error where a built-in array is indexed by a constant beyond it.
    fn bounded(&mut self, a: &ast::Expr, i: &ast::Expr) {
        let (ast::ExprData::Variable(id), ast::ExprData::IntConst(k)) = (&a.content, &i.content)
        else {
            return;
        };
        let Some((name, len)) = BUILTIN_ARRAYS.iter().find(|(n, _)| *n == id.0.as_str()) else {
            return;
        };
        if i64::from(*k) >= *len || *k < 0 {
            self.errors.push(Diagnostic::error(
                Code::PortSyntax,
                format!("`{name}[{k}]` is outside `{name}`, which has {len} elements"),
                Location::new(self.src, span(i)),
            ));
        }
    }
}

impl Visitor for Lost<'_> {
    fn visit_expr(&mut self, e: &ast::Expr) -> Visit {
        match &e.content {
            ast::ExprData::Variable(id) => self.lost(id.0.as_str(), span(e)),
            ast::ExprData::Bracket(a, i) => self.bounded(a, i),
            ast::ExprData::UIntConst(_) => self.unsigned(span(e)),
            _ => {}
        }
        Visit::Children
    }

    fn visit_struct_specifier(&mut self, s: &ast::StructSpecifier) -> Visit {
        self.unique(s.fields.iter().flat_map(|f| &f.identifiers));
        Visit::Children
    }

    fn visit_type_specifier_non_array(&mut self, t: &ast::TypeSpecifierNonArray) -> Visit {
        use ast::TypeSpecifierNonArrayData as T;
        if matches!(t.content, T::UInt | T::UVec2 | T::UVec3 | T::UVec4) {
            self.unsigned(span(t));
        }
        Visit::Children
    }

    fn visit_storage_qualifier(&mut self, q: &ast::StorageQualifier) -> Visit {
        match q.content {
            ast::StorageQualifierData::Varying => self.lost("varying", span(q)),
            ast::StorageQualifierData::Attribute => self.lost("attribute", span(q)),
            _ => {}
        }
        Visit::Children
    }

    fn visit_struct_field_specifier(&mut self, f: &ast::StructFieldSpecifier) -> Visit {
        let embedded = matches!(f.ty.ty.content, ast::TypeSpecifierNonArrayData::Struct(_));
        if embedded && (self.lang.es || self.lang.version >= 120) {
            let lang = match self.lang.es {
                true => "GLSL ES".to_string(),
                false => format!(
                    "GLSL {}.{:02}",
                    self.lang.version / 100,
                    self.lang.version % 100
                ),
            };
            self.errors.push(
                Diagnostic::error(
                    Code::PortSyntax,
                    format!("a struct defined inside another struct: {lang} does not allow it"),
                    Location::new(self.src, span(&f.ty)),
                )
                .with_note("define the inner struct first, at global scope, and name it here"),
            );
        }
        Visit::Children
    }
}
