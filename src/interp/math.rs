//! Math functions over [`Bounded`] components, each with the error Vulkan's
//! SPIR-V precision appendix allows an f32 device (`precision.md`), and the
//! device family's measured error where the specification gives none
//! ([`Profile`]: `pow`, `acos`).
//!
//! Where the specification leaves the result undefined the case is
//! `unstable` ([`Stop::Unstable`]); where the input's bound straddles a
//! discontinuity (a `floor`, a `step`) the case is ambiguous ([`Flags`]).

use naga::MathFunction as M;

use super::value::{Sc, Value};
use super::{Flags, Stop};
use crate::reference::num::{Arith, Bounded, Profile, U};

/// An f64 result with a propagated error `e`, plus the device's own error:
/// `abs` absolute and `rel` relative to the result. Beyond f32's range the
/// device holds an infinity: no bound.
fn make(v: f64, e: f64, abs: f64, rel: f64) -> Bounded {
    let e = e + abs + rel * v.abs();
    if v.abs() > f64::from(f32::MAX) || e.is_nan() {
        Bounded::new(v, f64::INFINITY)
    } else {
        Bounded::new(v, e)
    }
}

/// The error a monotone function carries over from its input's bound:
/// the farther of its values at the bound's two ends.
fn carried(x: Bounded, f: impl Fn(f64) -> f64) -> f64 {
    if x.e == 0.0 {
        return 0.0;
    }
    let v = f(x.v);
    let (a, b) = (f(x.v - x.e), f(x.v + x.e));
    let d = (a - v).abs().max((b - v).abs());
    if d.is_nan() {
        f64::INFINITY
    } else {
        d
    }
}

fn exact(v: f64) -> Bounded {
    Bounded::new(v, 0.0)
}

/// `max` is exact on a device, so its value lies in
/// `[max(a_lo, b_lo), max(a_hi, b_hi)]`: where the operands' intervals
/// overlap, that interval (so `max(x, 0)` of an `x` whose bound reaches
/// below 0 is surely non-negative, as it is on the device).
fn max(a: Bounded, b: Bounded) -> Bounded {
    let (alo, ahi, blo, bhi) = (a.v - a.e, a.v + a.e, b.v - b.e, b.v + b.e);
    if alo >= bhi || bhi.is_nan() || alo.is_nan() {
        return Arith::max(a, b);
    }
    if blo >= ahi {
        return b;
    }
    let (lo, hi) = (alo.max(blo), ahi.max(bhi));
    Bounded::spanning(lo, hi)
}

fn min(a: Bounded, b: Bounded) -> Bounded {
    -max(-a, -b)
}

fn clamp(x: Bounded, lo: Bounded, hi: Bounded) -> Bounded {
    let c = min(max(x, lo), hi);
    if lo.e == 0.0 && hi.e == 0.0 && lo.v <= hi.v {
        c.inside(lo.v, hi.v)
    } else {
        c
    }
}

/// `f(v)` for a piecewise-constant `f`: ambiguous where the bound reaches
/// past a step.
fn stepwise(x: Bounded, f: impl Fn(f64) -> f64, name: &str, flags: &mut Flags) -> Bounded {
    let v = f(x.v);
    if x.e > 0.0 && (f(x.v - x.e) != v || f(x.v + x.e) != v) {
        flags.ambiguous(format!("`{name}` of {} within {:e} of a step", x.v, x.e));
    }
    exact(v)
}

fn sin_cos(x: Bounded, name: &str, f: fn(f64) -> f64) -> Result<Bounded, Stop> {
    // The appendix bounds sin and cos (2^-11 absolute) on [-pi, pi] only.
    if x.v.abs() + x.e > std::f64::consts::PI {
        return Err(Stop::Unstable(format!(
            "`{name}` of {} (with its bound) outside [-pi, pi], where Vulkan gives no bound",
            x.v
        )));
    }
    // Both are 1-Lipschitz.
    Ok(make(f(x.v), x.e.min(2.0), 2f64.powi(-11), 0.0))
}

fn exp2(x: Bounded) -> Bounded {
    // 3 + 2|x| ULP; an ULP is 2U relative.
    let v = x.v.exp2();
    make(
        v,
        carried(x, f64::exp2),
        0.0,
        (3.0 + 2.0 * x.v.abs()) * 2.0 * U,
    )
}

