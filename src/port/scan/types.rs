//! Types and constant values: a declaration's GLSL type, array sizes from
//! constant expressions, initialiser values and literal types.

use super::*;

impl Scanner<'_> {
    /// The GLSL type of a declarator; reports types the port cannot size.
    pub(super) fn ty(
        &mut self,
        spec: &ast::TypeSpecifier,
        declarator_array: Option<&ast::ArraySpecifier>,
    ) -> Option<GlslType> {
        let mut t = match self.non_array(&spec.ty) {
            Ok(t) => t,
            Err(msg) => {
                self.unsupported(span(spec), msg, "");
                return None;
            }
        };
        // `float[2] a[3]` is an array of 3 arrays of 2: the declarator's
        // dimensions are outermost.
        for arr in [spec.array_specifier.as_ref(), declarator_array]
            .into_iter()
            .flatten()
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
        {
            for dim in arr.dimensions.iter().rev() {
                let len = match &dim.content {
                    ast::ArraySpecifierDimensionData::Unsized => None,
                    ast::ArraySpecifierDimensionData::ExplicitlySized(e) => {
                        match self
                            .const_int(e)
                            .filter(|n| (1..=i64::from(u32::MAX)).contains(n))
                        {
                            Some(n) => Some(n as u32),
                            None => {
                                self.unsupported(
                                    span(dim),
                                    "an array size must be a positive integer constant \
                                    expression (literals and earlier `const int`s)",
                                    "",
                                );
                                return None;
                            }
                        }
                    }
                };
                t = GlslType::Array {
                    element: Box::new(t),
                    len,
                };
            }
        }
        Some(t)
    }

    /// The value of an integer constant expression: literals, earlier
    /// global `const int`/`const uint`s, and `+ - * / %`, unary minus and
    /// parentheses over them (GLSL 4.60 section 4.3.3); `None` otherwise.
    /// The components of a constant initializer, flat: literals, their
    /// negation, integer constants, and constructors of those
    /// (`vec3(1.0)`, `float[](0.2, 0.1)`).
    pub(super) fn const_values(&self, i: &ast::Initializer) -> Option<Vec<f64>> {
        match &i.content {
            ast::InitializerData::Simple(e) => self.const_expr_values(e),
            ast::InitializerData::List(items) => {
                let mut out = Vec::new();
                for item in items {
                    out.extend(self.const_values(item)?);
                }
                Some(out)
            }
        }
    }

    /// A uniform's initializer must have its type, or one GLSL converts
    /// to it implicitly (GLSL 4.60 sections 4.3.5 and 4.1.10), where the
    /// initializer's syntax says its type (a literal or a constructor).
    pub(super) fn initializer_type(&mut self, name: &str, ty: &GlslType, e: &ast::Expr) {
        let Some(given) = self.literal_type(e) else {
            return;
        };
        let widens = |from: Scalar, to: Scalar| {
            from == to
                || matches!(
                    (from, to),
                    (Scalar::Int, Scalar::Uint | Scalar::Float | Scalar::Double)
                        | (Scalar::Uint | Scalar::Float, Scalar::Double)
                        | (Scalar::Uint, Scalar::Float)
                )
        };
        let converts = match (&given, ty) {
            (GlslType::Scalar { scalar: a }, GlslType::Scalar { scalar: b }) => widens(*a, *b),
            (GlslType::Vector { scalar: a, size: n }, GlslType::Vector { scalar: b, size: m }) => {
                n == m && widens(*a, *b)
            }
            (GlslType::Array { element: a, len: n }, GlslType::Array { element: b, len: m }) => {
                a == b && (n == m || m.is_none())
            }
            (a, b) => a == b,
        };
        if !converts {
            self.out.errors.push(Diagnostic::error(
                crate::diag::Code::PortSyntax,
                format!(
                    "the initializer of uniform `{name}` is a `{given}`, its type a `{ty}` \
                     (GLSL converts neither into the other)"
                ),
                self.loc(span(e)),
            ));
        }
    }

    /// An expression's type where its syntax says it: a literal, its
    /// negation, a constructor.
    pub(super) fn literal_type(&mut self, e: &ast::Expr) -> Option<GlslType> {
        use ast::ExprData as E;
        Some(match &e.content {
            E::FloatConst(_) => GlslType::scalar(Scalar::Float),
            E::DoubleConst(_) => GlslType::scalar(Scalar::Double),
            E::IntConst(_) => GlslType::scalar(Scalar::Int),
            E::UIntConst(_) => GlslType::scalar(Scalar::Uint),
            E::BoolConst(_) => GlslType::scalar(Scalar::Bool),
            E::Unary(op, a) if op.content == ast::UnaryOpData::Minus => self.literal_type(a)?,
            E::FunCall(f, args) => match &f.content {
                ast::FunIdentifierData::TypeSpecifier(t) => {
                    let ty = self.non_array(&t.ty).ok()?;
                    match &t.array_specifier {
                        None => ty,
                        // `float[](a, b)`: as many elements as arguments.
                        Some(_) => GlslType::array(ty, args.len() as u32),
                    }
                }
                _ => return None,
            },
            _ => return None,
        })
    }

    pub(super) fn const_expr_values(&self, e: &ast::Expr) -> Option<Vec<f64>> {
        use ast::ExprData as E;
        match &e.content {
            E::FloatConst(x) => Some(vec![f64::from(*x)]),
            E::DoubleConst(x) => Some(vec![*x]),
            E::BoolConst(b) => Some(vec![f64::from(u8::from(*b))]),
            E::Unary(op, a) if op.content == ast::UnaryOpData::Minus => {
                Some(self.const_expr_values(a)?.into_iter().map(|x| -x).collect())
            }
            E::FunCall(_, args) => {
                let mut out = Vec::new();
                for a in args {
                    out.extend(self.const_expr_values(a)?);
                }
                Some(out)
            }
            _ => self.const_int(e).map(|i| vec![i as f64]),
        }
    }

    pub(super) fn const_int(&self, e: &ast::Expr) -> Option<i64> {
        use ast::ExprData as E;
        Some(match &e.content {
            E::IntConst(n) => i64::from(*n),
            E::UIntConst(n) => i64::from(*n),
            E::Variable(id) => *self.consts.get(id.0.as_str())?,
            E::Unary(op, a) => match op.content {
                ast::UnaryOpData::Minus => -self.const_int(a)?,
                ast::UnaryOpData::Add => self.const_int(a)?,
                _ => return None,
            },
            E::Binary(op, a, b) => {
                let (a, b) = (self.const_int(a)?, self.const_int(b)?);
                match op.content {
                    ast::BinaryOpData::Add => a.checked_add(b)?,
                    ast::BinaryOpData::Sub => a.checked_sub(b)?,
                    ast::BinaryOpData::Mult => a.checked_mul(b)?,
                    ast::BinaryOpData::Div => a.checked_div(b)?,
                    ast::BinaryOpData::Mod => a.checked_rem(b)?,
                    _ => return None,
                }
            }
            _ => return None,
        })
    }

    pub(super) fn non_array(&mut self, t: &ast::TypeSpecifierNonArray) -> Result<GlslType, String> {
        use ast::TypeSpecifierNonArrayData as T;
        use Scalar::*;
        let v = GlslType::vector;
        let m = GlslType::matrix;
        Ok(match &t.content {
            T::Float => GlslType::scalar(Float),
            T::Double => GlslType::scalar(Double),
            T::Int => GlslType::scalar(Int),
            T::UInt => GlslType::scalar(Uint),
            T::Bool => GlslType::scalar(Bool),
            T::Vec2 => v(Float, 2),
            T::Vec3 => v(Float, 3),
            T::Vec4 => v(Float, 4),
            T::DVec2 => v(Double, 2),
            T::DVec3 => v(Double, 3),
            T::DVec4 => v(Double, 4),
            T::IVec2 => v(Int, 2),
            T::IVec3 => v(Int, 3),
            T::IVec4 => v(Int, 4),
            T::UVec2 => v(Uint, 2),
            T::UVec3 => v(Uint, 3),
            T::UVec4 => v(Uint, 4),
            T::BVec2 => v(Bool, 2),
            T::BVec3 => v(Bool, 3),
            T::BVec4 => v(Bool, 4),
            T::Mat2 | T::Mat22 => m(2, 2),
            T::Mat3 | T::Mat33 => m(3, 3),
            T::Mat4 | T::Mat44 => m(4, 4),
            T::Mat23 => m(2, 3),
            T::Mat24 => m(2, 4),
            T::Mat32 => m(3, 2),
            T::Mat34 => m(3, 4),
            T::Mat42 => m(4, 2),
            T::Mat43 => m(4, 3),
            T::Struct(s) => {
                let name = s.name.as_ref().map(|n| n.0.to_string()).unwrap_or_default();
                let fields = self
                    .members(&s.fields)
                    .into_iter()
                    .map(|m| (m.name, m.ty))
                    .collect();
                GlslType::Struct { name, fields }
            }
            T::TypeName(n) => match self.out.structs.get(n.0.as_str()) {
                Some(t) => t.clone(),
                None => return Err(format!("unknown type `{}`", n.0)),
            },
            other => GlslType::Opaque {
                name: format!("{other:?}").to_lowercase(),
            },
        })
    }
}
