//! Argument checks that neither the port's rewrites nor naga make, each a
//! rule glslang enforces:
//!
//! - a vector or matrix constructor with more arguments than it uses
//!   (GLSL 4.60 section 5.4.2: "it is a compile-time error to provide
//!   extra arguments beyond this last used argument"); naga drops them;
//! - `ftransform()` with arguments (section 8.15: it takes none); the port
//!   rewrites the call whole, so an argument would vanish unseen;
//! - a built-in function newer than the shader's `#version` (`texture()`
//!   under 1.20): naga reads GLSL 4.50, where it exists. A shader with an
//!   `#extension` line, or that defines a function of that name, is left
//!   alone: the extension or the shader may supply it.
//!
//! An argument's component count is known here only where the syntax says
//! it (a literal, a constructor of a vector or matrix type); a constructor
//! with any other argument before its last is left to naga.

use std::collections::BTreeSet;
use std::ops::Range;

use glsl_lang::ast;
use glsl_lang::visitor::{Host, Visit, Visitor};

use super::scan::span;
use crate::diag::{Code, Diagnostic, Location};
use crate::source::SourceFile;

/// The functions a translation unit declares or defines.
pub fn defined(tu: &ast::TranslationUnit) -> BTreeSet<String> {
    let names = tu.0.iter().filter_map(|d| match &d.content {
        ast::ExternalDeclarationData::FunctionDefinition(f) => Some(&f.prototype.name),
        ast::ExternalDeclarationData::Declaration(d) => match &d.content {
            ast::DeclarationData::FunctionPrototype(p) => Some(&p.name),
            _ => None,
        },
        ast::ExternalDeclarationData::Preprocessor(_) => None,
    });
    names.map(|n| n.0.to_string()).collect()
}

/// The errors of every call in a translation unit of GLSL `version`
/// (desktop numbering), `extended` where it has an `#extension` line, that
/// declares or defines the functions `defined`.
pub fn check(
    tu: &ast::TranslationUnit,
    src: &SourceFile,
    version: u16,
    extended: bool,
    defined: &BTreeSet<String>,
) -> Vec<Diagnostic> {
    let mut v = Calls {
        src,
        version: (!extended).then_some(version),
        defined,
        errors: Vec::new(),
    };
    tu.visit(&mut v);
    v.errors
}

struct Calls<'a> {
    src: &'a SourceFile,
    /// The version whose built-in functions the shader may call; `None`
    /// where an extension may add others.
    version: Option<u16>,
    /// The functions the shader declares or defines.
    defined: &'a BTreeSet<String>,
    errors: Vec<Diagnostic>,
}

/// The first desktop GLSL version with the built-in function `name`, for
/// those added after 1.10 (the "Built-in Functions" chapter of each
/// version's specification, and the versions from which Mesa 22.3
/// compiles them).
fn introduced(name: &str) -> Option<u16> {
    Some(match name {
        // Mesa has `determinant` from 1.20 (the specification, from 1.50);
        // the port refuses only what OpenGL would.
        "outerProduct" | "transpose" | "determinant" => 120,
        "texture"
        | "textureProj"
        | "textureLod"
        | "textureOffset"
        | "textureProjOffset"
        | "textureLodOffset"
        | "textureProjLod"
        | "textureProjLodOffset"
        | "textureGrad"
        | "textureGradOffset"
        | "textureProjGrad"
        | "textureProjGradOffset"
        | "texelFetch"
        | "texelFetchOffset"
        | "textureSize"
        | "sinh"
        | "cosh"
        | "tanh"
        | "asinh"
        | "acosh"
        | "atanh"
        | "trunc"
        | "round"
        | "roundEven"
        | "modf"
        | "isnan"
        | "isinf" => 130,
        "inverse" => 140,
        "floatBitsToInt" | "floatBitsToUint" | "intBitsToFloat" | "uintBitsToFloat" => 330,
        "fma"
        | "frexp"
        | "ldexp"
        | "packUnorm2x16"
        | "packUnorm4x8"
        | "packSnorm4x8"
        | "unpackUnorm2x16"
        | "unpackUnorm4x8"
        | "unpackSnorm4x8"
        | "bitfieldExtract"
        | "bitfieldInsert"
        | "bitfieldReverse"
        | "bitCount"
        | "findLSB"
        | "findMSB"
        | "uaddCarry"
        | "usubBorrow"
        | "umulExtended"
        | "imulExtended"
        | "textureGather"
        | "textureGatherOffset"
        | "textureGatherOffsets"
        | "textureQueryLod" => 400,
        "packSnorm2x16" | "unpackSnorm2x16" | "packHalf2x16" | "unpackHalf2x16" => 420,
        "textureQueryLevels" => 430,
        _ => return None,
    })
}