fn log2(x: Bounded, name: &str) -> Result<Bounded, Stop> {
    if x.v - x.e <= 0.0 {
        return Err(Stop::Unstable(format!(
            "`{name}` of {} (bound {:e}): not positive",
            x.v, x.e
        )));
    }
    let v = x.v.log2();
    // 2^-21 absolute inside [0.5, 2], 3 ULP outside.
    let (abs, rel) = if (0.5..=2.0).contains(&x.v) {
        (2f64.powi(-21), 0.0)
    } else {
        (0.0, 6.0 * U)
    };
    Ok(make(v, carried(x, f64::log2), abs, rel))
}

fn atan(x: Bounded) -> Bounded {
    // 4096 ULP; atan is 1-Lipschitz.
    make(x.v.atan(), x.e, 0.0, 4096.0 * 2.0 * U)
}

fn atan2(y: Bounded, x: Bounded, flags: &mut Flags) -> Result<Bounded, Stop> {
    if x.v.abs() <= x.e && y.v.abs() <= y.e {
        return Err(Stop::Unstable("`atan2` at the origin".into()));
    }
    if x.v.abs() <= x.e {
        flags.ambiguous(format!("`atan2` with x = {} within its bound of 0", x.v));
    }
    // The angle moves by at most |d(y, x)| / |(y, x)| (at the nearest point
    // of the bound's box); then 4096 ULP.
    let r = (y.v.hypot(x.v) - y.e.hypot(x.e)).max(0.0);
    let carried = if r > 0.0 {
        (y.e.hypot(x.e) / r).min(2.0 * std::f64::consts::PI)
    } else {
        2.0 * std::f64::consts::PI
    };
    Ok(make(y.v.atan2(x.v), carried, 0.0, 4096.0 * 2.0 * U))
}

// An operand whose bound reaches past a function's domain may be taken
// past it by an f32 device, which then gives NaN or infinity: the case is
// unstable, not judged against the value inside.

fn inversesqrt(x: Bounded) -> Result<Bounded, Stop> {
    if x.v - x.e <= 0.0 {
        return Err(Stop::Unstable(format!(
            "`inversesqrt` of {} (bound {:e}): not surely positive",
            x.v, x.e
        )));
    }
    Ok(x.inversesqrt())
}

fn sqrt(x: Bounded) -> Result<Bounded, Stop> {
    if x.v - x.e < 0.0 {
        return Err(Stop::Unstable(format!(
            "`sqrt` of {} (bound {:e}): not surely non-negative",
            x.v, x.e
        )));
    }
    Ok(x.sqrt())
}

/// The square root of a sum of squares, which no device makes negative:
/// its bound below 0 is no open rule.
fn sqrt_of_squares(x: Bounded) -> Bounded {
    Bounded::new(x.v.max(0.0), x.e).sqrt()
}

fn pow(x: Bounded, y: Bounded, p: &Profile) -> Result<Bounded, Stop> {
    // An exact 0 stays 0 on the device; an inexact one may go negative.
    let may_be_negative = x.v < 0.0 || (x.e > 0.0 && x.v - x.e < 0.0);
    if may_be_negative || (x.v - x.e <= 0.0 && y.v - y.e <= 0.0) {
        return Err(Stop::Unstable(format!(
            "`pow({}, {})` (bounds {:e}, {:e}): undefined for a negative base or 0 to a \
             power <= 0",
            x.v, y.v, x.e, y.e
        )));
    }
    Ok(x.pow(y, p))
}

fn acos(x: Bounded, p: &Profile, name: &str) -> Result<Bounded, Stop> {
    if x.v.abs() + x.e > 1.0 {
        return Err(Stop::Unstable(format!(
            "`{name}` of {} (bound {:e}): not surely inside [-1, 1]",
            x.v, x.e
        )));
    }
    Ok(x.acos(p))
}

fn floats(v: &Value) -> Result<Vec<Bounded>, Stop> {
    v.components()?.into_iter().map(Sc::float).collect()
}

fn of_floats(c: Vec<Bounded>, like: &Value) -> Value {
    Value::of(
        c.into_iter().map(Sc::F).collect(),
        matches!(like, Value::Vector(_)),
    )
}

