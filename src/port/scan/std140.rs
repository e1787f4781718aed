//! std140 checks of a uniform block's members that naga would accept and
//! lay out otherwise than GL: padded array elements, and the rules of
//! each member's type.

use super::*;

/// The 16-byte element type std140 gives an array element of type `t`
/// (a float, int or uint scalar or 2-vector): `vec4`, `ivec4`, `uvec4`, and
/// the swizzle that reads the original back (`.x`, `.xy`).
pub fn padded_element(t: &GlslType) -> Option<(&'static str, &'static str)> {
    let (scalar, swizzle) = match t {
        GlslType::Scalar { scalar } => (scalar, ".x"),
        GlslType::Vector { scalar, size: 2 } => (scalar, ".xy"),
        // A boolean array of any width: `uvec4` elements (std140 gives a
        // bool 4 bytes and each array element 16; WGSL has no bool in a
        // uniform buffer), each read compared with 0.
        GlslType::Vector {
            scalar: Scalar::Bool,
            size: 3,
        } => return Some(("uvec4", ".xyz")),
        GlslType::Vector {
            scalar: Scalar::Bool,
            size: 4,
        } => return Some(("uvec4", ".xyzw")),
        _ => return None,
    };
    if *scalar == Scalar::Bool {
        return Some(("uvec4", swizzle));
    }
    let ty = match scalar {
        Scalar::Float => "vec4",
        Scalar::Int => "ivec4",
        Scalar::Uint => "uvec4",
        _ => return None,
    };
    Some((ty, swizzle))
}

pub fn std140_member_errors(src: &SourceFile, m: &Member) -> Vec<Diagnostic> {
    let unsupported = |range: Range<usize>, what: String, hint: &str| {
        let d = Diagnostic::error(
            crate::diag::Code::PortUnsupported,
            what,
            Location::new(src, range),
        );
        vec![if hint.is_empty() {
            d
        } else {
            d.with_note(hint)
        }]
    };
    let mut out = Vec::new();
    let range = m.decl_range.clone();
    if m.qualifiers.iter().any(|q| q == "row_major") {
        out.extend(unsupported(
            range.clone(),
            format!(
                "`row_major` member `{}`: naga and WGSL only have column-major matrices",
                m.name
            ),
            "transpose it in the application and drop `row_major`",
        ));
    }
    let (base, arrayed) = match &m.ty {
        GlslType::Array { element, .. } => (element.as_ref(), true),
        t => (t, false),
    };
    match base {
        GlslType::Array { element, .. }
            if !matches!(
                **element,
                GlslType::Vector { size: 4, .. } | GlslType::Matrix { rows: 4, .. }
            ) =>
        {
            out.extend(unsupported(
                range,
                format!(
                    "member `{}` of type `{}`: an array of arrays, whose inner elements std140 \
                    pads to 16 bytes, which the port does not rewrite",
                    m.name, m.ty
                ),
                "flatten it into one array of `vec4` (same bytes) and index it `[i * M + j].x`",
            ))
        }
        // (A lone `mat2`/`matCx2` is ported as `vec4[C]` columns; see `rewrite`.)
        GlslType::Matrix { rows: 2, .. } if !arrayed => {}
        GlslType::Matrix {
            rows: 2, columns, ..
        } => {
            // Every column of every element: `mat2 m[2]` is four columns.
            let len = match &m.ty {
                GlslType::Array { len: Some(n), .. } => *n,
                _ => 1,
            };
            let hint = format!(
                "store it as `vec4` columns (`vec4 {}[{}]`) and rebuild the matrix in the shader",
                m.name,
                columns * len
            );
            out.extend(unsupported(
                range,
                format!(
                    "member `{}` of type `{}`: std140 pads each 2-row column to 16 bytes, \
                        which naga rejects and WGSL's `mat{{C}}x2` (8-byte columns) cannot \
                        express",
                    m.name, m.ty
                ),
                &hint,
            ))
        }
        // (`float[N]`, `int[N]`, `uint[N]`, `vec2[N]`... are ported as
        // `vec4[N]`, the same std140 bytes; see `rewrite`.)
        t if arrayed && padded_element(t).is_some() => {}
        GlslType::Scalar { .. } | GlslType::Vector { size: 2, .. } if arrayed => {
            out.extend(unsupported(
                range,
                format!(
                    "member `{}` of type `{}`: std140 gives each element a 16-byte stride, \
                    which a WGSL uniform array of `{}` cannot express",
                    m.name, m.ty, base
                ),
                if matches!(
                    base,
                    GlslType::Scalar {
                        scalar: Scalar::Bool
                    } | GlslType::Vector {
                        scalar: Scalar::Bool,
                        ..
                    }
                ) {
                    "declare it as `uvec4` elements (same bytes) and compare `.x` with 0u"
                } else {
                    "declare it as `vec4` elements (same bytes) and read `.x` / `.xy`"
                },
            ))
        }
        // (A lone `bool`/`bvecN` member is ported as `uint`/`uvecN`, the
        // same 4 bytes per component in std140; see `rewrite`.)
        GlslType::Scalar {
            scalar: Scalar::Double,
        }
        | GlslType::Vector {
            scalar: Scalar::Double,
            ..
        }
        | GlslType::Matrix {
            scalar: Scalar::Double,
            ..
        } => out.extend(unsupported(
            range,
            format!(
                "member `{}` of type `{}`: WGSL has no 64-bit floats",
                m.name, m.ty
            ),
            "",
        )),
        t if t.is_opaque() => out.extend(unsupported(
            range,
            format!(
                "opaque member `{}` in \
                a uniform block",
                m.name
            ),
            "",
        )),
        _ => {}
    }
    out
}
