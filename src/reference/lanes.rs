//! [`Lanes`]: [`LANES`] pixels' bounded numbers at once, so that the one
//! generic description of the equations ([`Arith`]) runs over several
//! pixels in straight-line code the compiler vectorizes (lavapipe shades 8
//! pixels per instruction; a scalar reference cannot keep up).
//!
//! Every operation is [`Bounded`]'s, lane by lane, with the same formulas
//! in the same order (its rare cases too: results outside f32's normal
//! range, unbounded errors), as blends rather than branches, so a lane's
//! value and bound are bit for bit the scalar evaluation's. Where the
//! equations meet a hard case, an open rule or an unsure branch,
//! [`LaneCtx`] marks the lane slow: the caller evaluates that pixel with
//! the scalar path, which records what it met and every alternative.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use super::num::{maxnum, Arith, Bounded, Cond, Mask, Profile, Real, Record, Track, U};
use super::shade::Terms;

/// Pixels per lane group: 8 f64 is one AVX-512 register, two AVX ones.
pub const LANES: usize = 8;

/// What both lane types ([`Lanes`] here, `avx512::Lanes`) define
/// alike over their own `F64s`, `Bools` and `within`: the type, the
/// operations whose bound is the sum of the operands', negation, and the
/// context that marks lanes for the scalar path.
macro_rules! bounded_lanes {
    () => {
        /// `LANES` bounded numbers.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Lanes {
            pub v: F64s,
            pub e: F64s,
        }

        impl Add for Lanes {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: Self) -> Self {
                let v = self.v + o.v;
                Lanes {
                    v,
                    e: within(v, self.e + o.e, U),
                }
            }
        }

        impl Sub for Lanes {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: Self) -> Self {
                let v = self.v - o.v;
                Lanes {
                    v,
                    e: within(v, self.e + o.e, U),
                }
            }
        }

        impl Neg for Lanes {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                Lanes {
                    v: -self.v,
                    e: self.e,
                }
            }
        }

        /// What a lane group's evaluation met: the lanes the scalar path
        /// must evaluate.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct LaneCtx {
            pub slow: Bools,
        }

        impl Default for LaneCtx {
            fn default() -> Self {
                LaneCtx {
                    slow: Mask::splat(false),
                }
            }
        }

        impl Track<Bools> for LaneCtx {
            #[inline(always)]
            fn hard(&mut self, m: Bools, _: u16) {
                self.slow = self.slow | m;
            }
            #[inline(always)]
            fn open(&mut self, m: Bools, _: u8) {
                self.slow = self.slow | m;
            }
            #[inline(always)]
            fn branch_where(&mut self, _: u8, c: Cond<Bools>, on: Bools) -> Bools {
                self.slow = self.slow | (on & c.unsure);
                c.holds & on
            }
        }
    };
}
pub(super) use bounded_lanes;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct F64s(pub [f64; LANES]);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bools(pub [bool; LANES]);

#[inline(always)]
fn each(f: impl Fn(usize) -> f64) -> F64s {
    let mut r = [0.0; LANES];
    for (i, r) in r.iter_mut().enumerate() {
        *r = f(i);
    }
    F64s(r)
}

#[inline(always)]
fn each_bool(f: impl Fn(usize) -> bool) -> Bools {
    let mut r = [false; LANES];
    for (i, r) in r.iter_mut().enumerate() {
        *r = f(i);
    }
    Bools(r)
}

macro_rules! lanewise {
    ($t:ident, $op:ident, $f:ident, $sym:tt) => {
        impl $op for $t {
            type Output = $t;
            #[inline(always)]
            // (`Bools` has no assigning operators to write `op=` with.)
            #[allow(clippy::assign_op_pattern)]
            fn $f(self, o: Self) -> Self {
                let mut r = self.0;
                for (r, o) in r.iter_mut().zip(o.0) {
                    *r = *r $sym o;
                }
                $t(r)
            }
        }
    };
}

lanewise!(F64s, Add, add, +);
lanewise!(F64s, Sub, sub, -);
lanewise!(F64s, Mul, mul, *);
lanewise!(F64s, Div, div, /);
lanewise!(Bools, BitAnd, bitand, &);
lanewise!(Bools, BitOr, bitor, |);

impl Neg for F64s {
    type Output = F64s;
    #[inline(always)]
    fn neg(self) -> Self {
        each(|i| -self.0[i])
    }
}

impl Not for Bools {
    type Output = Bools;
    #[inline(always)]
    fn not(self) -> Self {
        each_bool(|i| !self.0[i])
    }
}

impl Mask for Bools {
    #[inline(always)]
    fn splat(b: bool) -> Self {
        Bools([b; LANES])
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.0.iter().any(|b| *b)
    }
}

