//! GLSL 1.10 and every GLSL ES have no implicit conversions: `float x = 1;`,
//! `x * 2` with a float `x` and `max(x, 0)` are errors there (GLSL 1.20
//! section 4.1.10 adds int-to-float conversion). naga's front end reads
//! GLSL 4.50 and converts them silently, so the port reports them.
//!
//! Types are followed only where the syntax and the declarations say them:
//! literals, variables, parameters and struct fields of scalar, vector and
//! matrix types, constructors, swizzles, indexing, the operators, the
//! built-in functions of GLSL 1.10 and the user's functions with one
//! overload of the call's arity. Where a type is not known nothing is
//! reported, so a valid shader is never refused.

use std::collections::HashMap;
use std::ops::Range;

use glsl_lang::ast;

use super::scan::span;
use crate::diag::{Code, Diagnostic, Location};
use crate::source::SourceFile;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Base {
    Float,
    Int,
    Bool,
}

/// A value's type: `cols` columns of `rows` components (a scalar is 1x1, a
/// vector 1 column), a struct, or an array of either.
#[derive(Clone, PartialEq, Debug)]
enum Ty {
    Num { base: Base, rows: u8, cols: u8 },
    Struct(String),
    Array(Box<Ty>),
}

const fn num(base: Base, rows: u8, cols: u8) -> Ty {
    Ty::Num { base, rows, cols }
}

const FLOAT: Ty = num(Base::Float, 1, 1);

impl Ty {
    fn base(&self) -> Option<Base> {
        match self {
            Ty::Num { base, .. } => Some(*base),
            _ => None,
        }
    }
}

/// The shader's errors where its language converts nothing implicitly:
/// `rule` says why (its version), `None` where it converts int to float.
pub fn check(tu: &ast::TranslationUnit, src: &SourceFile, rule: Option<String>) -> Vec<Diagnostic> {
    let Some(rule) = rule else {
        return Vec::new();
    };
    let mut c = Checker {
        src,
        rule,
        scopes: vec![builtins()],
        structs: HashMap::new(),
        functions: HashMap::new(),
        ret: None,
        errors: Vec::new(),
    };
    for d in &tu.0 {
        if let ast::ExternalDeclarationData::FunctionDefinition(f) = &d.content {
            c.prototype(&f.prototype);
        }
        if let ast::ExternalDeclarationData::Declaration(d) = &d.content {
            if let ast::DeclarationData::FunctionPrototype(p) = &d.content {
                c.prototype(p);
            }
        }
    }
    for d in &tu.0 {
        match &d.content {
            ast::ExternalDeclarationData::Declaration(d) => c.declaration(d),
            ast::ExternalDeclarationData::FunctionDefinition(f) => c.function(f),
            ast::ExternalDeclarationData::Preprocessor(_) => {}
        }
    }
    c.errors
}

/// The built-in variables of GLSL 1.10 a shader commonly reads or writes.
fn builtins() -> HashMap<String, Option<Ty>> {
    let v4 = num(Base::Float, 4, 1);
    let m4 = num(Base::Float, 4, 4);
    let mut m: HashMap<String, Option<Ty>> = HashMap::new();
    for n in [
        "gl_Position",
        "gl_FragColor",
        "gl_FragCoord",
        "gl_Vertex",
        "gl_Color",
        "gl_SecondaryColor",
        "gl_FrontColor",
        "gl_BackColor",
        "gl_FrontSecondaryColor",
        "gl_BackSecondaryColor",
        "gl_ClipVertex",
    ] {
        m.insert(n.into(), Some(v4.clone()));
    }
    for i in 0..8 {
        m.insert(format!("gl_MultiTexCoord{i}"), Some(v4.clone()));
    }
    for n in ["gl_TexCoord", "gl_FragData"] {
        m.insert(n.into(), Some(Ty::Array(Box::new(v4.clone()))));
    }
    for n in [
        "gl_ModelViewMatrix",
        "gl_ProjectionMatrix",
        "gl_ModelViewProjectionMatrix",
        "gl_TextureMatrix",
        "gl_ModelViewMatrixInverse",
        "gl_ProjectionMatrixInverse",
        "gl_ModelViewProjectionMatrixInverse",
        "gl_ModelViewMatrixTranspose",
    ] {
        m.insert(n.into(), Some(m4.clone()));
    }
    m.insert("gl_TextureMatrix".into(), Some(Ty::Array(Box::new(m4))));
    m.insert("gl_Normal".into(), Some(num(Base::Float, 3, 1)));
    m.insert("gl_NormalMatrix".into(), Some(num(Base::Float, 3, 3)));
    for n in [
        "gl_PointSize",
        "gl_FragDepth",
        "gl_FogCoord",
        "gl_FogFragCoord",
    ] {
        m.insert(n.into(), Some(FLOAT));
    }
    m.insert("gl_FrontFacing".into(), Some(num(Base::Bool, 1, 1)));
    m
}

