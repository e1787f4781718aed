//! The values an evaluation holds: scalars, vectors and matrices of
//! components, composites (structs, arrays), pointers into variables, and
//! handles of images and samplers. A float component is a [`Bounded`]: its
//! f64 value and the error an f32 device may have made computing it.

use naga::{Handle, Module, Scalar, ScalarKind, TypeInner};

use super::Stop;
use crate::reference::num::{Bounded, Num};

/// One component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sc {
    F(Bounded),
    I(i32),
    U(u32),
    B(bool),
}

impl Sc {
    pub(super) fn float(self) -> Result<Bounded, Stop> {
        match self {
            Sc::F(b) => Ok(b),
            other => Err(Stop::Unsupported(format!(
                "a float operation on `{other:?}`"
            ))),
        }
    }

    pub(super) fn boolean(self) -> Result<bool, Stop> {
        match self {
            Sc::B(b) => Ok(b),
            other => Err(Stop::Unsupported(format!(
                "a boolean operation on `{other:?}`"
            ))),
        }
    }

    /// The component as an index or selector.
    pub(super) fn integer(self) -> Result<i64, Stop> {
        match self {
            Sc::I(i) => Ok(i64::from(i)),
            Sc::U(u) => Ok(i64::from(u)),
            other => Err(Stop::Unsupported(format!("`{other:?}` as an index"))),
        }
    }
}

/// Where a pointer leads: a variable, then a path of member or element
/// indices into it.
#[derive(Debug, Clone, PartialEq)]
pub struct Ptr {
    pub root: Root,
    pub path: Vec<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Root {
    /// A function's local, in the frame of the call that owns it.
    Local {
        frame: usize,
        var: Handle<naga::LocalVariable>,
    },
    Global(Handle<naga::GlobalVariable>),
}

#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Scalar(Sc),
    Vector(Vec<Sc>),
    /// Columns of `rows` floats.
    Matrix(Vec<Vec<Bounded>>),
    /// Struct members or array elements.
    Composite(Vec<Value>),
    Pointer(Ptr),
    /// An image or a sampler (a global of that type).
    Resource(Handle<naga::GlobalVariable>),
}

impl Value {
    /// The components of a scalar or a vector.
    pub(super) fn components(&self) -> Result<Vec<Sc>, Stop> {
        match self {
            Value::Scalar(s) => Ok(vec![*s]),
            Value::Vector(v) => Ok(v.clone()),
            other => Err(Stop::Unsupported(format!(
                "a component-wise operation on {}",
                other.kind()
            ))),
        }
    }

    /// A scalar or vector from components (one component: a scalar).
    pub(super) fn of(mut c: Vec<Sc>, vector: bool) -> Value {
        if c.len() == 1 && !vector {
            Value::Scalar(c.remove(0))
        } else {
            Value::Vector(c)
        }
    }

    pub(super) fn scalar(&self) -> Result<Sc, Stop> {
        match self {
            Value::Scalar(s) => Ok(*s),
            other => Err(Stop::Unsupported(format!(
                "{} where a scalar is needed",
                other.kind()
            ))),
        }
    }

    pub(super) fn pointer(&self) -> Result<&Ptr, Stop> {
        match self {
            Value::Pointer(p) => Ok(p),
            other => Err(Stop::Unsupported(format!(
                "{} where a pointer is needed",
                other.kind()
            ))),
        }
    }

    pub(super) fn kind(&self) -> &'static str {
        match self {
            Value::Scalar(_) => "a scalar",
            Value::Vector(_) => "a vector",
            Value::Matrix(_) => "a matrix",
            Value::Composite(_) => "a struct or an array",
            Value::Pointer(_) => "a pointer",
            Value::Resource(_) => "an image or a sampler",
        }
    }

    /// The part of a value at index `i` (member, element, column or
    /// component).
    pub(super) fn part(&self, i: usize) -> Result<Value, Stop> {
        let out = || Stop::Unstable(format!("an index {i} out of range"));
        match self {
            Value::Vector(v) => v.get(i).map(|s| Value::Scalar(*s)).ok_or_else(out),
            Value::Matrix(m) => m
                .get(i)
                .map(|c| Value::Vector(c.iter().map(|b| Sc::F(*b)).collect()))
                .ok_or_else(out),
            Value::Composite(c) => c.get(i).cloned().ok_or_else(out),
            other => Err(Stop::Unsupported(format!("indexing {}", other.kind()))),
        }
    }

    /// Replaces the part at `path` with `v`.
    pub(super) fn set(&mut self, path: &[usize], v: Value) -> Result<(), Stop> {
        let Some((&i, rest)) = path.split_first() else {
            *self = v;
            return Ok(());
        };
        let out = || Stop::Unstable(format!("a store at index {i} out of range"));
        match self {
            Value::Composite(c) => c.get_mut(i).ok_or_else(out)?.set(rest, v),
            Value::Vector(c) if rest.is_empty() => {
                *c.get_mut(i).ok_or_else(out)? = v.scalar()?;
                Ok(())
            }
            Value::Matrix(m) => {
                let col = m.get_mut(i).ok_or_else(out)?;
                let mut whole = Value::Vector(col.iter().map(|b| Sc::F(*b)).collect());
                whole.set(rest, v)?;
                *col = whole
                    .components()?
                    .into_iter()
                    .map(Sc::float)
                    .collect::<Result<_, _>>()?;
                Ok(())
            }
            other => Err(Stop::Unsupported(format!("storing into {}", other.kind()))),
        }
    }

    /// The value at `path`.
    pub(super) fn get(&self, path: &[usize]) -> Result<Value, Stop> {
        match path.split_first() {
            None => Ok(self.clone()),
            Some((&i, rest)) => self.part(i)?.get(rest),
        }
    }
}