impl Real for F64s {
    type Mask = Bools;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64s([x; LANES])
    }
    #[inline(always)]
    fn abs(self) -> Self {
        each(|i| self.0[i].abs())
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        each(|i| self.0[i].sqrt())
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        each(|i| maxnum(self.0[i], o.0[i]))
    }
    #[inline(always)]
    fn below(self, o: Self) -> Bools {
        each_bool(|i| self.0[i] < o.0[i])
    }
    #[inline(always)]
    fn above(self, o: Self) -> Bools {
        each_bool(|i| self.0[i] > o.0[i])
    }
    #[inline(always)]
    fn at_most(self, o: Self) -> Bools {
        each_bool(|i| self.0[i] <= o.0[i])
    }
    #[inline(always)]
    fn finite(self) -> Bools {
        each_bool(|i| self.0[i].is_finite())
    }
    #[inline(always)]
    fn select(m: Bools, a: Self, b: Self) -> Self {
        each(|i| if m.0[i] { a.0[i] } else { b.0[i] })
    }
}

bounded_lanes!();

impl Lanes {
    pub fn splat(x: Bounded) -> Self {
        Lanes {
            v: F64s::splat(x.v),
            e: F64s::splat(x.e),
        }
    }

    pub fn gather(xs: impl Fn(usize) -> Bounded) -> Self {
        let mut l = Lanes::splat(Bounded::default());
        for i in 0..LANES {
            let x = xs(i);
            (l.v.0[i], l.e.0[i]) = (x.v, x.e);
        }
        l
    }

    pub fn lane(&self, i: usize) -> Bounded {
        Bounded::new(self.v.0[i], self.e.0[i])
    }

    /// Both halves lane by lane from one function of the lane's operands
    /// (a loop of straight-line code: the compiler vectorizes it).
    #[inline(always)]
    fn each(f: impl Fn(usize) -> (f64, f64)) -> Self {
        let mut v = [0.0; LANES];
        let mut e = [0.0; LANES];
        for i in 0..LANES {
            (v[i], e[i]) = f(i);
        }
        Lanes {
            v: F64s(v),
            e: F64s(e),
        }
    }
}

/// `if m { a } else { b }`: both sides computed, so that the compiler
/// emits a blend, not a branch per lane.
#[inline(always)]
fn pick(m: bool, a: f64, b: f64) -> f64 {
    if m {
        a
    } else {
        b
    }
}

/// `Bounded::within` lane by lane: the common case (a normal f32 result or
/// 0, a bound that is a number) in vector code, and where any lane leaves
/// it (rare: one predictable test) `Bounded`'s own rule for those lanes.
#[inline(always)]
fn within(v: F64s, e: F64s, k: f64) -> F64s {
    let (min, max) = (f64::from(f32::MIN_POSITIVE), f64::from(f32::MAX));
    let mut r = [0.0; LANES];
    let mut rare = false;
    for (r, (v, e)) in r.iter_mut().zip(v.0.into_iter().zip(e.0)) {
        let a = v.abs();
        *r = e + a * k;
        rare |= !((a >= min) & (a <= max) | (a == 0.0)) | e.is_nan();
    }
    if rare {
        within_rare(v, e, k, &mut r);
    }
    F64s(r)
}

#[cold]
#[inline(never)]
fn within_rare(v: F64s, e: F64s, k: f64, r: &mut [f64; LANES]) {
    for (i, r) in r.iter_mut().enumerate() {
        *r = Bounded::within(v.0[i], e.0[i], k).e;
    }
}

impl Mul for Lanes {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let prop = Lanes::each(|i| {
            let (av, ae, bv, be) = (self.v.0[i], self.e.0[i], o.v.0[i], o.e.0[i]);
            (av * bv, av.abs() * be + bv.abs() * ae + ae * be)
        });
        Lanes {
            v: prop.v,
            e: within(prop.v, prop.e, U),
        }
    }
}

/// Division's own error: 2.5 ULP (5 half-ULPs), as `Bounded`'s.
const DIVISION_K: f64 = 5.0 * U;

/// The quotient and its propagated error (`Bounded`'s division: first
/// order, the denominator at its smallest).
#[inline(always)]
fn quotient(av: f64, ae: f64, bv: f64, be: f64) -> (f64, f64) {
    let v = av / bv;
    let den = maxnum(bv.abs() - be, 0.0);
    (v, (ae + v.abs() * be) / den)
}

impl Div for Lanes {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let prop = Lanes::each(|i| quotient(self.v.0[i], self.e.0[i], o.v.0[i], o.e.0[i]));
        Lanes {
            v: prop.v,
            e: within(prop.v, prop.e, DIVISION_K),
        }
    }
}