/// The type a specifier names, where it is a scalar, vector, matrix or a
/// struct this shader declares.
fn named(t: &ast::TypeSpecifierNonArrayData, structs: &HashMap<String, Fields>) -> Option<Ty> {
    use ast::TypeSpecifierNonArrayData as T;
    use Base::{Bool as B, Float as F, Int as I};
    Some(match t {
        T::Float => num(F, 1, 1),
        T::Vec2 => num(F, 2, 1),
        T::Vec3 => num(F, 3, 1),
        T::Vec4 => num(F, 4, 1),
        T::Int => num(I, 1, 1),
        T::IVec2 => num(I, 2, 1),
        T::IVec3 => num(I, 3, 1),
        T::IVec4 => num(I, 4, 1),
        T::Bool => num(B, 1, 1),
        T::BVec2 => num(B, 2, 1),
        T::BVec3 => num(B, 3, 1),
        T::BVec4 => num(B, 4, 1),
        T::Mat2 => num(F, 2, 2),
        T::Mat3 => num(F, 3, 3),
        T::Mat4 => num(F, 4, 4),
        T::TypeName(n) if structs.contains_key(n.0.as_str()) => Ty::Struct(n.0.to_string()),
        T::Struct(s) => Ty::Struct(s.name.as_ref()?.0.to_string()),
        _ => return None,
    })
}

type Fields = HashMap<String, Option<Ty>>;

struct Function {
    params: Vec<Option<Ty>>,
    ret: Option<Ty>,
}

struct Checker<'a> {
    src: &'a SourceFile,
    /// Why the shader's language converts nothing implicitly.
    rule: String,
    scopes: Vec<HashMap<String, Option<Ty>>>,
    structs: HashMap<String, Fields>,
    functions: HashMap<String, Vec<Function>>,
    /// The return type of the function being checked.
    ret: Option<Ty>,
    errors: Vec<Diagnostic>,
}

