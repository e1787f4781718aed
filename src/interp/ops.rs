//! Operators and conversions: component-wise arithmetic over [`Bounded`]
//! floats and wrapping 32-bit integers, matrix products as sums of
//! products (each rounded, as the device may), comparisons that flag a
//! margin inside the operands' bounds.

use naga::{BinaryOperator as B, ScalarKind, UnaryOperator};

use super::math::dot;
use super::value::{Sc, Value};
use super::{Flags, Stop};
use crate::reference::num::{Bounded, U};

pub(super) fn unary(op: UnaryOperator, v: &Value) -> Result<Value, Stop> {
    let f = |s: Sc| -> Result<Sc, Stop> {
        Ok(match (op, s) {
            (UnaryOperator::Negate, Sc::F(b)) => Sc::F(-b),
            (UnaryOperator::Negate, Sc::I(i)) => Sc::I(i.wrapping_neg()),
            (UnaryOperator::LogicalNot, Sc::B(b)) => Sc::B(!b),
            (UnaryOperator::BitwiseNot, Sc::I(i)) => Sc::I(!i),
            (UnaryOperator::BitwiseNot, Sc::U(u)) => Sc::U(!u),
            (UnaryOperator::BitwiseNot, Sc::B(b)) => Sc::B(!b),
            (op, s) => return Err(Stop::Unsupported(format!("`{op:?}` on `{s:?}`"))),
        })
    };
    match v {
        Value::Matrix(m) if op == UnaryOperator::Negate => Ok(Value::Matrix(
            m.iter().map(|c| c.iter().map(|b| -*b).collect()).collect(),
        )),
        v => Ok(Value::of(
            v.components()?
                .into_iter()
                .map(f)
                .collect::<Result<_, _>>()?,
            matches!(v, Value::Vector(_)),
        )),
    }
}

pub(super) fn binary(op: B, l: &Value, r: &Value, flags: &mut Flags) -> Result<Value, Stop> {
    match (l, r) {
        (Value::Matrix(_), _) | (_, Value::Matrix(_)) => matrix(op, l, r),
        _ => {
            let (a, b) = (l.components()?, r.components()?);
            let n = a.len().max(b.len());
            let at = |c: &[Sc], i: usize| if c.len() == 1 { c[0] } else { c[i] };
            if a.len() != b.len() && a.len() != 1 && b.len() != 1 {
                return Err(Stop::Unsupported("operands of unequal lengths".into()));
            }
            let c = (0..n)
                .map(|i| scalar(op, at(&a, i), at(&b, i), flags))
                .collect::<Result<Vec<_>, _>>()?;
            let vector = matches!(l, Value::Vector(_)) || matches!(r, Value::Vector(_));
            Ok(Value::of(c, vector))
        }
    }
}

/// A float comparison: which way it goes by the f64 values, ambiguous
/// where the margin is inside the bounds.
fn compare(op: B, a: Bounded, b: Bounded, flags: &mut Flags) -> bool {
    let margin = a.e + b.e;
    if margin > 0.0 && (a.v - b.v).abs() <= margin {
        flags.ambiguous(format!(
            "a comparison of {} and {} within their bound {margin:e}",
            a.v, b.v
        ));
    }
    match op {
        B::Less => a.v < b.v,
        B::LessEqual => a.v <= b.v,
        B::Greater => a.v > b.v,
        B::GreaterEqual => a.v >= b.v,
        B::Equal => a.v == b.v,
        _ => a.v != b.v,
    }
}

fn ordered<T: PartialOrd>(op: B, a: T, b: T) -> bool {
    match op {
        B::Less => a < b,
        B::LessEqual => a <= b,
        B::Greater => a > b,
        B::GreaterEqual => a >= b,
        B::Equal => a == b,
        _ => a != b,
    }
}

fn is_comparison(op: B) -> bool {
    matches!(
        op,
        B::Less | B::LessEqual | B::Greater | B::GreaterEqual | B::Equal | B::NotEqual
    )
}