/// A lane type the lane path runs ([`Lanes`], or `avx512::Lanes`
/// on CPUs that have AVX-512): [`LANES`] bounded numbers, built and read
/// lane by lane outside the kernel.
pub trait Wide: Arith<Terms = [Terms; LANES]> {
    fn splat(b: Bounded) -> Self;
    fn set_lane(&mut self, i: usize, b: Bounded);
    fn lane(&self, i: usize) -> Bounded;
    fn reals(a: [f64; LANES]) -> Self::F;
    fn real(f: &Self::F, i: usize) -> f64;
    /// The lanes whose bits are set in `m` (lane `i`: bit `i`).
    fn mask(m: u8) -> Self::Mask;
    /// Whether lane `i` met what only the scalar path records.
    fn slow(ctx: &Self::Ctx, i: usize) -> bool;
}

impl Wide for Lanes {
    fn splat(b: Bounded) -> Self {
        Lanes::splat(b)
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, b: Bounded) {
        (self.v.0[i], self.e.0[i]) = (b.v, b.e);
    }
    #[inline(always)]
    fn lane(&self, i: usize) -> Bounded {
        Lanes::lane(self, i)
    }
    #[inline(always)]
    fn reals(a: [f64; LANES]) -> F64s {
        F64s(a)
    }
    #[inline(always)]
    fn real(f: &F64s, i: usize) -> f64 {
        f.0[i]
    }
    #[inline(always)]
    fn mask(m: u8) -> Bools {
        Bools(std::array::from_fn(|i| m >> i & 1 != 0))
    }
    #[inline(always)]
    fn slow(ctx: &LaneCtx, i: usize) -> bool {
        ctx.slow.0[i]
    }
}

impl Record<F64s, Bools> for [Terms; LANES] {
    #[inline(always)]
    fn set(&mut self, field: fn(&mut Terms) -> &mut f64, v: F64s) {
        for (t, v) in self.iter_mut().zip(v.0) {
            *field(t) = v;
        }
    }
    #[inline(always)]
    fn set_flag(&mut self, field: fn(&mut Terms) -> &mut bool, m: Bools) {
        for (t, m) in self.iter_mut().zip(m.0) {
            *field(t) = m;
        }
    }
}

impl Arith for Lanes {
    type F = F64s;
    type Mask = Bools;
    type Ctx = LaneCtx;
    type Terms = [Terms; LANES];