impl Checker<'_> {
    fn spec(&mut self, t: &ast::TypeSpecifier) -> Option<Ty> {
        if let ast::TypeSpecifierNonArrayData::Struct(s) = &t.ty.content {
            self.struct_def(s);
        }
        let ty = named(&t.ty.content, &self.structs)?;
        Some(match t.array_specifier {
            Some(_) => Ty::Array(Box::new(ty)),
            None => ty,
        })
    }

    fn struct_def(&mut self, s: &ast::StructSpecifier) {
        let Some(name) = &s.name else { return };
        let mut fields = Fields::new();
        for f in &s.fields {
            let ty = self.spec(&f.ty);
            for i in &f.identifiers {
                let t = arrayed(ty.clone(), i.array_spec.is_some());
                fields.insert(i.ident.0.to_string(), t);
            }
        }
        self.structs.insert(name.0.to_string(), fields);
    }

    fn prototype(&mut self, p: &ast::FunctionPrototype) {
        let params = p
            .parameters
            .iter()
            .map(|q| match &q.content {
                ast::FunctionParameterDeclarationData::Named(_, d) => {
                    arrayed(self.spec(&d.ty), d.ident.array_spec.is_some())
                }
                ast::FunctionParameterDeclarationData::Unnamed(_, t) => self.spec(t),
            })
            .collect();
        let ret = self.spec(&p.ty.ty);
        self.functions
            .entry(p.name.0.to_string())
            .or_default()
            .push(Function { params, ret });
    }

    fn declare(&mut self, name: &str, ty: Option<Ty>) {
        if let Some(s) = self.scopes.last_mut() {
            s.insert(name.to_string(), ty);
        }
    }

    fn lookup(&self, name: &str) -> Option<Ty> {
        self.scopes
            .iter()
            .rev()
            .find_map(|s| s.get(name))
            .cloned()
            .flatten()
    }

    fn scoped(&mut self, f: impl FnOnce(&mut Self)) {
        self.scopes.push(HashMap::new());
        f(self);
        self.scopes.pop();
    }

    /// An error where a value of type `given` (the expression at `at`) is
    /// used where `want` is needed and only a conversion would make it fit.
    fn fits(&mut self, want: Option<&Ty>, given: Option<&Ty>, at: Range<usize>) {
        let (Some(w), Some(g)) = (want.and_then(Ty::base), given.and_then(Ty::base)) else {
            return;
        };
        if (w == Base::Float && g == Base::Int) || (w == Base::Int && g == Base::Float) {
            let text = self
                .src
                .text
                .get(at.clone())
                .unwrap_or("")
                .trim()
                .to_string();
            let (g, w) = (name(g), name(w));
            self.errors.push(
                Diagnostic::error(
                    Code::PortVersion,
                    format!("`{text}` is {g} where {w} is needed: {}", self.rule),
                    Location::new(self.src, at),
                )
                .with_note(
                    "write the literal in its type (`1.0`) or convert explicitly \
                     (`float(i)`); desktop GLSL converts int to float from `#version 120`",
                ),
            );
        }
    }

    fn declaration(&mut self, d: &ast::Declaration) {
        match &d.content {
            ast::DeclarationData::InitDeclaratorList(list) => {
                let head = &list.head;
                // `struct S { ... };` declares its type here, with no name.
                let ty = self.spec(&head.ty.ty);
                if let Some(n) = &head.name {
                    let t = arrayed(ty.clone(), head.array_specifier.is_some());
                    self.initialized(t.as_ref(), head.initializer.as_ref());
                    self.declare(&n.0, t);
                }
                for t in &list.tail {
                    let ty = arrayed(ty.clone(), t.ident.array_spec.is_some());
                    self.initialized(ty.as_ref(), t.initializer.as_ref());
                    self.declare(&t.ident.ident.0, ty);
                }
            }
            ast::DeclarationData::Block(b) => {
                for f in &b.fields {
                    let ty = self.spec(&f.ty);
                    for i in &f.identifiers {
                        self.declare(&i.ident.0, arrayed(ty.clone(), i.array_spec.is_some()));
                    }
                }
            }
            ast::DeclarationData::TypeOnly(_)
            | ast::DeclarationData::FunctionPrototype(_)
            | ast::DeclarationData::Precision(..)
            | ast::DeclarationData::Invariant(_) => {}
        }
    }

    fn initialized(&mut self, ty: Option<&Ty>, init: Option<&ast::Initializer>) {
        if let Some(ast::InitializerData::Simple(e)) = init.map(|i| &i.content) {
            let given = self.expr(e);
            self.fits(ty, given.as_ref(), span(e));
        }
    }

    fn function(&mut self, f: &ast::FunctionDefinition) {
        self.ret = self.spec(&f.prototype.ty.ty);
        self.scoped(|c| {
            for p in &f.prototype.parameters {
                if let ast::FunctionParameterDeclarationData::Named(_, d) = &p.content {
                    let ty = arrayed(c.spec(&d.ty), d.ident.array_spec.is_some());
                    c.declare(&d.ident.ident.0, ty);
                }
            }
            for s in &f.statement.statement_list {
                c.statement(s);
            }
        });
    }

    fn statement(&mut self, s: &ast::Statement) {
        use ast::StatementData as S;
        match &s.content {
            S::Declaration(d) => self.declaration(d),
            S::Expression(e) => {
                if let Some(e) = &e.0 {
                    self.expr(e);
                }
            }
            S::Selection(sel) => {
                self.expr(&sel.cond);
                match &sel.rest.content {
                    ast::SelectionRestStatementData::Statement(t) => {
                        self.scoped(|c| c.statement(t))
                    }
                    ast::SelectionRestStatementData::Else(t, e) => {
                        self.scoped(|c| c.statement(t));
                        self.scoped(|c| c.statement(e));
                    }
                }
            }
            S::Switch(sw) => {
                self.expr(&sw.head);
                self.scoped(|c| sw.body.iter().for_each(|s| c.statement(s)));
            }
            S::CaseLabel(_) => {}
            S::Iteration(it) => self.scoped(|c| c.iteration(it)),
            S::Jump(j) => {
                if let ast::JumpStatementData::Return(Some(e)) = &j.content {
                    let given = self.expr(e);
                    let want = self.ret.clone();
                    self.fits(want.as_ref(), given.as_ref(), span(e));
                }
            }
            S::Compound(c) => self.scoped(|k| c.statement_list.iter().for_each(|s| k.statement(s))),
        }
    }

    fn iteration(&mut self, it: &ast::IterationStatement) {
        match &it.content {
            ast::IterationStatementData::While(c, body) => {
                self.condition(c);
                self.scoped(|k| k.statement(body));
            }
            ast::IterationStatementData::DoWhile(body, e) => {
                self.scoped(|k| k.statement(body));
                self.expr(e);
            }
            ast::IterationStatementData::For(init, rest, body) => {
                match &init.content {
                    ast::ForInitStatementData::Expression(Some(e)) => {
                        self.expr(e);
                    }
                    ast::ForInitStatementData::Expression(None) => {}
                    ast::ForInitStatementData::Declaration(d) => self.declaration(d),
                }
                if let Some(c) = &rest.condition {
                    self.condition(c);
                }
                if let Some(e) = &rest.post_expr {
                    self.expr(e);
                }
                self.scoped(|k| k.statement(body));
            }
        }
    }

    fn condition(&mut self, c: &ast::Condition) {
        match &c.content {
            ast::ConditionData::Expr(e) => {
                self.expr(e);
            }
            ast::ConditionData::Assignment(t, n, init) => {
                let ty = self.spec(&t.ty);
                self.initialized(ty.as_ref(), Some(init));
                self.declare(&n.0, ty);
            }
        }
    }

    fn expr(&mut self, e: &ast::Expr) -> Option<Ty> {
        use ast::ExprData as E;
        match &e.content {
            E::IntConst(_) => Some(num(Base::Int, 1, 1)),
            E::FloatConst(_) => Some(FLOAT),
            E::BoolConst(_) => Some(num(Base::Bool, 1, 1)),
            E::UIntConst(_) | E::DoubleConst(_) => None,
            E::Variable(id) => self.lookup(&id.0),
            E::Unary(op, a) => {
                let t = self.expr(a);
                match op.content {
                    ast::UnaryOpData::Not => Some(num(Base::Bool, 1, 1)),
                    _ => t,
                }
            }
            E::PostInc(a) | E::PostDec(a) => self.expr(a),
            E::Binary(op, a, b) => self.binary(&op.content, a, b),
            E::Ternary(c, a, b) => {
                self.expr(c);
                let (ta, tb) = (self.expr(a), self.expr(b));
                self.fits(ta.as_ref(), tb.as_ref(), span(b));
                ta.or(tb)
            }
            E::Assignment(l, _, r) => {
                let (tl, tr) = (self.expr(l), self.expr(r));
                self.fits(tl.as_ref(), tr.as_ref(), span(r));
                tl
            }
            E::Bracket(a, i) => {
                self.expr(i);
                match self.expr(a)? {
                    Ty::Array(t) => Some(*t),
                    Ty::Num { base, rows, cols } if cols > 1 => Some(num(base, rows, 1)),
                    Ty::Num { base, rows, .. } if rows > 1 => Some(num(base, 1, 1)),
                    _ => None,
                }
            }
            E::Dot(a, field) => match self.expr(a)? {
                Ty::Struct(s) => self.structs.get(&s)?.get(field.0.as_str())?.clone(),
                Ty::Num { base, rows, cols } if cols == 1 && rows > 1 => {
                    let n = field.0.len();
                    let swizzle = field.0.chars().all(|c| "xyzwrgbastpq".contains(c));
                    (swizzle && (1..=4).contains(&n)).then(|| num(base, n as u8, 1))
                }
                _ => None,
            },
            E::Comma(a, b) => {
                self.expr(a);
                self.expr(b)
            }
            E::FunCall(f, args) => self.call(f, args),
        }
    }

    fn binary(&mut self, op: &ast::BinaryOpData, a: &ast::Expr, b: &ast::Expr) -> Option<Ty> {
        use ast::BinaryOpData as B;
        let (ta, tb) = (self.expr(a), self.expr(b));
        match op {
            B::Or | B::Xor | B::And => Some(num(Base::Bool, 1, 1)),
            B::Equal | B::NonEqual | B::Lt | B::Gt | B::Lte | B::Gte => {
                self.mixed(ta.as_ref(), tb.as_ref(), a, b);
                Some(num(Base::Bool, 1, 1))
            }
            B::Add | B::Sub | B::Mult | B::Div | B::Mod => {
                if self.mixed(ta.as_ref(), tb.as_ref(), a, b) {
                    return None;
                }
                arithmetic(op, ta?, tb?)
            }
            _ => None,
        }
    }

    /// Reports an int operand beside a float one, at the int operand.
    fn mixed(&mut self, ta: Option<&Ty>, tb: Option<&Ty>, a: &ast::Expr, b: &ast::Expr) -> bool {
        let (Some(x), Some(y)) = (ta.and_then(Ty::base), tb.and_then(Ty::base)) else {
            return false;
        };
        match (x, y) {
            (Base::Float, Base::Int) => self.fits(ta, tb, span(b)),
            (Base::Int, Base::Float) => self.fits(tb, ta, span(a)),
            _ => return false,
        }
        true
    }

    fn call(&mut self, f: &ast::FunIdentifier, args: &[ast::Expr]) -> Option<Ty> {
        let given: Vec<Option<Ty>> = args.iter().map(|a| self.expr(a)).collect();
        let name = match &f.content {
            ast::FunIdentifierData::TypeSpecifier(t) => return self.spec(t),
            ast::FunIdentifierData::Expr(x) => match &x.content {
                ast::ExprData::Variable(id) => id.0.to_string(),
                _ => return None,
            },
        };
        if let Some(overloads) = self.functions.get(&name) {
            let mut same = overloads.iter().filter(|o| o.params.len() == args.len());
            let (Some(one), None) = (same.next(), same.next()) else {
                return None;
            };
            let (params, ret) = (one.params.clone(), one.ret.clone());
            for ((p, g), a) in params.iter().zip(&given).zip(args) {
                self.fits(p.as_ref(), g.as_ref(), span(a));
            }
            return ret;
        }
        let (ret, float_args) = builtin(&name, &given)?;
        if float_args {
            for (g, a) in given.iter().zip(args) {
                self.fits(Some(&FLOAT), g.as_ref(), span(a));
            }
        }
        ret
    }
}

