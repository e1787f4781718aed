//! The number types the lighting equations are written over, once: plain
//! `f64` (fast), plain `f32` (what a correctly rounding f32 device computes,
//! used to test the bound), and [`Bounded`], an f64 value with a first-order
//! bound of the error an f32 device may make computing it (running error
//! analysis, as dEQP's precision tests do with intervals).
//!
//! The per-operation bounds are those of the Vulkan SPIR-V precision appendix
//! and WGSL (they agree): `+ - *` correctly rounded (half an ULP, `U` below),
//! division 2.5 ULP, `inversesqrt` 2 ULP; `pow` and `acos` have no usable
//! bound in the specifications, so the device family's measured error is used
//! ([`Profile`]).

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// The unit roundoff of f32: half an ULP relative to the result.
pub const U: f64 = 1.0 / (1u64 << 24) as f64;

/// Half the spacing of f32 denormals (2^-150).
pub(super) const DENORMAL_ULP: f64 = 7.006_492_321_624_085e-46;

/// What a device family does beyond the specifications' bounds
/// (docs/precision.md): its measured function errors, and how its
/// rasterizer snaps. lavapipe computes `pow(x, y)` as `exp2(y * log2(x))`
/// with polynomials, relative error roughly `8e-7 + 1.3e-7 * y` on (0, 1],
/// and `acos` as `pi/2 - asin` with a polynomial of up to 1.6e-4 rad
/// absolute error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Profile {
    pub name: &'static str,
    pub pow_rel_base: f64,
    pub pow_rel_per_exponent: f64,
    pub acos_abs: f64,
    /// Pixels the device's snapped window position may lie from the
    /// reference's (8 sub-pixel bits, planes from the unsnapped
    /// position): 0 for lavapipe, which does as the reference does.
    pub window_snap: f64,
}

impl Profile {
    /// lavapipe / llvmpipe (Mesa `lp_bld_arit.c`).
    pub const LAVAPIPE: Profile = Profile {
        name: "llvmpipe",
        pow_rel_base: 8e-7,
        pow_rel_per_exponent: 1.3e-7,
        acos_abs: 1.6e-4,
        window_snap: 0.0,
    };

    /// SwiftShader (Chromium's WebGPU here). Its set-up snaps window
    /// positions to 4 sub-pixel bits and computes the interpolation and
    /// depth planes from the snapped positions (`SetupRoutine.cpp`: `X[i]`
    /// in sixteenths, `x1 = w1 * (1/16) * X1`), so each vertex may sit half
    /// a sixteenth of a pixel from where the reference has it.
    pub const SWIFTSHADER: Profile = Profile {
        name: "swiftshader",
        window_snap: 1.0 / 32.0,
        ..Profile::LAVAPIPE
    };

    /// The profile of an adapter by name: SwiftShader's, where the name
    /// says so. Other devices get lavapipe's numbers, the loosest measured
    /// (NVIDIA's `acos` is ~2.4e-7 rad): a tighter profile needs a
    /// measurement on that device.
    pub fn for_adapter(name: &str) -> Profile {
        if name.to_lowercase().contains("swiftshader") {
            Profile::SWIFTSHADER
        } else {
            Profile::LAVAPIPE
        }
    }
}

/// A comparison's outcome: which way it went (by the f64 values), and
/// where the margin is inside the operands' error bound (either side may be
/// taken by an f32 device). Per lane for [`super::lanes::Lanes`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cond<M = bool> {
    pub holds: M,
    pub unsure: M,
}

/// A truth value per lane (`bool` for scalars).
pub trait Mask: Copy + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self> {
    fn splat(b: bool) -> Self;
    fn any(self) -> bool;
}

