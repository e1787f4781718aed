//! [`Lanes`] in AVX-512 registers: the lane path's numbers where the CPU
//! has AVX-512F (chosen at run time). [`super::lanes::Lanes`] writes each
//! operation lane by lane and leaves the vectorizing to the compiler, which
//! keeps branchy formulas (`max`, the rare-case tests) scalar; here every
//! step of every formula is one instruction over the 8 lanes.
//!
//! The same IEEE operations as [`Bounded`]'s, in the same order, with no
//! fused multiply-add: a lane's value and bound are the scalar evaluation's
//! bit for bit (tested against it in `lanes.rs` and on whole frames).
//!
//! # Safety
//! The intrinsics need AVX-512F, and the operations here are safe
//! functions without `#[target_feature]`: so the module is private to the
//! crate, where the lane path runs them only where
//! `is_x86_feature_detected!` says the CPU has it (the reference keeps a
//! frame in these lanes only then). No caller outside the crate can reach
//! them. Values are built and read outside the kernel as plain arrays.

use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use super::lanes::{Wide, LANES};
use super::num::{
    lavapipe_pow, pow_core, Arith, Bounded, Cond, Mask, Pow, Profile, Real, Record, Track,
    DENORMAL_ULP, U,
};
use super::shade::Terms;

/// Eight f64 lanes, held as an array (so that they are built and read
/// without AVX-512); loads and stores vanish inside the kernel.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct F64s(pub [f64; LANES]);

/// Eight truth values: an AVX-512 mask register.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bools(pub u8);

#[inline(always)]
fn ld(x: F64s) -> __m512d {
    // SAFETY: see the module's safety note; the array has 8 f64s.
    unsafe { _mm512_loadu_pd(x.0.as_ptr()) }
}

#[inline(always)]
fn st(v: __m512d) -> F64s {
    let mut r = F64s([0.0; LANES]);
    // SAFETY: as `ld`.
    unsafe { _mm512_storeu_pd(r.0.as_mut_ptr(), v) };
    r
}

/// One intrinsic over two operands.
macro_rules! binary {
    ($op:ident, $f:ident, $intr:ident) => {
        impl $op for F64s {
            type Output = F64s;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                // SAFETY: see the module's safety note.
                st(unsafe { $intr(ld(self), ld(o)) })
            }
        }
    };
}

binary!(Add, add, _mm512_add_pd);
binary!(Sub, sub, _mm512_sub_pd);
binary!(Mul, mul, _mm512_mul_pd);
binary!(Div, div, _mm512_div_pd);

impl Neg for F64s {
    type Output = F64s;
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: see the module's safety note.
        st(unsafe {
            _mm512_castsi512_pd(_mm512_xor_si512(
                _mm512_castpd_si512(ld(self)),
                _mm512_set1_epi64(i64::MIN),
            ))
        })
    }
}

/// A comparison `a OP b` per lane (`_CMP_*_OQ`: false where either is NaN,
/// as Rust's `<`, `>`, `<=`, `==`).
macro_rules! compare {
    ($a:expr, $b:expr, $pred:ident) => {
        // SAFETY: see the module's safety note.
        Bools(unsafe { _mm512_cmp_pd_mask::<$pred>(ld($a), ld($b)) })
    };
}

impl BitAnd for Bools {
    type Output = Bools;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        Bools(self.0 & o.0)
    }
}

impl BitOr for Bools {
    type Output = Bools;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        Bools(self.0 | o.0)
    }
}

impl Not for Bools {
    type Output = Bools;
    #[inline(always)]
    fn not(self) -> Self {
        Bools(!self.0)
    }
}

impl Mask for Bools {
    #[inline(always)]
    fn splat(b: bool) -> Self {
        Bools(if b { u8::MAX } else { 0 })
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.0 != 0
    }
}