fn scalar(op: B, a: Sc, b: Sc, flags: &mut Flags) -> Result<Sc, Stop> {
    if is_comparison(op) {
        return Ok(Sc::B(match (a, b) {
            (Sc::F(x), Sc::F(y)) => compare(op, x, y, flags),
            (Sc::I(x), Sc::I(y)) => ordered(op, x, y),
            (Sc::U(x), Sc::U(y)) => ordered(op, x, y),
            (Sc::B(x), Sc::B(y)) => ordered(op, x, y),
            (a, b) => return Err(Stop::Unsupported(format!("comparing `{a:?}` and `{b:?}`"))),
        }));
    }
    Ok(match (a, b) {
        (Sc::F(x), Sc::F(y)) => Sc::F(float(op, x, y, flags)?),
        (Sc::I(x), Sc::I(y)) => Sc::I(sint(op, x, y)?),
        (Sc::I(x), Sc::U(y)) if matches!(op, B::ShiftLeft | B::ShiftRight) => {
            Sc::I(sint(op, x, y as i32)?)
        }
        (Sc::U(x), Sc::U(y)) => Sc::U(uint(op, x, y)?),
        (Sc::B(x), Sc::B(y)) => Sc::B(match op {
            B::LogicalAnd | B::And => x && y,
            B::LogicalOr | B::InclusiveOr => x || y,
            B::ExclusiveOr => x != y,
            op => return Err(Stop::Unsupported(format!("`{op:?}` on booleans"))),
        }),
        (a, b) => {
            return Err(Stop::Unsupported(format!(
                "`{op:?}` on `{a:?}` and `{b:?}`"
            )))
        }
    })
}

fn float(op: B, x: Bounded, y: Bounded, flags: &mut Flags) -> Result<Bounded, Stop> {
    let exact = |b: Bounded| {
        // A correctly rounded operation on exact operands whose result an
        // f32 holds makes no error (`0.5 * 4.0` is 2 on every device).
        if x.e == 0.0 && y.e == 0.0 && f64::from(b.v as f32) == b.v {
            Bounded::new(b.v, 0.0)
        } else {
            b
        }
    };
    Ok(match op {
        B::Add => exact(x + y),
        B::Subtract => exact(x - y),
        B::Multiply => exact(x * y),
        B::Divide => {
            if y.v == 0.0 {
                return Err(Stop::Unstable(format!("a division of {} by zero", x.v)));
            }
            x / y
        }
        B::Modulo => {
            // WGSL's `%` on floats: x - y * trunc(x / y).
            if y.v == 0.0 {
                return Err(Stop::Unstable("a float remainder by zero".into()));
            }
            let q = x / y;
            if q.e > 0.0 && (q.v - q.e).trunc() != (q.v + q.e).trunc() {
                flags.ambiguous(format!(
                    "a remainder whose quotient {} is within its bound of an integer",
                    q.v
                ));
            }
            x - y * Bounded::new(q.v.trunc(), 0.0)
        }
        op => return Err(Stop::Unsupported(format!("`{op:?}` on floats"))),
    })
}

fn shift_amount(y: i64) -> Result<u32, Stop> {
    if !(0..32).contains(&y) {
        return Err(Stop::Unstable(format!("a shift by {y}: undefined in GLSL")));
    }
    Ok(y as u32)
}

fn sint(op: B, x: i32, y: i32) -> Result<i32, Stop> {
    Ok(match op {
        B::Add => x.wrapping_add(y),
        B::Subtract => x.wrapping_sub(y),
        B::Multiply => x.wrapping_mul(y),
        B::Divide | B::Modulo if y == 0 || (x == i32::MIN && y == -1) => {
            return Err(Stop::Unstable(format!("an integer division of {x} by {y}")))
        }
        B::Divide => x / y,
        B::Modulo => x % y,
        B::And => x & y,
        B::InclusiveOr => x | y,
        B::ExclusiveOr => x ^ y,
        B::ShiftLeft => x.wrapping_shl(shift_amount(i64::from(y))?),
        B::ShiftRight => x >> shift_amount(i64::from(y))?,
        op => return Err(Stop::Unsupported(format!("`{op:?}` on ints"))),
    })
}