/// A scalar operand broadcast to `n` components (GLSL's `min(vec3, float)`
/// reaches the IR as a splat, but be lenient).
fn widen(c: Vec<Bounded>, n: usize) -> Vec<Bounded> {
    if c.len() == 1 && n > 1 {
        vec![c[0]; n]
    } else {
        c
    }
}

pub(super) fn dot(a: &[Bounded], b: &[Bounded]) -> Result<Bounded, Stop> {
    if a.len() != b.len() {
        return Err(Stop::Unsupported("a dot product of unequal lengths".into()));
    }
    let mut s = a[0] * b[0];
    for i in 1..a.len() {
        s = s + a[i] * b[i];
    }
    Ok(s)
}

fn length(a: &[Bounded]) -> Result<Bounded, Stop> {
    Ok(sqrt_of_squares(dot(a, a)?))
}

fn normalize(a: &[Bounded]) -> Result<Vec<Bounded>, Stop> {
    let d = dot(a, a)?;
    if d.v == 0.0 && d.e == 0.0 {
        return Err(Stop::Unstable("`normalize` of a zero vector".into()));
    }
    if d.v - d.e <= 0.0 {
        return Err(Stop::Unstable(format!(
            "`normalize` of a vector whose squared length {} (bound {:e}) may be zero",
            d.v, d.e
        )));
    }
    let k = inversesqrt(d)?;
    Ok(a.iter().map(|x| *x * k).collect())
}

/// A math function's GLSL-like name (`pow`), as messages write it.
#[derive(Clone, Copy)]
struct Name(M);

impl std::fmt::Display for Name {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", format!("{:?}", self.0).to_lowercase())
    }
}