impl Bools {
    #[inline(always)]
    fn lane(self, i: usize) -> bool {
        self.0 >> i & 1 != 0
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
        // SAFETY: see the module's safety note.
        st(unsafe { _mm512_abs_pd(ld(self)) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module's safety note.
        st(unsafe { _mm512_sqrt_pd(ld(self)) })
    }
    /// [`super::num::maxnum`] (IEEE maxNum: the other operand where one
    /// is NaN; `self` where they compare equal, signed zeros included), so
    /// that lanes and scalars agree bit for bit.
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let take_o = compare!(o, self, _CMP_GT_OQ) | compare!(self, self, _CMP_UNORD_Q);
        F64s::select(take_o, o, self)
    }
    #[inline(always)]
    fn below(self, o: Self) -> Bools {
        compare!(self, o, _CMP_LT_OQ)
    }
    #[inline(always)]
    fn above(self, o: Self) -> Bools {
        compare!(self, o, _CMP_GT_OQ)
    }
    #[inline(always)]
    fn at_most(self, o: Self) -> Bools {
        compare!(self, o, _CMP_LE_OQ)
    }
    #[inline(always)]
    fn finite(self) -> Bools {
        compare!(self.abs(), F64s::splat(f64::INFINITY), _CMP_LT_OQ)
    }
    #[inline(always)]
    fn select(m: Bools, a: Self, b: Self) -> Self {
        // SAFETY: see the module's safety note.
        st(unsafe { _mm512_mask_blend_pd(m.0, ld(b), ld(a)) })
    }
}

impl Pow for F64s {
    #[inline(always)]
    fn round_even(self) -> Self {
        // SAFETY: see the module's safety note.
        st(unsafe {
            _mm512_roundscale_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(ld(self))
        })
    }
    #[inline(always)]
    fn split(self) -> (Self, Self) {
        // SAFETY: see the module's safety note.
        unsafe {
            let m = _mm512_getmant_pd::<_MM_MANT_NORM_1_2, _MM_MANT_SIGN_SRC>(ld(self));
            (st(m), st(_mm512_getexp_pd(ld(self))))
        }
    }
    #[inline(always)]
    fn scale2(self, k: Self) -> Self {
        // SAFETY: see the module's safety note.
        st(unsafe { _mm512_scalef_pd(ld(self), ld(k)) })
    }
}

impl F64s {
    #[inline(always)]
    fn eq(self, o: Self) -> Bools {
        compare!(self, o, _CMP_EQ_OQ)
    }
    #[inline(always)]
    fn nan(self) -> Bools {
        compare!(self, self, _CMP_UNORD_Q)
    }
}

fn s(x: f64) -> F64s {
    F64s::splat(x)
}

super::lanes::bounded_lanes!();

/// `Bounded::within` for 8 lanes, without a branch: the common case's
/// bound (a normal f32 result or 0, a bound that is a number), blended
/// with `Bounded::unusual`'s where a lane leaves it. (Neither a call nor
/// a test: a call left every vector register for the caller to save, so
/// each of the kernel's ~150 operations spilled what was live around it,
/// and a test split the kernel into blocks too short to schedule.)
#[inline(always)]
fn within(v: F64s, e: F64s, k: f64) -> F64s {
    let a = v.abs();
    let r = e + a * s(k);
    // No bound beyond f32's range or for a NaN bound; the whole value in
    // the bound below its smallest normal (a NaN value keeps `r`, as in
    // `Bounded::unusual`).
    let over = a.above(s(f64::from(f32::MAX))) | e.nan();
    let tiny = a.below(s(f64::from(f32::MIN_POSITIVE))) & a.above(s(0.0));
    let r = pick(tiny, e + a + s(DENORMAL_ULP), r);
    pick(over, s(f64::INFINITY), r)
}

/// `if m { a } else { b }` per lane.
#[inline(always)]
fn pick(m: Bools, a: F64s, b: F64s) -> F64s {
    F64s::select(m, a, b)
}

impl Mul for Lanes {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let v = self.v * o.v;
        let e = self.v.abs() * o.e + o.v.abs() * self.e + self.e * o.e;
        Lanes {
            v,
            e: within(v, e, U),
        }
    }
}

impl Div for Lanes {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let v = self.v / o.v;
        let den = (o.v.abs() - o.e).max(s(0.0));
        let e = (self.e + v.abs() * o.e) / den;
        Lanes {
            v,
            // Division's own error: 2.5 ULP (5 half-ULPs), as `Bounded`'s.
            e: within(v, e, 5.0 * U),
        }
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
        for (i, t) in self.iter_mut().enumerate() {
            *field(t) = m.lane(i);
        }
    }
}

impl Lanes {
    /// Lane by lane through `Bounded` (the library calls: `pow`, `acos`).
    fn each(&self, f: impl Fn(Bounded, usize) -> Bounded) -> Self {
        let mut r = *self;
        for i in 0..LANES {
            r.set_lane(i, f(self.lane(i), i));
        }
        r
    }
}