fn name(b: Base) -> &'static str {
    match b {
        Base::Float => "a float",
        Base::Int => "an int",
        Base::Bool => "a bool",
    }
}

fn arrayed(ty: Option<Ty>, array: bool) -> Option<Ty> {
    match array {
        true => ty.map(|t| Ty::Array(Box::new(t))),
        false => ty,
    }
}

/// The type of `a op b` for two operands of one base type.
fn arithmetic(op: &ast::BinaryOpData, a: Ty, b: Ty) -> Option<Ty> {
    let (
        Ty::Num {
            base,
            rows: ra,
            cols: ca,
        },
        Ty::Num {
            rows: rb, cols: cb, ..
        },
    ) = (&a, &b)
    else {
        return None;
    };
    let base = *base;
    let scalar = |r: u8, c: u8| r == 1 && c == 1;
    Some(match (ra, ca, rb, cb) {
        _ if scalar(*ra, *ca) => b,
        _ if scalar(*rb, *cb) => a,
        _ if !matches!(op, ast::BinaryOpData::Mult) || (*ca == 1 && *cb == 1) => a,
        // matrix * vector, vector * matrix, matrix * matrix
        (_, _, _, 1) => num(base, *ra, 1),
        (_, 1, _, _) => num(base, *cb, 1),
        _ => num(base, *ra, *cb),
    })
}