/// One math function applied to evaluated arguments.
pub(super) fn apply(fun: M, args: &[Value], p: &Profile, flags: &mut Flags) -> Result<Value, Stop> {
    // Named only in a message: written out only when one is.
    let name = Name(fun);
    if let Some(v) = integer(fun, args)? {
        return Ok(v);
    }
    let a = floats(&args[0])?;
    let n = a.len();
    let arg = |i: usize| -> Result<Vec<Bounded>, Stop> {
        args.get(i)
            .ok_or_else(|| Stop::Unsupported(format!("`{name}` without argument {i}")))
            .and_then(floats)
            .map(|c| widen(c, n))
    };
    let each = |f: &mut dyn FnMut(Bounded) -> Result<Bounded, Stop>| -> Result<Value, Stop> {
        Ok(of_floats(
            a.iter().map(|x| f(*x)).collect::<Result<_, _>>()?,
            &args[0],
        ))
    };
    let each2 = |b: Vec<Bounded>,
                 f: &dyn Fn(Bounded, Bounded) -> Result<Bounded, Stop>|
     -> Result<Value, Stop> {
        Ok(of_floats(
            a.iter()
                .zip(&b)
                .map(|(x, y)| f(*x, *y))
                .collect::<Result<_, _>>()?,
            &args[0],
        ))
    };
    let scalar = |b: Bounded| Ok(Value::Scalar(Sc::F(b)));
    match fun {
        M::Abs => each(&mut |x| Ok(Bounded::new(x.v.abs(), x.e))),
        M::Min => each2(arg(1)?, &|x, y| Ok(min(x, y))),
        M::Max => each2(arg(1)?, &|x, y| Ok(max(x, y))),
        M::Clamp => {
            let (lo, hi) = (arg(1)?, arg(2)?);
            Ok(of_floats(
                (0..n).map(|i| clamp(a[i], lo[i], hi[i])).collect(),
                &args[0],
            ))
        }
        M::Saturate => each(&mut |x| Ok(clamp(x, exact(0.0), exact(1.0)))),
        M::Sin => each(&mut |x| sin_cos(x, "sin", f64::sin)),
        M::Cos => each(&mut |x| sin_cos(x, "cos", f64::cos)),
        M::Tan => each(&mut |x| {
            let (s, c) = (sin_cos(x, "tan", f64::sin)?, sin_cos(x, "tan", f64::cos)?);
            if c.v.abs() <= c.e {
                return Err(Stop::Unstable(format!("`tan` of {} near a pole", x.v)));
            }
            Ok(s / c)
        }),
        M::Acos => each(&mut |x| acos(x, p, "acos")),
        M::Asin => each(&mut |x| {
            let c = acos(x, p, "asin")?;
            Ok(Bounded::new(std::f64::consts::FRAC_PI_2 - c.v, c.e))
        }),
        M::Atan => each(&mut |x| Ok(atan(x))),
        M::Atan2 => {
            let b = arg(1)?;
            let mut out = Vec::new();
            for (y, x) in a.iter().zip(&b) {
                out.push(atan2(*y, *x, flags)?);
            }
            Ok(of_floats(out, &args[0]))
        }
        M::Radians => each(&mut |x| Ok(x * Bounded::constant(std::f64::consts::PI / 180.0))),
        M::Degrees => each(&mut |x| Ok(x * Bounded::constant(180.0 / std::f64::consts::PI))),
        M::Ceil => each(&mut |x| Ok(stepwise(x, f64::ceil, "ceil", flags))),
        M::Floor => each(&mut |x| Ok(stepwise(x, f64::floor, "floor", flags))),
        M::Trunc => each(&mut |x| Ok(stepwise(x, f64::trunc, "trunc", flags))),
        M::Round => each(&mut |x| {
            // WGSL and SPIR-V round half to even.
            Ok(stepwise(
                x,
                |v| {
                    let r = v.round();
                    if (v - v.trunc()).abs() == 0.5 {
                        2.0 * (v / 2.0).round()
                    } else {
                        r
                    }
                },
                "round",
                flags,
            ))
        }),
        M::Fract => each(&mut |x| {
            let f = stepwise(x, f64::floor, "fract", flags);
            // Correctly rounded: x - floor(x), with x's own error.
            Ok(make(x.v - f.v, x.e, 0.0, U))
        }),
        M::Sign => each(&mut |x| {
            Ok(stepwise(
                x,
                |v| {
                    if v > 0.0 {
                        1.0
                    } else if v < 0.0 {
                        -1.0
                    } else {
                        0.0
                    }
                },
                "sign",
                flags,
            ))
        }),
        M::Exp => each(&mut |x| Ok(exp2(x * Bounded::constant(std::f64::consts::LOG2_E)))),
        M::Exp2 => each(&mut |x| Ok(exp2(x))),
        M::Log => each(&mut |x| Ok(log2(x, "log")? * Bounded::constant(std::f64::consts::LN_2))),
        M::Log2 => each(&mut |x| log2(x, "log2")),
        M::Pow => each2(arg(1)?, &|x, y| pow(x, y, p)),
        M::Sqrt => each(&mut sqrt),
        M::InverseSqrt => each(&mut inversesqrt),
        M::Fma => {
            let (b, c) = (arg(1)?, arg(2)?);
            Ok(of_floats(
                (0..n).map(|i| a[i] * b[i] + c[i]).collect(),
                &args[0],
            ))
        }
        M::Mix => {
            let (b, t) = (arg(1)?, arg(2)?);
            Ok(of_floats(
                (0..n)
                    .map(|i| a[i] * (exact(1.0) - t[i]) + b[i] * t[i])
                    .collect(),
                &args[0],
            ))
        }
        M::Step => {
            // step(edge, x): a comparison, exact.
            let x = arg(1)?;
            let edge = widen(a.clone(), x.len());
            let v = edge
                .iter()
                .zip(&x)
                .map(|(e, x)| {
                    if (x.v - e.v).abs() <= x.e + e.e && x.e + e.e > 0.0 {
                        flags.ambiguous(format!("`step({}, {})` within its bound", e.v, x.v));
                    }
                    exact(if x.v < e.v { 0.0 } else { 1.0 })
                })
                .collect();
            Ok(of_floats(v, &args[1]))
        }
        M::SmoothStep => {
            let (e1, x) = (arg(1)?, arg(2)?);
            let e0 = widen(a.clone(), x.len());
            let e1 = widen(e1, x.len());
            let v = (0..x.len())
                .map(|i| {
                    let t = clamp((x[i] - e0[i]) / (e1[i] - e0[i]), exact(0.0), exact(1.0));
                    t * t * (exact(3.0) - exact(2.0) * t)
                })
                .collect();
            Ok(of_floats(v, &args[2]))
        }
        M::Dot => scalar(dot(&a, &floats(&args[1])?)?),
        M::Length => scalar(length(&a)?),
        M::Distance => {
            let b = floats(&args[1])?;
            let d: Vec<Bounded> = a.iter().zip(&b).map(|(x, y)| *x - *y).collect();
            scalar(length(&d)?)
        }
        M::Normalize => Ok(of_floats(normalize(&a)?, &args[0])),
        M::Cross => {
            let b = floats(&args[1])?;
            if n != 3 || b.len() != 3 {
                return Err(Stop::Unsupported("`cross` of other than vec3".into()));
            }
            Ok(of_floats(
                vec![
                    a[1] * b[2] - a[2] * b[1],
                    a[2] * b[0] - a[0] * b[2],
                    a[0] * b[1] - a[1] * b[0],
                ],
                &args[0],
            ))
        }
        M::Reflect => {
            // reflect(I, N) = I - 2 dot(N, I) N.
            let nn = floats(&args[1])?;
            let k = exact(2.0) * dot(&nn, &a)?;
            Ok(of_floats(
                a.iter().zip(&nn).map(|(i, m)| *i - k * *m).collect(),
                &args[0],
            ))
        }
        M::FaceForward => {
            // faceforward(N, I, Nref) = dot(Nref, I) < 0 ? N : -N.
            let (i, r) = (floats(&args[1])?, floats(&args[2])?);
            let d = dot(&r, &i)?;
            if d.v.abs() <= d.e && d.e > 0.0 {
                flags.ambiguous("`faceforward` with dot(Nref, I) within its bound of 0".into());
            }
            let s = if d.v < 0.0 { 1.0 } else { -1.0 };
            Ok(of_floats(
                a.iter().map(|x| *x * exact(s)).collect(),
                &args[0],
            ))
        }
        M::Refract => {
            // k = 1 - eta^2 (1 - dot(N, I)^2); k < 0: 0, else
            // eta I - (eta dot(N, I) + sqrt(k)) N.
            let nn = floats(&args[1])?;
            let eta = floats(&args[2])?[0];
            let d = dot(&nn, &a)?;
            let k = exact(1.0) - eta * eta * (exact(1.0) - d * d);
            if k.v.abs() <= k.e && k.e > 0.0 {
                flags.ambiguous("`refract` at total internal reflection's edge".into());
            }
            if k.v < 0.0 {
                return Ok(of_floats(vec![exact(0.0); n], &args[0]));
            }
            let s = eta * d + sqrt(k)?;
            Ok(of_floats(
                a.iter().zip(&nn).map(|(i, m)| eta * *i - s * *m).collect(),
                &args[0],
            ))
        }
        other => Err(Stop::Unsupported(format!("the math function `{other:?}`"))),
    }
}