fn uint(op: B, x: u32, y: u32) -> Result<u32, Stop> {
    Ok(match op {
        B::Add => x.wrapping_add(y),
        B::Subtract => x.wrapping_sub(y),
        B::Multiply => x.wrapping_mul(y),
        B::Divide | B::Modulo if y == 0 => {
            return Err(Stop::Unstable(format!("an integer division of {x} by 0")))
        }
        B::Divide => x / y,
        B::Modulo => x % y,
        B::And => x & y,
        B::InclusiveOr => x | y,
        B::ExclusiveOr => x ^ y,
        B::ShiftLeft => x.wrapping_shl(shift_amount(i64::from(y))?),
        B::ShiftRight => x >> shift_amount(i64::from(y))?,
        op => return Err(Stop::Unsupported(format!("`{op:?}` on uints"))),
    })
}

fn floats(v: &Value) -> Result<Vec<Bounded>, Stop> {
    v.components()?.into_iter().map(Sc::float).collect()
}

fn fvec(c: Vec<Bounded>) -> Value {
    Value::Vector(c.into_iter().map(Sc::F).collect())
}

/// Row `r` of a matrix given as columns.
fn row(m: &[Vec<Bounded>], r: usize) -> Vec<Bounded> {
    m.iter().map(|c| c[r]).collect()
}

fn matrix(op: B, l: &Value, r: &Value) -> Result<Value, Stop> {
    let each = |a: &[Vec<Bounded>], b: &[Vec<Bounded>], f: fn(Bounded, Bounded) -> Bounded| {
        Value::Matrix(
            a.iter()
                .zip(b)
                .map(|(x, y)| x.iter().zip(y).map(|(p, q)| f(*p, *q)).collect())
                .collect(),
        )
    };
    Ok(match (op, l, r) {
        (B::Add, Value::Matrix(a), Value::Matrix(b)) => each(a, b, |x, y| x + y),
        (B::Subtract, Value::Matrix(a), Value::Matrix(b)) => each(a, b, |x, y| x - y),
        (B::Multiply, Value::Matrix(a), Value::Matrix(b)) => Value::Matrix(
            b.iter()
                .map(|col| {
                    (0..a[0].len())
                        .map(|i| dot(&row(a, i), col))
                        .collect::<Result<_, _>>()
                })
                .collect::<Result<_, _>>()?,
        ),
        (B::Multiply, Value::Matrix(a), Value::Vector(_)) => {
            let v = floats(r)?;
            fvec(
                (0..a[0].len())
                    .map(|i| dot(&row(a, i), &v))
                    .collect::<Result<_, _>>()?,
            )
        }
        (B::Multiply, Value::Vector(_), Value::Matrix(b)) => {
            let v = floats(l)?;
            fvec(b.iter().map(|col| dot(&v, col)).collect::<Result<_, _>>()?)
        }
        (B::Multiply, Value::Matrix(a), Value::Scalar(s))
        | (B::Multiply, Value::Scalar(s), Value::Matrix(a)) => {
            let k = s.float()?;
            Value::Matrix(
                a.iter()
                    .map(|c| c.iter().map(|x| *x * k).collect())
                    .collect(),
            )
        }
        (op, l, r) => {
            return Err(Stop::Unsupported(format!(
                "`{op:?}` on {} and {}",
                l.kind(),
                r.kind()
            )))
        }
    })
}

/// A conversion (`convert: Some(_)`) or a bitcast (`None`) to `kind`.
pub(super) fn convert(
    v: &Value,
    kind: ScalarKind,
    bitcast: bool,
    flags: &mut Flags,
) -> Result<Value, Stop> {
    let vector = matches!(v, Value::Vector(_));
    if let Value::Matrix(m) = v {
        if kind == ScalarKind::Float {
            return Ok(Value::Matrix(m.clone()));
        }
    }
    let c = v
        .components()?
        .into_iter()
        .map(|s| {
            if bitcast {
                bits(s, kind)
            } else {
                one(s, kind, flags)
            }
        })
        .collect::<Result<_, _>>()?;
    Ok(Value::of(c, vector))
}