/// The components a constructor of `t` consumes (`vec3`: 3, `mat2`: 4),
/// and its name, for the vector and matrix types.
fn constructed(t: &ast::TypeSpecifierNonArrayData) -> Option<(usize, &'static str)> {
    use ast::TypeSpecifierNonArrayData as T;
    Some(match t {
        T::Vec2 => (2, "vec2"),
        T::Vec3 => (3, "vec3"),
        T::Vec4 => (4, "vec4"),
        T::IVec2 => (2, "ivec2"),
        T::IVec3 => (3, "ivec3"),
        T::IVec4 => (4, "ivec4"),
        T::UVec2 => (2, "uvec2"),
        T::UVec3 => (3, "uvec3"),
        T::UVec4 => (4, "uvec4"),
        T::BVec2 => (2, "bvec2"),
        T::BVec3 => (3, "bvec3"),
        T::BVec4 => (4, "bvec4"),
        T::DVec2 => (2, "dvec2"),
        T::DVec3 => (3, "dvec3"),
        T::DVec4 => (4, "dvec4"),
        T::Mat2 => (4, "mat2"),
        T::Mat3 => (9, "mat3"),
        T::Mat4 => (16, "mat4"),
        T::Mat23 => (6, "mat2x3"),
        T::Mat24 => (8, "mat2x4"),
        T::Mat32 => (6, "mat3x2"),
        T::Mat34 => (12, "mat3x4"),
        T::Mat42 => (8, "mat4x2"),
        T::Mat43 => (12, "mat4x3"),
        T::DMat2 => (4, "dmat2"),
        T::DMat3 => (9, "dmat3"),
        T::DMat4 => (16, "dmat4"),
        T::DMat23 => (6, "dmat2x3"),
        T::DMat24 => (8, "dmat2x4"),
        T::DMat32 => (6, "dmat3x2"),
        T::DMat34 => (12, "dmat3x4"),
        T::DMat42 => (8, "dmat4x2"),
        T::DMat43 => (12, "dmat4x3"),
        _ => return None,
    })
}

/// The components an argument supplies, where its syntax says it.
fn supplies(e: &ast::Expr) -> Option<usize> {
    use ast::ExprData as E;
    match &e.content {
        E::IntConst(_)
        | E::UIntConst(_)
        | E::BoolConst(_)
        | E::FloatConst(_)
        | E::DoubleConst(_) => Some(1),
        E::Unary(_, a) => supplies(a),
        E::FunCall(f, _) => match &f.content {
            ast::FunIdentifierData::TypeSpecifier(t) if t.array_specifier.is_none() => {
                use ast::TypeSpecifierNonArrayData as T;
                match &t.ty.content {
                    T::Float | T::Int | T::UInt | T::Bool | T::Double => Some(1),
                    other => constructed(other).map(|(n, _)| n),
                }
            }
            _ => None,
        },
        _ => None,
    }
}

impl Calls<'_> {
    fn error(&mut self, range: Range<usize>, msg: String) {
        self.errors.push(Diagnostic::error(
            Code::PortSyntax,
            msg,
            Location::new(self.src, range),
        ));
    }

    fn constructor(&mut self, t: &ast::TypeSpecifier, args: &[ast::Expr], at: Range<usize>) {
        if t.array_specifier.is_some() || args.len() < 2 {
            return;
        }
        let Some((want, name)) = constructed(&t.ty.content) else {
            return;
        };
        // A matrix built from a matrix takes exactly that one argument.
        let before: Option<usize> = args[..args.len() - 1].iter().map(supplies).sum();
        if let Some(n) = before.filter(|n| *n >= want) {
            let extra = span(&args[args.len() - 1]);
            self.error(
                extra.start..at.end.max(extra.end),
                format!(
                    "`{name}(...)` has more arguments than it uses: the ones before the last \
                     already give its {want} components ({n}); GLSL 4.60 section 5.4.2 makes \
                     an extra argument an error"
                ),
            );
        }
    }
}

impl Calls<'_> {
    /// An error where `name` is a built-in function newer than the shader.
    fn available(&mut self, name: &str, at: Range<usize>) {
        let (Some(v), Some(min)) = (self.version, introduced(name)) else {
            return;
        };
        if v >= min || self.defined.contains(name) {
            return;
        }
        self.errors.push(
            Diagnostic::error(
                Code::PortVersion,
                format!(
                    "`{name}` is a built-in function from GLSL {}.{:02}; the shader is GLSL \
                     {}.{:02}, which does not have it",
                    min / 100,
                    min % 100,
                    v / 100,
                    v % 100
                ),
                Location::new(self.src, at),
            )
            .with_note(format!(
                "declare `#version {min}` or later, or use what GLSL {}.{:02} has{}",
                v / 100,
                v % 100,
                match name {
                    "texture" | "textureProj" | "textureLod" => {
                        " (`texture2D`, `texture2DProj`, `texture2DLod`, `textureCube`, ...)"
                    }
                    _ => "",
                }
            )),
        );
    }
}

impl Visitor for Calls<'_> {
    fn visit_expr(&mut self, e: &ast::Expr) -> Visit {
        if let ast::ExprData::FunCall(f, args) = &e.content {
            match &f.content {
                ast::FunIdentifierData::TypeSpecifier(t) => self.constructor(t, args, span(e)),
                ast::FunIdentifierData::Expr(x) => {
                    if let ast::ExprData::Variable(id) = &x.content {
                        self.available(id.0.as_str(), span(e));
                        if id.0.as_str() == "ftransform" && !args.is_empty() {
                            self.error(
                                span(e),
                                format!(
                                    "`ftransform` takes no arguments, {} given (GLSL 1.10-4.60, \
                                     section 8.15 in 4.60)",
                                    args.len()
                                ),
                            );
                        }
                    }
                }
            }
        }
        Visit::Children
    }
}