impl Arith for Lanes {
    type F = F64s;
    type Mask = Bools;
    type Ctx = LaneCtx;
    type Terms = [Terms; LANES];

    fn constant(x: f64) -> Self {
        Wide::splat(Bounded::constant(x))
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
        let (x, e) = (self.v, self.e);
        let v = x.max(s(0.0)).sqrt();
        let lo = (x - e).max(s(0.0)).sqrt();
        let d = pick(e.eq(s(0.0)), s(0.0), v - lo);
        Lanes {
            v,
            e: d + s(9.0 * U) * v,
        }
    }
    #[inline(always)]
    fn inversesqrt(self) -> Self {
        let (x, e) = (self.v, self.e);
        let v = s(1.0) / x.sqrt();
        let d = pick(
            (x - e).at_most(s(0.0)),
            s(f64::INFINITY),
            s(0.5) * v * v * v * e,
        );
        let d = pick(e.eq(s(0.0)), s(0.0), d);
        Lanes {
            v,
            e: d + s(4.0 * U) * v.abs(),
        }
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let (av, ae, bv, be) = (self.v, self.e, o.v, o.e);
        let v = av.max(bv);
        let lo = (av - ae).max(bv - be);
        let hi = (av + ae).max(bv + be);
        // Either may win, unless one surely does; a NaN bound: none.
        let either = pick(ae.nan() | be.nan(), s(f64::INFINITY), (v - lo).max(hi - v));
        let e = pick((bv - be).above(av + ae), be, either);
        Lanes {
            v,
            e: pick((av - ae).above(bv + be), ae, e),
        }
    }
    #[inline(always)]
    fn pow(self, y: Self, p: &Profile) -> Self {
        // `Bounded::pow` in vectors. An inexact exponent
        // (never in the corpus: it is a uniform) takes `Bounded::pow` whole.
        let (x, e, n) = (self.v, self.e, y.v);
        if (y.e.above(s(0.0)) & x.above(s(0.0))).any() {
            return self.each(|x, i| x.pow(y.lane(i), p));
        }
        // `lavapipe_pow`: the same steps over 8 lanes, the library where
        // they do not apply.
        let (mut v, ok) = pow_core(x, n);
        for i in (0..LANES).filter(|&i| !ok.lane(i)) {
            v.0[i] = lavapipe_pow(x.0[i], n.0[i]);
        }
        let mut dx = pick(e.eq(s(0.0)), s(0.0), (n * e / (x - e) * v).abs());
        // The bound reaches 0: x^n anywhere in [0, x + e].
        let reach = !e.eq(s(0.0)) & (x - e).at_most(s(0.0));
        for i in (0..LANES).filter(|&i| reach.lane(i)) {
            dx.0[i] = lavapipe_pow(x.0[i] + e.0[i], n.0[i]);
        }
        let rel = s(p.pow_rel_base) + s(p.pow_rel_per_exponent) * n.abs();
        Lanes {
            v,
            e: dx + s(0.0) + rel * v.abs(),
        }
    }
    fn acos(self, p: &Profile) -> Self {
        self.each(|x, _| x.acos(p))
    }
    #[inline(always)]
    fn select(m: Bools, a: Self, b: Self) -> Self {
        Lanes {
            v: F64s::select(m, a.v, b.v),
            e: F64s::select(m, a.e, b.e),
        }
    }
    fn anywhere_in(self, lo: f64, hi: f64) -> Self {
        self.each(|x, _| x.anywhere_in(lo, hi))
    }
    fn inside(self, lo: f64, hi: f64) -> Self {
        self.each(|x, _| x.inside(lo, hi))
    }
}

impl Wide for Lanes {
    fn splat(b: Bounded) -> Self {
        Lanes {
            v: s(b.v),
            e: s(b.e),
        }
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, b: Bounded) {
        (self.v.0[i], self.e.0[i]) = (b.v, b.e);
    }
    #[inline(always)]
    fn lane(&self, i: usize) -> Bounded {
        Bounded::new(self.v.0[i], self.e.0[i])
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
        Bools(m)
    }
    #[inline(always)]
    fn slow(ctx: &LaneCtx, i: usize) -> bool {
        ctx.slow.lane(i)
    }
}