/// The functions of integer operands (`abs`, `min`, `max`, `clamp`, `sign`
/// on `int`/`uint`): exact.
fn integer(fun: M, args: &[Value]) -> Result<Option<Value>, Stop> {
    let comps = args[0].components()?;
    if comps.iter().all(|c| matches!(c, Sc::F(_))) {
        return Ok(None);
    }
    let ints = |v: &Value| -> Result<Vec<i64>, Stop> {
        v.components()?.into_iter().map(Sc::integer).collect()
    };
    let a = ints(&args[0])?;
    let signed = matches!(comps[0], Sc::I(_));
    let arg = |i: usize| -> Result<Vec<i64>, Stop> {
        let c = ints(
            args.get(i)
                .ok_or_else(|| Stop::Unsupported(format!("`{fun:?}` without argument {i}")))?,
        )?;
        Ok(if c.len() == 1 { vec![c[0]; a.len()] } else { c })
    };
    let r: Vec<i64> = match fun {
        M::Abs => a.iter().map(|x| x.abs()).collect(),
        M::Min => a.iter().zip(arg(1)?).map(|(x, y)| (*x).min(y)).collect(),
        M::Max => a.iter().zip(arg(1)?).map(|(x, y)| (*x).max(y)).collect(),
        M::Clamp => {
            let (lo, hi) = (arg(1)?, arg(2)?);
            (0..a.len()).map(|i| a[i].max(lo[i]).min(hi[i])).collect()
        }
        M::Sign => a.iter().map(|x| x.signum()).collect(),
        other => {
            return Err(Stop::Unsupported(format!(
                "the integer math function `{other:?}`"
            )))
        }
    };
    let c = r
        .into_iter()
        .map(|x| {
            if signed {
                Sc::I(x as i32)
            } else {
                Sc::U(x as u32)
            }
        })
        .collect();
    Ok(Some(Value::of(c, matches!(args[0], Value::Vector(_)))))
}