/// A GLSL 1.10 built-in function's result type, and whether its arguments
/// are all floats (every one of its overloads takes only floats).
fn builtin(name: &str, args: &[Option<Ty>]) -> Option<(Option<Ty>, bool)> {
    let first = args.first().cloned().flatten();
    let last = args.last().cloned().flatten();
    Some(match name {
        "radians" | "degrees" | "sin" | "cos" | "tan" | "asin" | "acos" | "atan" | "pow"
        | "exp" | "log" | "exp2" | "log2" | "sqrt" | "inversesqrt" | "abs" | "sign" | "floor"
        | "ceil" | "fract" | "mod" | "min" | "max" | "clamp" | "mix" | "normalize"
        | "faceforward" | "reflect" | "refract" | "dFdx" | "dFdy" | "fwidth" | "matrixCompMult" => {
            (first, true)
        }
        "step" | "smoothstep" => (last, true),
        "length" | "distance" | "dot" => (Some(FLOAT), true),
        "cross" => (Some(num(Base::Float, 3, 1)), true),
        "texture1D" | "texture1DProj" | "texture1DLod" | "texture1DProjLod" | "texture2D"
        | "texture2DProj" | "texture2DLod" | "texture2DProjLod" | "texture3D" | "texture3DProj"
        | "texture3DLod" | "texture3DProjLod" | "textureCube" | "textureCubeLod" | "shadow1D"
        | "shadow2D" | "shadow1DProj" | "shadow2DProj" | "shadow1DLod" | "shadow2DLod"
        | "shadow1DProjLod" | "shadow2DProjLod" => (Some(num(Base::Float, 4, 1)), true),
        "ftransform" => (Some(num(Base::Float, 4, 1)), false),
        _ => return None,
    })
}
