//! Argument checks that neither the port's rewrites nor naga make, each a
//! rule glslang enforces:
//!
//! - a vector or matrix constructor with more arguments than it uses
//!   (GLSL 4.60 section 5.4.2: "it is a compile-time error to provide
//!   extra arguments beyond this last used argument"); naga drops them;
//! - `ftransform()` with arguments (section 8.15: it takes none); the port
//!   rewrites the call whole, so an argument would vanish unseen.
//!
//! An argument's component count is known here only where the syntax says
//! it (a literal, a constructor of a vector or matrix type); a constructor
//! with any other argument before its last is left to naga.

use std::ops::Range;

use glsl_lang::ast;
use glsl_lang::visitor::{Host, Visit, Visitor};

use super::scan::span;
use crate::diag::{Code, Diagnostic, Location};
use crate::source::SourceFile;

/// The errors of every call in a translation unit.
pub fn check(tu: &ast::TranslationUnit, src: &SourceFile) -> Vec<Diagnostic> {
    let mut v = Calls {
        src,
        errors: Vec::new(),
    };
    tu.visit(&mut v);
    v.errors
}

struct Calls<'a> {
    src: &'a SourceFile,
    errors: Vec<Diagnostic>,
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

impl Visitor for Calls<'_> {
    fn visit_expr(&mut self, e: &ast::Expr) -> Visit {
        if let ast::ExprData::FunCall(f, args) = &e.content {
            match &f.content {
                ast::FunIdentifierData::TypeSpecifier(t) => self.constructor(t, args, span(e)),
                ast::FunIdentifierData::Expr(x) => {
                    if let ast::ExprData::Variable(id) = &x.content {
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
