//! GLSL types as the user wrote them, independent of any compiler's IR.
//!
//! The layout checks compute std140 from these, so they must come from the
//! original source, not from naga's translation.

use serde::Serialize;
use std::fmt;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Scalar {
    Float,
    Double,
    Int,
    Uint,
    Bool,
}

impl Scalar {
    /// Size in bytes of one component in a buffer (bool is stored as a 32-bit value).
    pub fn size(self) -> u32 {
        match self {
            Scalar::Double => 8,
            _ => 4,
        }
    }

    fn vector_prefix(self) -> &'static str {
        match self {
            Scalar::Float => "",
            Scalar::Double => "d",
            Scalar::Int => "i",
            Scalar::Uint => "u",
            Scalar::Bool => "b",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum GlslType {
    Scalar {
        scalar: Scalar,
    },
    Vector {
        scalar: Scalar,
        size: u32,
    },
    /// `columns` column vectors of `rows` components.
    Matrix {
        scalar: Scalar,
        columns: u32,
        rows: u32,
    },
    Array {
        element: Box<GlslType>,
        /// `None` for a runtime-sized array.
        len: Option<u32>,
    },
    Struct {
        name: String,
        fields: Vec<(String, GlslType)>,
    },
    /// Samplers, images and other types that cannot live in a buffer.
    Opaque {
        name: String,
    },
}

impl GlslType {
    pub fn scalar(scalar: Scalar) -> Self {
        GlslType::Scalar { scalar }
    }

    pub fn vector(scalar: Scalar, size: u32) -> Self {
        GlslType::Vector { scalar, size }
    }

    pub fn matrix(columns: u32, rows: u32) -> Self {
        GlslType::Matrix {
            scalar: Scalar::Float,
            columns,
            rows,
        }
    }

    pub fn array(element: GlslType, len: u32) -> Self {
        GlslType::Array {
            element: Box::new(element),
            len: Some(len),
        }
    }

    /// Why `given` values cannot fill a variable of this type, if they
    /// cannot (the one component-count check of case tables and probes).
    pub fn count_mismatch(&self, given: usize) -> Option<String> {
        let want = self.components();
        (given != want).then(|| format!("has {given} components, `{self}` needs {want}"))
    }

    /// Components of a scalar or vector (1 for a scalar).
    pub fn components(&self) -> usize {
        match self {
            GlslType::Vector { size, .. } => *size as usize,
            _ => 1,
        }
    }

    pub fn is_opaque(&self) -> bool {
        match self {
            GlslType::Opaque { .. } => true,
            GlslType::Array { element, .. } => element.is_opaque(),
            _ => false,
        }
    }
}

impl fmt::Display for GlslType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GlslType::Scalar { scalar } => write!(f, "{}", scalar_name(*scalar)),
            GlslType::Vector { scalar, size } => write!(f, "{}vec{size}", scalar.vector_prefix()),
            GlslType::Matrix {
                scalar,
                columns,
                rows,
            } => {
                let p = if *scalar == Scalar::Double { "d" } else { "" };
                if columns == rows {
                    write!(f, "{p}mat{columns}")
                } else {
                    write!(f, "{p}mat{columns}x{rows}")
                }
            }
            GlslType::Array { .. } => {
                // GLSL writes the outer size first: `float[2][3]` is two
                // arrays of three floats.
                let mut t = self;
                let mut dims = String::new();
                while let GlslType::Array { element, len } = t {
                    match len {
                        Some(n) => dims.push_str(&format!("[{n}]")),
                        None => dims.push_str("[]"),
                    }
                    t = element;
                }
                write!(f, "{t}{dims}")
            }
            GlslType::Struct { name, .. } => write!(f, "{name}"),
            GlslType::Opaque { name } => write!(f, "{name}"),
        }
    }
}

fn scalar_name(s: Scalar) -> &'static str {
    match s {
        Scalar::Float => "float",
        Scalar::Double => "double",
        Scalar::Int => "int",
        Scalar::Uint => "uint",
        Scalar::Bool => "bool",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_matches_glsl_spelling() {
        assert_eq!(GlslType::matrix(3, 3).to_string(), "mat3");
        assert_eq!(GlslType::matrix(4, 2).to_string(), "mat4x2");
        assert_eq!(GlslType::vector(Scalar::Int, 2).to_string(), "ivec2");
        let a = GlslType::array(GlslType::scalar(Scalar::Float), 4);
        assert_eq!(a.to_string(), "float[4]");
    }
}