impl Mask for bool {
    #[inline(always)]
    fn splat(b: bool) -> Self {
        b
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
}

/// Plain f64 values per lane (`f64` for scalars): what the equations read
/// of a number when they test it (hard cases, open rules) or record it.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    type Mask: Mask;
    fn splat(x: f64) -> Self;
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
    fn max(self, o: Self) -> Self;
    /// `self < o`.
    fn below(self, o: Self) -> Self::Mask;
    /// `self > o`.
    fn above(self, o: Self) -> Self::Mask;
    /// `self <= o`.
    fn at_most(self, o: Self) -> Self::Mask;
    fn finite(self) -> Self::Mask;
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        maxnum(self, o)
    }
    #[inline(always)]
    fn below(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn above(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn at_most(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn finite(self) -> bool {
        self.is_finite()
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
}

/// What an evaluation of the equations records (per lane for lanes): hard
/// cases, open rules, unsure branches; [`super::shade::Ctx`] for scalars.
pub trait Track<M>: Default {
    fn hard(&mut self, m: M, flag: u16);
    fn open(&mut self, m: M, flag: u8);
    /// The side a branch takes where `on` (the branch is evaluated there).
    fn branch_where(&mut self, id: u8, c: Cond<M>, on: M) -> M;
}

/// The terms of a lit point the report shows, recorded per lane.
pub trait Record<F, M>: Default {
    fn set(&mut self, field: fn(&mut super::shade::Terms) -> &mut f64, v: F);
    fn set_flag(&mut self, field: fn(&mut super::shade::Terms) -> &mut bool, m: M);
}

impl Record<f64, bool> for super::shade::Terms {
    #[inline(always)]
    fn set(&mut self, field: fn(&mut Self) -> &mut f64, v: f64) {
        *field(self) = v;
    }
    #[inline(always)]
    fn set_flag(&mut self, field: fn(&mut Self) -> &mut bool, m: bool) {
        *field(self) = m;
    }
}

/// The arithmetic the lighting equations are written over, once: a scalar
/// [`Num`], or [`super::lanes::Lanes`] (several pixels at once, the same
/// operations lane by lane).
pub trait Arith:
    Copy
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    type F: Real<Mask = Self::Mask>;
    type Mask: Mask;
    type Ctx: Track<Self::Mask>;
    type Terms: Record<Self::F, Self::Mask>;
    /// A constant written in the shader or the model (rounded to f32 there).
    fn constant(x: f64) -> Self;
    /// A value computed outside the equations (interpolation) with its
    /// bound; plain numbers drop the bound.
    fn approx(v: Self::F, e: Self::F) -> Self;
    fn value(self) -> Self::F;
    /// The error bound (0 for plain numbers).
    fn bound(self) -> Self::F;
    fn sqrt(self) -> Self;
    fn inversesqrt(self) -> Self;
    fn max(self, o: Self) -> Self;
    fn pow(self, y: Self, p: &Profile) -> Self;
    fn acos(self, p: &Profile) -> Self;
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// The value, known only to lie in `[lo, hi]` on a device (an
    /// indeterminate direction): plain numbers keep their value.
    fn anywhere_in(self, _lo: f64, _hi: f64) -> Self {
        self
    }
    /// A value known to lie in `[lo, hi]` (a clamp's result): its bound
    /// never reaches past the range, however large the input's was.
    fn inside(self, _lo: f64, _hi: f64) -> Self {
        self
    }
    /// `self > o`.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn gt(self, o: Self) -> Cond<Self::Mask> {
        let (a, b) = (self.value(), o.value());
        let margin = self.bound() + o.bound();
        Cond {
            holds: a.above(b),
            unsure: (a - b).abs().at_most(margin) & margin.above(Self::F::splat(0.0)),
        }
    }
}

/// A scalar number: what the frame set-up, the probes and the GL models
/// compute with.
pub trait Num:
    Arith<F = f64, Mask = bool, Ctx = super::shade::Ctx, Terms = super::shade::Terms>
{
    /// Whether this is [`Bounded`] (the number `check` gates on, which the
    /// lane path reproduces).
    const BOUNDED: bool = false;
    /// A value the device holds exactly (an f32 input: uniform, attribute).
    fn input(x: f32) -> Self;
}

/// The `Arith` items every scalar type shares.
macro_rules! scalar_arith {
    () => {
        type F = f64;
        type Mask = bool;
        type Ctx = super::shade::Ctx;
        type Terms = super::shade::Terms;
        #[inline(always)]
        fn select(m: bool, a: Self, b: Self) -> Self {
            if m {
                a
            } else {
                b
            }
        }
    };
}

impl Num for f64 {
    fn input(x: f32) -> Self {
        f64::from(x)
    }
}

impl Arith for f64 {
    scalar_arith!();
    fn constant(x: f64) -> Self {
        f64::from(x as f32)
    }
    fn approx(v: f64, _: f64) -> Self {
        v
    }
    fn value(self) -> f64 {
        self
    }
    fn bound(self) -> f64 {
        0.0
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn inversesqrt(self) -> Self {
        1.0 / f64::sqrt(self)
    }
    fn max(self, o: Self) -> Self {
        maxnum(self, o)
    }
    fn pow(self, y: Self, _: &Profile) -> Self {
        lavapipe_pow(self, y)
    }
    fn acos(self, _: &Profile) -> Self {
        f64::acos(self)
    }
}

impl Num for f32 {
    fn input(x: f32) -> Self {
        x
    }
}

impl Arith for f32 {
    scalar_arith!();
    fn constant(x: f64) -> Self {
        x as f32
    }
    fn approx(v: f64, _: f64) -> Self {
        v as f32
    }
    fn value(self) -> f64 {
        f64::from(self)
    }
    fn bound(self) -> f64 {
        0.0
    }
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    fn inversesqrt(self) -> Self {
        1.0 / f32::sqrt(self)
    }
    fn max(self, o: Self) -> Self {
        f32::max(self, o)
    }
    fn pow(self, y: Self, _: &Profile) -> Self {
        lavapipe_pow(f64::from(self), f64::from(y)) as f32
    }
    fn acos(self, _: &Profile) -> Self {
        f32::acos(self)
    }
}

/// `max` as x86-64's `maxsd` with `o` second computes it: IEEE maxNum (the
/// other operand where one is NaN) and `a` where they compare equal
/// (signed zeros). `f64::max` leaves that choice to the compiler, which
/// makes it differ between builds; the AVX-512 lanes do the same.
#[inline(always)]
pub fn maxnum(a: f64, o: f64) -> f64 {
    if o > a || a.is_nan() {
        o
    } else {
        a
    }
}

/// `pow` as the devices of the notes define it: `exp2(y * log2(x))`, so
/// `pow(0, y) = 0` for every `y` (lavapipe; IEEE `powf(0, 0)` is 1, which is
/// why `pow(0, 0)` is a hard case, undefined by the specification).
///
/// [`pow_core`] where it applies (a positive normal `x`, `|y log2 x| <=
/// 1000`: every lit pixel), else the C library: the AVX-512 lanes run the
/// same steps over 8 lanes, so that both give the same value bit for bit.
pub(super) fn lavapipe_pow(x: f64, y: f64) -> f64 {
    match pow_core(x, y) {
        (v, true) => v,
        _ if x == 0.0 => 0.0,
        _ => x.powf(y),
    }
}

/// What `pow_core` needs of a number type beyond [`Real`]: exact steps
/// (no rounding), which the AVX-512 lanes have as single instructions.
pub trait Pow: Real {
    /// The nearest integer, ties to even.
    fn round_even(self) -> Self;
    /// `(m, k)` with `self = m * 2^k` and `1 <= m < 2`, for a positive
    /// normal `self` (anything elsewhere).
    fn split(self) -> (Self, Self);
    /// `self * 2^k` for an integer `|k| <= 1000` (anything elsewhere).
    fn scale2(self, k: Self) -> Self;
}

impl Pow for f64 {
    #[inline(always)]
    fn round_even(self) -> Self {
        self.round_ties_even()
    }
    #[inline(always)]
    fn split(self) -> (Self, Self) {
        let b = self.to_bits();
        let k = ((b >> 52) & 0x7ff) as i64 - 1023;
        let m = f64::from_bits((b & ((1 << 52) - 1)) | (1023 << 52));
        (m, k as f64)
    }
    #[inline(always)]
    fn scale2(self, k: Self) -> Self {
        // (Clamped: the cast and the bias stay in range for any `k`.)
        let k = k.clamp(-1022.0, 1023.0) as i64;
        self * f64::from_bits(((k + 1023) as u64) << 52)
    }
}

/// `1/j!` for the exponential's series.
const INV_FACTORIAL: [f64; 14] = {
    let mut c = [1.0; 14];
    let mut j = 1;
    while j < 14 {
        c[j] = c[j - 1] / j as f64;
        j += 1;
    }
    c
};

/// `x^y = 2^(y log2 x)` in f64 for a positive normal `x` with `|y log2 x|
/// <= 1000` (the mask: where it is false the value is anything).
///
/// `log2 x = k + ln(m) / ln 2` with `m` in `[sqrt(1/2), sqrt(2))` and `ln m =
/// 2 atanh(s)`, `s = (m - 1) / (m + 1)`, `|s| < 0.172`, its odd series to
/// `s^21` (the rest below 1e-18 relative); `2^t = 2^n e^(f ln 2)` with `n`
/// the nearest integer, `f = t - n` exact, and `e^g`'s Taylor series to
/// `g^13` (`|g| <= 0.347`: the rest below 5e-18), both summed by
/// Estrin's scheme ([`estrin10`]). A few ULP of `log2 x`, scaled by `t`
/// and by `ln 2`: a relative error below `1e-15 + 1e-15 |t|` (at most
/// 1e-12), far inside the f32 half-ULP (6e-8) that every `Bounded`
/// operation allows.
#[inline(always)]
pub(super) fn pow_core<F: Pow>(x: F, y: F) -> (F, F::Mask) {
    let c = F::splat;
    let (m, k) = x.split();
    let big = m.above(c(std::f64::consts::SQRT_2));
    let m = F::select(big, m * c(0.5), m);
    let k = F::select(big, k + c(1.0), k);
    let s = (m - c(1.0)) / (m + c(1.0));
    let s2 = s * s;
    let q = estrin10(
        std::array::from_fn(|j| 2.0 / f64::from(2 * j as u32 + 3)),
        s2,
    );
    let ln_m = c(2.0) * s + s * s2 * q;
    let t = y * (k + ln_m * c(std::f64::consts::LOG2_E));
    let n = t.round_even();
    let g = (t - n) * c(std::f64::consts::LN_2);
    let e = estrin14(INV_FACTORIAL, g);
    let ok =
        c(f64::MIN_POSITIVE).at_most(x) & x.below(c(f64::INFINITY)) & t.abs().at_most(c(1000.0));
    (e.scale2(n), ok)
}

/// `c[0] + c[1] z + ... + c[9] z^9` by Estrin's scheme (pairs, then pairs
/// of pairs): a chain of four multiply-adds where Horner's is ten, and the
/// lane kernel waits on this chain (little else is left to do meanwhile).
#[inline(always)]
fn estrin10<F: Real>(c: [f64; 10], z: F) -> F {
    let (z2, z4) = powers(z);
    first8(&c, z, z2, z4) + pair(&c, 8, z) * (z4 * z4)
}

/// [`estrin10`] for 14 coefficients.
#[inline(always)]
fn estrin14<F: Real>(c: [f64; 14], z: F) -> F {
    let (z2, z4) = powers(z);
    let high = pair(&c, 8, z) + pair(&c, 10, z) * z2 + pair(&c, 12, z) * z4;
    first8(&c, z, z2, z4) + high * (z4 * z4)
}

/// `(z^2, z^4)`.
#[inline(always)]
fn powers<F: Real>(z: F) -> (F, F) {
    let z2 = z * z;
    (z2, z2 * z2)
}

/// The terms to `c[7] z^7` of Estrin's sum, from `z`'s powers.
#[inline(always)]
fn first8<F: Real>(c: &[f64], z: F, z2: F, z4: F) -> F {
    pair(c, 0, z) + pair(c, 2, z) * z2 + (pair(c, 4, z) + pair(c, 6, z) * z2) * z4
}

/// `c[i] + c[i + 1] z`.
#[inline(always)]
fn pair<F: Real>(c: &[f64], i: usize, z: F) -> F {
    F::splat(c[i]) + F::splat(c[i + 1]) * z
}

/// An f64 value and a bound of the absolute error of the f32 device value.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Bounded {
    pub v: f64,
    pub e: f64,
}

impl Bounded {
    pub fn new(v: f64, e: f64) -> Self {
        Self { v, e }
    }

    /// The interval `[lo, hi]`. Its bound is the larger distance from the
    /// midpoint to an end, as f64 computes it: half of `hi - lo` may fall
    /// short of `hi - mid`, and `hi` itself (a clamp's end, which a device
    /// returns exactly) would then lie outside.
    pub fn spanning(lo: f64, hi: f64) -> Self {
        let v = 0.5 * (lo + hi);
        Self::new(v, (hi - v).max(v - lo))
    }

    /// Half an ULP of `v`: the rounding of one correctly rounded operation.
    #[inline(always)]
    fn rounded(v: f64, e: f64) -> Self {
        Self::within(v, e, U)
    }

    /// A result `v` computed to within `k` relative error, beside the
    /// propagated error `e`. Beyond f32's range the device holds an
    /// infinity: no bound. Below the smallest normal it may hold 0 (Vulkan
    /// lets every denormal be flushed), so the whole value is in the bound.
    #[inline(always)]
    pub(super) fn within(v: f64, e: f64, k: f64) -> Self {
        let a = v.abs();
        // The common case first: a normal f32 result with a finite bound
        // (NaN fails the comparisons, so it takes the slow path too).
        if (f64::from(f32::MIN_POSITIVE)..=f64::from(f32::MAX)).contains(&a) && !e.is_nan() {
            return Self { v, e: e + a * k };
        }
        Self {
            v,
            e: Self::unusual(a, e, k),
        }
    }

    /// The bound of a result outside f32's normal range, or of a NaN bound
    /// (0 times an unbounded error): no bound at all beyond the range.
    #[cold]
    fn unusual(a: f64, e: f64, k: f64) -> f64 {
        if a > f64::from(f32::MAX) || e.is_nan() {
            f64::INFINITY
        } else if a < f64::from(f32::MIN_POSITIVE) && a > 0.0 {
            e + a + DENORMAL_ULP
        } else {
            e + a * k
        }
    }
}

impl Add for Bounded {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::rounded(self.v + o.v, self.e + o.e)
    }
}