fn one(s: Sc, kind: ScalarKind, flags: &mut Flags) -> Result<Sc, Stop> {
    let to_float = |x: f64| {
        // Exact below 2^24; past it the conversion rounds.
        let e = if x.abs() > f64::from(1u32 << 24) {
            x.abs() * U
        } else {
            0.0
        };
        Sc::F(Bounded::new(f64::from(x as f32), e))
    };
    Ok(match (s, kind) {
        (Sc::F(b), ScalarKind::Float) => Sc::F(b),
        (Sc::F(b), ScalarKind::Sint | ScalarKind::Uint) => {
            let t = b.v.trunc();
            if b.e > 0.0 && ((b.v - b.e).trunc() != t || (b.v + b.e).trunc() != t) {
                flags.ambiguous(format!(
                    "a conversion of {} to an integer within its bound of a step",
                    b.v
                ));
            }
            let (lo, hi) = if kind == ScalarKind::Sint {
                (-2147483648.0, 2147483647.0)
            } else {
                (0.0, 4294967295.0)
            };
            if !(lo..=hi).contains(&t) {
                return Err(Stop::Unstable(format!(
                    "a conversion of {} out of the integer's range",
                    b.v
                )));
            }
            if kind == ScalarKind::Sint {
                Sc::I(t as i32)
            } else {
                Sc::U(t as u32)
            }
        }
        (Sc::F(b), ScalarKind::Bool) => {
            if b.e > 0.0 && b.v.abs() <= b.e {
                flags.ambiguous(format!("`bool({})` within its bound of 0", b.v));
            }
            Sc::B(b.v != 0.0)
        }
        (Sc::I(i), ScalarKind::Float) => to_float(f64::from(i)),
        (Sc::U(u), ScalarKind::Float) => to_float(f64::from(u)),
        (Sc::I(i), ScalarKind::Sint) => Sc::I(i),
        (Sc::I(i), ScalarKind::Uint) => Sc::U(i as u32),
        (Sc::U(u), ScalarKind::Sint) => Sc::I(u as i32),
        (Sc::U(u), ScalarKind::Uint) => Sc::U(u),
        (Sc::I(i), ScalarKind::Bool) => Sc::B(i != 0),
        (Sc::U(u), ScalarKind::Bool) => Sc::B(u != 0),
        (Sc::B(b), ScalarKind::Float) => Sc::F(Bounded::new(f64::from(u8::from(b)), 0.0)),
        (Sc::B(b), ScalarKind::Sint) => Sc::I(i32::from(b)),
        (Sc::B(b), ScalarKind::Uint) => Sc::U(u32::from(b)),
        (Sc::B(b), ScalarKind::Bool) => Sc::B(b),
        (s, k) => {
            return Err(Stop::Unsupported(format!(
                "a conversion of `{s:?}` to `{k:?}`"
            )))
        }
    })
}

fn bits(s: Sc, kind: ScalarKind) -> Result<Sc, Stop> {
    let word = match s {
        Sc::F(b) if b.e == 0.0 => (b.v as f32).to_bits(),
        Sc::F(b) => {
            return Err(Stop::Unstable(format!(
                "a bitcast of {} whose device value is known only to {:e}",
                b.v, b.e
            )))
        }
        Sc::I(i) => i as u32,
        Sc::U(u) => u,
        Sc::B(_) => return Err(Stop::Unsupported("a bitcast of a boolean".into())),
    };
    Ok(match kind {
        ScalarKind::Float => Sc::F(Bounded::new(f64::from(f32::from_bits(word)), 0.0)),
        ScalarKind::Sint => Sc::I(word as i32),
        ScalarKind::Uint => Sc::U(word),
        k => return Err(Stop::Unsupported(format!("a bitcast to `{k:?}`"))),
    })
}