/// The zero value of a type.
pub fn zero(module: &Module, ty: Handle<naga::Type>) -> Result<Value, Stop> {
    let z = |s: Scalar| scalar_zero(s);
    Ok(match &module.types[ty].inner {
        TypeInner::Scalar(s) => Value::Scalar(z(*s)?),
        TypeInner::Vector { size, scalar } => Value::Vector(vec![z(*scalar)?; *size as usize]),
        TypeInner::Matrix { columns, rows, .. } => {
            Value::Matrix(vec![
                vec![Bounded::default(); *rows as usize];
                *columns as usize
            ])
        }
        TypeInner::Array { base, size, .. } => {
            let n = array_len(size)?;
            Value::Composite(vec![zero(module, *base)?; n])
        }
        TypeInner::Struct { members, .. } => Value::Composite(
            members
                .iter()
                .map(|m| zero(module, m.ty))
                .collect::<Result<_, _>>()?,
        ),
        other => return Err(Stop::Unsupported(format!("a zero value of `{other:?}`"))),
    })
}

fn scalar_zero(s: Scalar) -> Result<Sc, Stop> {
    Ok(match s.kind {
        ScalarKind::Float if s.width == 4 => Sc::F(Bounded::default()),
        ScalarKind::Sint if s.width == 4 => Sc::I(0),
        ScalarKind::Uint if s.width == 4 => Sc::U(0),
        ScalarKind::Bool => Sc::B(false),
        _ => return Err(Stop::Unsupported(format!("the scalar type `{s:?}`"))),
    })
}

pub(super) fn array_len(size: &naga::ArraySize) -> Result<usize, Stop> {
    match size {
        naga::ArraySize::Constant(n) => Ok(n.get() as usize),
        _ => Err(Stop::Unsupported(format!("an array of size `{size:?}`"))),
    }
}

/// Reads a value of type `ty` from a uniform buffer's bytes at `offset`,
/// by the IR's layout (member offsets, array strides, matrix columns
/// aligned as their vectors).
pub fn decode(
    module: &Module,
    ty: Handle<naga::Type>,
    bytes: &[u8],
    offset: usize,
) -> Result<Value, Stop> {
    let word = |at: usize| -> Result<[u8; 4], Stop> {
        bytes
            .get(at..at + 4)
            .map(|b| [b[0], b[1], b[2], b[3]])
            .ok_or_else(|| {
                Stop::Unsupported(format!(
                    "a uniform read past the buffer's {} bytes",
                    bytes.len()
                ))
            })
    };
    let sc = |s: Scalar, at: usize| -> Result<Sc, Stop> {
        let w = word(at)?;
        Ok(match s.kind {
            ScalarKind::Float if s.width == 4 => Sc::F(Bounded::input(f32::from_le_bytes(w))),
            ScalarKind::Sint => Sc::I(i32::from_le_bytes(w)),
            ScalarKind::Uint => Sc::U(u32::from_le_bytes(w)),
            ScalarKind::Bool => Sc::B(u32::from_le_bytes(w) != 0),
            _ => {
                return Err(Stop::Unsupported(format!(
                    "a uniform of scalar type `{s:?}`"
                )))
            }
        })
    };
    Ok(match &module.types[ty].inner {
        TypeInner::Scalar(s) => Value::Scalar(sc(*s, offset)?),
        TypeInner::Vector { size, scalar } => Value::Vector(
            (0..*size as usize)
                .map(|i| sc(*scalar, offset + 4 * i))
                .collect::<Result<_, _>>()?,
        ),
        TypeInner::Matrix {
            columns,
            rows,
            scalar,
        } => {
            let stride = if *rows as usize == 2 { 8 } else { 16 };
            let mut m = Vec::new();
            for c in 0..*columns as usize {
                let mut col = Vec::new();
                for r in 0..*rows as usize {
                    col.push(sc(*scalar, offset + c * stride + 4 * r)?.float()?);
                }
                m.push(col);
            }
            Value::Matrix(m)
        }
        TypeInner::Array { base, size, stride } => {
            let n = array_len(size)?;
            Value::Composite(
                (0..n)
                    .map(|i| decode(module, *base, bytes, offset + i * *stride as usize))
                    .collect::<Result<_, _>>()?,
            )
        }
        TypeInner::Struct { members, .. } => Value::Composite(
            members
                .iter()
                .map(|m| decode(module, m.ty, bytes, offset + m.offset as usize))
                .collect::<Result<_, _>>()?,
        ),
        other => return Err(Stop::Unsupported(format!("a uniform of type `{other:?}`"))),
    })
}