impl Sub for Bounded {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::rounded(self.v - o.v, self.e + o.e)
    }
}

impl Mul for Bounded {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        let e = self.v.abs() * o.e + o.v.abs() * self.e + self.e * o.e;
        Self::rounded(self.v * o.v, e)
    }
}

impl Div for Bounded {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let v = self.v / o.v;
        // First order in the operands' errors, the denominator at its
        // smallest; then 2.5 ULP (5 U) for the division itself.
        let den = maxnum(o.v.abs() - o.e, 0.0);
        let e = (self.e + v.abs() * o.e) / den;
        Self::within(v, e, 5.0 * U)
    }
}

impl Neg for Bounded {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            e: self.e,
        }
    }
}

impl Num for Bounded {
    const BOUNDED: bool = true;
    fn input(x: f32) -> Self {
        // Vulkan lets a denormal input be flushed to 0 before it is used.
        let x = f64::from(x);
        let flush = if x.abs() < f64::from(f32::MIN_POSITIVE) {
            x.abs()
        } else {
            0.0
        };
        Self::new(x, flush)
    }
}

impl Arith for Bounded {
    scalar_arith!();
    fn constant(x: f64) -> Self {
        // The shader holds the constant rounded to f32.
        Self::new(x, (x - f64::from(x as f32)).abs())
    }
    fn approx(v: f64, e: f64) -> Self {
        Self::new(v, e)
    }
    fn value(self) -> f64 {
        self.v
    }
    fn bound(self) -> f64 {
        self.e
    }
    fn sqrt(self) -> Self {
        let v = maxnum(self.v, 0.0).sqrt();
        // d sqrt(x) = dx / (2 sqrt(x)); at the smallest x within the bound.
        let lo = maxnum(self.v - self.e, 0.0).sqrt();
        let e = if self.e == 0.0 { 0.0 } else { v - lo };
        // Vulkan: sqrt is inherited from 1/inversesqrt: 2 ULP + 2.5 ULP.
        Self::new(v, e + 9.0 * U * v)
    }
    fn inversesqrt(self) -> Self {
        let v = 1.0 / self.v.sqrt();
        // First order: d x^(-1/2) = -v^3 / 2 dx. A bound reaching 0 makes
        // it infinite: the input is ill-conditioned.
        let e = if self.e == 0.0 {
            0.0
        } else if self.v - self.e <= 0.0 {
            f64::INFINITY
        } else {
            // v^3 = v / x, without a second division.
            0.5 * v * v * v * self.e
        };
        // 2 ULP = 4 U.
        Self::new(v, e + 4.0 * U * v.abs())
    }
    fn max(self, o: Self) -> Self {
        // max is exact; where one operand surely wins it carries that
        // operand's error, else it is 1-Lipschitz in both.
        if self.v - self.e > o.v + o.e {
            self
        } else if o.v - o.e > self.v + self.e {
            o
        } else {
            // Either may win: the result lies in [max of the lows, max of
            // the highs] (never below the larger low: a guard such as
            // `max(x, 1e-6)` keeps its floor).
            if self.e.is_nan() || o.e.is_nan() {
                return Self::new(maxnum(self.v, o.v), f64::INFINITY);
            }
            let v = maxnum(self.v, o.v);
            let lo = maxnum(self.v - self.e, o.v - o.e);
            let hi = maxnum(self.v + self.e, o.v + o.e);
            Self::new(v, maxnum(v - lo, hi - v))
        }
    }
    fn pow(self, y: Self, p: &Profile) -> Self {
        let (x, s) = (self.v, y.v);
        let v = lavapipe_pow(x, s);
        // First order: d/dx = s x^(s-1) = s v / x, at the smallest x in the
        // bound (where it is largest for s < 1; for s >= 1 the larger x
        // differs only at second order); d/ds = x^s ln x. (`v` last: the
        // factor before it does not wait for the power.)
        let dx = if self.e == 0.0 {
            0.0
        } else if x - self.e <= 0.0 {
            // The bound reaches 0: x^s anywhere in [0, x + e].
            lavapipe_pow(x + self.e, s)
        } else {
            (s * self.e / (x - self.e) * v).abs()
        };
        let ds = if y.e > 0.0 && x > 0.0 {
            (v * x.ln() * y.e).abs()
        } else {
            0.0
        };
        let rel = p.pow_rel_base + p.pow_rel_per_exponent * s.abs();
        Self::new(v, dx + ds + rel * v.abs())
    }
    fn anywhere_in(self, lo: f64, hi: f64) -> Self {
        let v = self.v.clamp(lo, hi);
        Self::new(v, maxnum(v - lo, hi - v))
    }
    fn inside(self, lo: f64, hi: f64) -> Self {
        let reach = maxnum(self.v - lo, hi - self.v);
        Self::new(self.v, if self.e > reach { reach } else { self.e })
    }
    fn acos(self, p: &Profile) -> Self {
        let x = self.v;
        let v = x.clamp(-1.0, 1.0).acos();
        // First order: d acos(x) = -dx / sqrt(1 - x^2), at the end of the
        // bound nearest +-1; a bound reaching +-1 gives the whole possible
        // range up to the end of the domain.
        let near = x.abs() + self.e;
        let e = if self.e == 0.0 {
            0.0
        } else if near >= 1.0 {
            let lo = (x + self.e).clamp(-1.0, 1.0).acos();
            let hi = (x - self.e).clamp(-1.0, 1.0).acos();
            maxnum(v - lo, hi - v)
        } else {
            self.e / (1.0 - near * near).sqrt()
        };
        let v = if x.abs() > 1.0 { f64::NAN } else { v };
        Self::new(v, e + p.acos_abs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spanned_interval_holds_both_ends() {
        // Half of `hi - lo` is short of `hi - mid` here: `hi`, a clamp's
        // end, would fall outside by an f64 rounding.
        let (lo, hi) = (0.991343642441124, 1.0);
        assert!(0.5 * (hi - lo) < hi - 0.5 * (lo + hi));
        let b = Bounded::spanning(lo, hi);
        assert!((hi - b.v).abs() <= b.e && (b.v - lo).abs() <= b.e);
    }

    #[test]
    fn pow_is_the_library_s_to_its_stated_error() {
        // Bases over (0, 2] (n.h, with rounding above 1) and far below,
        // exponents of every shininess (a fixed xorshift sequence).
        let mut r = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            r ^= r << 13;
            r ^= r >> 7;
            r ^= r << 17;
            (r >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            let x = match i % 3 {
                0 => 2.0 * next(),
                1 => next().powi(8),
                _ => 1.0 - next() * 1e-6,
            };
            let y = [1.0, 2.0, 5.0, 32.0, 128.0, 0.5, 7.3][i % 7] * (0.5 + next());
            let (v, ok) = pow_core(x, y);
            let t = y * x.log2();
            assert_eq!(ok, x >= f64::MIN_POSITIVE && t.abs() <= 1000.0, "{x} {y}");
            if !ok {
                continue;
            }
            let rel = ((v - x.powf(y)) / x.powf(y)).abs();
            assert!(rel <= 1e-15 + 1e-15 * t.abs(), "{x}^{y}: {v} ({rel:e})");
            worst = worst.max(rel);
        }
        // The exact cases: 1 to any power, any base to the 0th.
        assert_eq!(pow_core(1.0, 37.5), (1.0, true));
        assert_eq!(pow_core(0.3, 0.0), (1.0, true));
        assert_eq!(lavapipe_pow(0.0, 0.0), 0.0);
        assert!(lavapipe_pow(-0.5, 0.5).is_nan());
        assert!(worst > 0.0 && worst < 1e-12, "{worst:e}");
    }

    #[test]
    fn rounding_is_half_an_ulp_per_operation() {
        let a = Bounded::input(1.0);
        let b = a + a;
        assert_eq!(b.v, 2.0);
        assert_eq!(b.e, 2.0 * U);
        let c = b * b;
        assert_eq!(c.e, 2.0 * 2.0 * U * 2.0 + 4.0 * U * U + 4.0 * U);
    }

    #[test]
    fn unsure_inside_the_bound() {
        let a = Bounded::new(1e-9, 1e-8);
        let c = a.gt(Bounded::input(0.0));
        assert!(c.holds && c.unsure);
        let c = Arith::gt(1e-9f64, 0.0);
        assert!(c.holds && !c.unsure);
    }

    #[test]
    fn inversesqrt_of_a_possibly_zero_value_is_unbounded() {
        let a = Bounded::new(1e-9, 1e-8).inversesqrt();
        assert!(a.e.is_infinite());
    }
}