    fn constant(x: f64) -> Self {
        Lanes::splat(Bounded::constant(x))
    }
    #[inline(always)]
    fn approx(v: F64s, e: F64s) -> Self {
        Lanes { v, e }
    }
    #[inline(always)]
    fn value(self) -> F64s {
        self.v
    }
    #[inline(always)]
    fn bound(self) -> F64s {
        self.e
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Lanes::each(|i| {
            let (x, e) = (self.v.0[i], self.e.0[i]);
            let v = maxnum(x, 0.0).sqrt();
            let lo = maxnum(x - e, 0.0).sqrt();
            let d = pick(e == 0.0, 0.0, v - lo);
            (v, d + 9.0 * U * v)
        })
    }
    #[inline(always)]
    fn inversesqrt(self) -> Self {
        Lanes::each(|i| {
            let (x, e) = (self.v.0[i], self.e.0[i]);
            let v = 1.0 / x.sqrt();
            let d = pick(x - e <= 0.0, f64::INFINITY, 0.5 * v * v * v * e);
            let d = pick(e == 0.0, 0.0, d);
            (v, d + 4.0 * U * v.abs())
        })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Lanes::each(|i| {
            let (av, ae, bv, be) = (self.v.0[i], self.e.0[i], o.v.0[i], o.e.0[i]);
            let v = maxnum(av, bv);
            let lo = maxnum(av - ae, bv - be);
            let hi = maxnum(av + ae, bv + be);
            // Either may win, unless one surely does; a NaN bound: none.
            let nan = ae.is_nan() | be.is_nan();
            let either = pick(nan, f64::INFINITY, maxnum(v - lo, hi - v));
            let e = pick(bv - be > av + ae, be, either);
            (v, pick(av - ae > bv + be, ae, e))
        })
    }
    fn pow(self, y: Self, p: &Profile) -> Self {
        // A library call per lane (lavapipe's own `pow` is a polynomial).
        Lanes::gather(|i| self.lane(i).pow(y.lane(i), p))
    }
    fn acos(self, p: &Profile) -> Self {
        Lanes::gather(|i| self.lane(i).acos(p))
    }
    #[inline(always)]
    fn select(m: Bools, a: Self, b: Self) -> Self {
        Lanes {
            v: F64s::select(m, a.v, b.v),
            e: F64s::select(m, a.e, b.e),
        }
    }
    fn anywhere_in(self, lo: f64, hi: f64) -> Self {
        Lanes::gather(|i| self.lane(i).anywhere_in(lo, hi))
    }
    fn inside(self, lo: f64, hi: f64) -> Self {
        Lanes::gather(|i| self.lane(i).inside(lo, hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::num::Num;

    /// Values the equations meet: signed, zero, tiny, huge, with bounds
    /// from exact to large.
    fn samples() -> Vec<Bounded> {
        let vs = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.3,
            -0.7,
            1e-3,
            2.5e-20,
            1e-39,
            -1e-39,
            3e38,
            1e39,
            f64::INFINITY,
            f64::NAN,
            // The ends of f32's normal range, either side, and an f64
            // denormal.
            f64::from(f32::MIN_POSITIVE),
            f64::from(f32::MIN_POSITIVE).next_down(),
            f64::from(f32::MAX),
            f64::from(f32::MAX).next_up(),
            5e-324,
        ];
        let es = [0.0, 1e-8, 0.2, 2.0, 1e300, f64::INFINITY, f64::NAN];
        vs.iter()
            .flat_map(|&v| es.iter().map(move |&e| Bounded::new(v, e)))
            .collect()
    }

    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    /// A lane result is the scalar one bit for bit.
    fn agrees(op: &str, lane: Bounded, scalar: Bounded) {
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        assert!(
            same(lane.v, scalar.v),
            "{op}: value {lane:?} against {scalar:?}"
        );
        assert!(
            same(lane.e, scalar.e),
            "{op}: bound {lane:?} against {scalar:?}"
        );
    }

    /// Every operation of lane type `L` against `Bounded`'s, on every pair
    /// of samples, in every lane: each lane holds a different sample (the
    /// sequence strided), so a lane that reads its neighbour's operand, or
    /// a mask bit of the wrong lane, shows.
    fn every_operation_agrees<L: Wide<F: std::fmt::Debug, Mask: std::fmt::Debug>>(
        holds: impl Fn(&L::Mask, usize) -> bool,
    ) {
        let xs = samples();
        let n = xs.len();
        let p = Profile::LAVAPIPE;
        let lanes = |f: &dyn Fn(usize) -> Bounded| {
            let mut l = L::splat(f(0));
            for i in 1..LANES {
                l.set_lane(i, f(i));
            }
            l
        };
        let each = |op: &str, l: L, s: &dyn Fn(usize) -> Bounded| {
            for i in 0..LANES {
                let (lane, scalar) = (l.lane(i), s(i));
                if !same(lane.v, scalar.v) || !same(lane.e, scalar.e) {
                    agrees(&format!("{op} lane {i}"), lane, scalar);
                }
            }
        };
        for j in 0..n {
            let a = |i: usize| xs[(j + 17 * i) % n];
            let la = lanes(&a);
            for k in 0..n {
                let b = |i: usize| xs[(k + 29 * i) % n];
                let lb = lanes(&b);
                each("add", la + lb, &|i| a(i) + b(i));
                each("sub", la - lb, &|i| a(i) - b(i));
                each("mul", la * lb, &|i| a(i) * b(i));
                each("div", la / lb, &|i| a(i) / b(i));
                each("max", la.max(lb), &|i| a(i).max(b(i)));
                let c = la.gt(lb);
                for i in 0..LANES {
                    let s = a(i).gt(b(i));
                    assert_eq!(
                        (holds(&c.holds, i), holds(&c.unsure, i)),
                        (s.holds, s.unsure),
                        "gt lane {i}: {:?} {:?}",
                        a(i),
                        b(i)
                    );
                }
            }
            each("sqrt", la.sqrt(), &|i| a(i).sqrt());
            each("inversesqrt", la.inversesqrt(), &|i| a(i).inversesqrt());
            each("neg", -la, &|i| -a(i));
            let y = |i: usize| Bounded::input([32.0, 0.5, 1.0, 2.0, 8.0, 64.0, 0.0, 3.0][i % 8]);
            each("pow", la.pow(lanes(&y), &p), &|i| a(i).pow(y(i), &p));
            each("anywhere", la.anywhere_in(0.0, 1.0), &|i| {
                a(i).anywhere_in(0.0, 1.0)
            });
            each("acos", la.acos(&p), &|i| a(i).acos(&p));
        }
    }

    #[test]
    fn every_operation_is_the_scalar_one_lane_by_lane() {
        every_operation_agrees::<Lanes>(|m, i| m.0[i]);
    }

    /// The AVX-512 lanes where this CPU has them (the kernel runs them
    /// only there); the test says when it could not run them.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn every_avx512_operation_is_the_scalar_one_lane_by_lane() {
        if !std::arch::is_x86_feature_detected!("avx512f") {
            eprintln!("this CPU has no AVX-512F: its lanes are never run here");
            return;
        }
        every_operation_agrees::<super::super::avx512::Lanes>(|m, i| m.0 >> i & 1 != 0);
    }
}
