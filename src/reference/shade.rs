//! The lighting equations of the notes, written once over [`Num`]: the
//! vertex stage (transforms, per-vertex lighting for Gouraud programs, the
//! camera-space vectors for Phong programs) and the lighting of one point.
//! Only the effects of the scene's [`Effects`] are evaluated: the expensive
//! terms (specular, spot) are const parameters, so a scene without them runs
//! code that does not contain them (as Mesa specialises its fixed-function
//! shaders on a state key).

use super::num::{Arith, Cond, Mask, Num, Profile, Real, Record, Track};
use crate::model::{AlphaOut, Ambient, CutoffTest, LightKind, SpecularForm, SpecularGate};
use crate::scene::effects::{Effects, Guards};

pub type V3<N> = [N; 3];
pub type V4<N> = [N; 4];

/// `[f(0), f(1), f(2)]`, written out: `array::from_fn` and `map` are not
/// always inlined, and a lane group's arrays are large to copy.
#[inline(always)]
pub fn v3<T>(f: impl Fn(usize) -> T) -> [T; 3] {
    [f(0), f(1), f(2)]
}

/// [`v3`] for four components.
#[inline(always)]
pub fn v4<T>(f: impl Fn(usize) -> T) -> [T; 4] {
    [f(0), f(1), f(2), f(3)]
}

/// The uniform values the shaders receive, as the f32 numbers the GPU
/// receives (matrices as columns).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Uniforms {
    pub pvm: [[f32; 4]; 4],
    pub view_model: [[f32; 4]; 4],
    pub view: [[f32; 4]; 4],
    pub normal: [[f32; 3]; 3],
    /// World space, w = 0.
    pub light_direction: [f32; 4],
    /// World space, w = 1.
    pub light_position: [f32; 4],
    /// Camera space.
    pub spot_direction: [f32; 3],
    /// Radians.
    pub cutoff: f32,
    pub cos_cutoff: f32,
    pub diffuse: [f32; 4],
    pub ambient: [f32; 4],
    pub specular: [f32; 4],
    pub emissive: [f32; 4],
    pub shininess: f32,
    /// Fixed-function GL state (the GL 2.1 models).
    pub gl: super::gl::GlUniforms,
}

/// Hard-case inputs (docs/precision.md): where they occur a device may
/// return anything the specification allows, NaN included.
pub mod hard {
    /// `normalize(l + e)` of a vector shorter than 1e-3.
    pub const HALF_VECTOR: u16 = 1;
    /// An interpolated normal shorter than 1e-3 of its vertices' normals.
    pub const SHORT_NORMAL: u16 = 2;
    /// `acos` of a dot product within 4 epsilon of +-1 (the cone centre).
    pub const SPOT_CENTRE: u16 = 4;
    /// `pow(x, s)` with `s <= 1e-3` and `x <= 1e-6`: `pow(0, 0)`.
    pub const POW_ZERO: u16 = 8;
    /// A point light at the surface point.
    pub const LIGHT_AT_SURFACE: u16 = 16;
    /// A light vector beyond 1e19: `dot(L, L)` overflows f32.
    pub const FAR_LIGHT: u16 = 32;
    /// A vector normalised from a length below 1e-3 of the scene's scale.
    pub const SHORT_VECTOR: u16 = 64;
    /// A sliver triangle: its plane equations are so ill-conditioned that
    /// interpolation alone may be off by more than 1e-3 of the values, so
    /// a 1/1000 error could not be told from rounding there.
    pub const SLIVER: u16 = 128;
    /// A vector whose `dot(x, x)` exceeds f32's range (a light at 1e20, a
    /// normal matrix of a near-singular model): the device gets infinity.
    pub const OVERFLOW: u16 = 256;
    /// A program's evaluation (no lighting model) met a rule the
    /// specifications leave open at this pixel or at a vertex of its
    /// triangle (NaN, a division by zero, `normalize(0)`, a loop past its
    /// cap).
    pub const OPEN_RULE: u16 = 512;
    /// A program's branch or step taken by a margin inside its bound: the
    /// device may have gone the other way.
    pub const UNSURE_BRANCH: u16 = 1024;
    /// A program's fragment stage discards here: what shows behind it is
    /// not evaluated.
    pub const DISCARD: u16 = 2048;

    pub fn names(flags: u16) -> Vec<&'static str> {
        [
            (HALF_VECTOR, "half-vector"),
            (SHORT_NORMAL, "short-normal"),
            (SPOT_CENTRE, "spot-centre"),
            (POW_ZERO, "pow-zero"),
            (LIGHT_AT_SURFACE, "light-at-surface"),
            (FAR_LIGHT, "far-light"),
            (SHORT_VECTOR, "short-vector"),
            (SLIVER, "sliver-triangle"),
            (OVERFLOW, "f32-overflow"),
            (OPEN_RULE, "open-rule"),
            (UNSURE_BRANCH, "unsure-branch"),
            (DISCARD, "discard"),
        ]
        .iter()
        .filter(|(f, _)| flags & f != 0)
        .map(|(_, n)| *n)
        .collect()
    }
}

/// Rules the specification leaves open (GLSL 4.60 section 8, the Vulkan
/// precision appendix): where an input may reach one, the device may return
/// anything, NaN included, and another device something else.
pub mod open {
    /// `normalize(x)` of a vector whose length may be 0.
    pub const NORMALIZE_ZERO: u8 = 1;
    /// `pow(x, y)` with `x = 0` and `y <= 0` possible.
    pub const POW_ZERO: u8 = 2;
    /// `acos(x)` with `|x| > 1` possible.
    pub const ACOS_DOMAIN: u8 = 4;

    pub fn names(flags: u8) -> Vec<&'static str> {
        [
            (NORMALIZE_ZERO, "normalize(0)"),
            (POW_ZERO, "pow(0, y <= 0)"),
            (ACOS_DOMAIN, "acos(|x| > 1)"),
        ]
        .iter()
        .filter(|(f, _)| flags & f != 0)
        .map(|(_, n)| *n)
        .collect()
    }
}

/// Branch points of the equations, with fixed ids so that re-evaluating
/// with a branch flipped takes the same ids.
pub const BRANCH_SPOT: u8 = 0;
pub const BRANCH_GATE: u8 = 1;

/// The state of one evaluation: which unsure branches to flip, which were
/// unsure, and the hard cases met.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Ctx {
    pub flips: u8,
    pub unsure: u8,
    pub hard: u16,
    /// The [`open`] rules the evaluation may have met.
    pub open: u8,
}

impl Ctx {
    pub fn with_flips(flips: u8) -> Self {
        Self {
            flips,
            ..Self::default()
        }
    }

    pub(super) fn branch(&mut self, id: u8, c: Cond) -> bool {
        if c.unsure {
            self.unsure |= 1 << id;
            c.holds ^ (self.flips >> id & 1 == 1)
        } else {
            c.holds
        }
    }
}

impl Track<bool> for Ctx {
    #[inline(always)]
    fn hard(&mut self, m: bool, flag: u16) {
        if m {
            self.hard |= flag;
        }
    }
    #[inline(always)]
    fn open(&mut self, m: bool, flag: u8) {
        if m {
            self.open |= flag;
        }
    }
    #[inline(always)]
    fn branch_where(&mut self, id: u8, c: Cond, on: bool) -> bool {
        // A branch not evaluated records nothing (its side is unused).
        on && self.branch(id, c)
    }
}

/// The terms that made up a lit point, for the report.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Terms {
    pub n_dot_l: f64,
    pub n_dot_h: f64,
    /// `dot(spot axis, light vector)`; 0 without a spot light.
    pub spot_dot: f64,
    pub inside_cone: bool,
    pub ambient_used: bool,
}

/// The material and light values of one frame, in `N`.
#[derive(Debug, Clone, Copy)]
pub struct Frame<N> {
    pub kd: V4<N>,
    pub ka: V4<N>,
    pub ks: V4<N>,
    pub ke: V4<N>,
    pub shininess: N,
    /// `normalize(-spotDir)`, camera space.
    pub spot_axis: V3<N>,
    pub cutoff: N,
    pub gl: super::gl::GlFrame<N>,
}

impl<N: Copy> Frame<N> {
    /// The same frame in another number type (scalars splat into lanes).
    pub fn map<M: Copy>(&self, f: impl Fn(N) -> M + Copy) -> Frame<M> {
        let v4 = |v: V4<N>| v.map(f);
        Frame {
            kd: v4(self.kd),
            ka: v4(self.ka),
            ks: v4(self.ks),
            ke: v4(self.ke),
            shininess: f(self.shininess),
            spot_axis: self.spot_axis.map(f),
            cutoff: f(self.cutoff),
            gl: self.gl.map(f),
        }
    }
}

impl<N: Num> Frame<N> {
    pub fn new(u: &Uniforms, fx: &Effects) -> Self {
        let v4 = |a: [f32; 4]| a.map(N::input);
        let sd = u.spot_direction.map(|x| -N::input(x));
        Self {
            kd: v4(u.diffuse),
            ka: v4(u.ambient),
            ks: v4(u.specular),
            ke: v4(u.emissive),
            shininess: match fx.fixed_shininess {
                Some(s) => N::constant(s),
                None => N::input(u.shininess),
            },
            spot_axis: unit(sd, &fx.guards, &mut Ctx::default()),
            cutoff: match fx.cutoff {
                CutoffTest::Angle => N::input(u.cutoff),
                CutoffTest::Cosine => N::input(u.cos_cutoff),
            },
            gl: super::gl::GlFrame::new(&u.gl),
        }
    }
}

#[inline(always)]
pub fn dot<N: Arith>(a: V3<N>, b: V3<N>) -> N {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
pub fn add<N: Arith>(a: V3<N>, b: V3<N>) -> V3<N> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `x * (1 / sqrt(dot(x, x)))`, as lavapipe computes it.
#[inline(always)]
pub fn normalize<N: Arith>(x: V3<N>) -> V3<N> {
    let k = dot(x, x).inversesqrt();
    [x[0] * k, x[1] * k, x[2] * k]
}

#[inline(always)]
fn abs<N: Arith>(x: N) -> N {
    x.max(-x)
}

#[inline(always)]
fn min<N: Arith>(a: N, b: N) -> N {
    -(-a).max(-b)
}

/// The guarded normalize ([`crate::model::Guard::SafeNormalize`]):
/// scaled by its largest component first, so `dot` neither overflows nor
/// underflows, and 0 for a zero vector.
#[cfg_attr(not(debug_assertions), inline(always))]
pub fn safe_normalize<N: Arith>(x: V3<N>) -> V3<N> {
    let m = abs(x[0])
        .max(abs(x[1]))
        .max(abs(x[2]).max(N::constant(1e-30)));
    let y = [x[0] / m, x[1] / m, x[2] / m];
    let k = dot(y, y).max(N::constant(1e-20)).inversesqrt();
    [y[0] * k, y[1] * k, y[2] * k]
}

/// `normalize(x)` as the shader writes it: the plain form (open where the
/// length may be 0) or the guarded one.
#[cfg_attr(not(debug_assertions), inline(always))]
pub fn unit<N: Arith>(x: V3<N>, g: &Guards, ctx: &mut N::Ctx) -> V3<N> {
    unit_where(x, g, ctx, N::Mask::splat(true))
}

/// `unit` where `on` (the flags of the lanes that take it).
#[cfg_attr(not(debug_assertions), inline(always))]
pub fn unit_where<N: Arith>(x: V3<N>, g: &Guards, ctx: &mut N::Ctx, on: N::Mask) -> V3<N> {
    if g.normalize {
        return safe_normalize(x);
    }
    let d = dot(x, x);
    let (v, e) = (d.value(), d.bound());
    let over = v.above(N::F::splat(f64::from(f32::MAX)));
    ctx.hard(on & over, hard::OVERFLOW);
    // (An unbounded length is an earlier failure's consequence.)
    let zero = (v - e).at_most(N::F::splat(0.0)) & e.finite();
    ctx.open(on & !over & zero, open::NORMALIZE_ZERO);
    let k = d.inversesqrt();
    [x[0] * k, x[1] * k, x[2] * k]
}

#[inline(always)]
pub(super) fn length2<F: Real>(x: [F; 3]) -> F {
    x[0] * x[0] + x[1] * x[1] + x[2] * x[2]
}

#[inline(always)]
pub(super) fn values<N: Arith>(x: V3<N>) -> [N::F; 3] {
    v3(|c| x[c].value())
}

/// `m * v` for a column-major 4x4 matrix.
pub fn mat4_mul<N: Num>(m: &[[f32; 4]; 4], v: V4<N>) -> V4<N> {
    let c = |i: usize, r: usize| N::input(m[i][r]);
    std::array::from_fn(|r| c(0, r) * v[0] + c(1, r) * v[1] + c(2, r) * v[2] + c(3, r) * v[3])
}

pub fn mat3_mul<N: Num>(m: &[[f32; 3]; 3], v: V3<N>) -> V3<N> {
    let c = |i: usize, r: usize| N::input(m[i][r]);
    std::array::from_fn(|r| c(0, r) * v[0] + c(1, r) * v[1] + c(2, r) * v[2])
}

/// The camera-space vectors a vertex shader of the notes computes:
/// the normal (normalised), the vector to the eye and to the light (not
/// normalised; directional lights: `view * dir`).
pub fn vertex_vectors<N: Num>(
    u: &Uniforms,
    fx: &Effects,
    position: [f32; 3],
    normal: [f32; 3],
    ctx: &mut Ctx,
) -> [V3<N>; 3] {
    let p = [position[0], position[1], position[2], 1.0].map(N::input);
    let n = unit(mat3_mul(&u.normal, normal.map(N::input)), &fx.guards, ctx);
    let pos = mat4_mul(&u.view_model, p);
    let eye = [-pos[0], -pos[1], -pos[2]];
    let light = match fx.light {
        LightKind::Directional => {
            let l = mat4_mul(&u.view, u.light_direction.map(N::input));
            [l[0], l[1], l[2]]
        }
        LightKind::Point | LightKind::Spot => {
            let l = mat4_mul(&u.view, u.light_position.map(N::input));
            [l[0] - pos[0], l[1] - pos[1], l[2] - pos[2]]
        }
    };
    [n, eye, light]
}

/// Flags the hard cases of the vectors a point is lit from.
#[cfg_attr(not(debug_assertions), inline(always))]
pub fn flag_vectors<N: Arith>(eye: V3<N>, light: V3<N>, fx: &Effects, ctx: &mut N::Ctx) {
    let (e2, l2) = (length2(values(eye)), length2(values(light)));
    let (e, l) = (e2.sqrt(), l2.sqrt());
    let c = N::F::splat;
    ctx.hard(l.above(c(1e19)), hard::FAR_LIGHT);
    let point = N::Mask::splat(fx.light != LightKind::Directional);
    ctx.hard(point & l.below(c(1e-3) * e), hard::LIGHT_AT_SURFACE);
    ctx.hard(e.below(c(1e-6)) | l2.at_most(c(0.0)), hard::SHORT_VECTOR);
}

/// The signature of a specialised lighting function.
pub type ShadeFn<N> = fn(
    &Effects,
    &Frame<N>,
    [V3<N>; 3],
    &Profile,
    &mut <N as Arith>::Ctx,
    &mut <N as Arith>::Terms,
) -> V4<N>;

/// The lighting function for a scene's effect set, chosen once per scene.
pub fn shader<N: Num>(fx: &Effects) -> ShadeFn<N> {
    if fx.gl.is_some() {
        return super::gl::gl_point::<N>;
    }
    match (fx.specular, fx.spot) {
        (true, true) => light_point::<N, true, true>,
        (true, false) => light_point::<N, true, false>,
        (false, true) => light_point::<N, false, true>,
        (false, false) => light_point::<N, false, false>,
    }
}

/// The colour of one point from unit vectors `[n, e, l]` in camera space:
/// emissive + ambient form over (Lambert diffuse + Blinn-Phong specular),
/// inside a spot's cone. Branches are masks (lanes take both sides); a
/// side no lane takes is not evaluated.
#[cfg_attr(not(debug_assertions), inline(always))]
pub(super) fn light_point<N: Arith, const SPEC: bool, const SPOT: bool>(
    fx: &Effects,
    f: &Frame<N>,
    [n, e, l]: [V3<N>; 3],
    p: &Profile,
    ctx: &mut N::Ctx,
    t: &mut N::Terms,
) -> V4<N> {
    let all = N::Mask::splat(true);
    let c = N::F::splat;
    let zero = N::constant(0.0);
    let inside = if SPOT {
        let d = dot(f.spot_axis, l);
        t.set(|t| &mut t.spot_dot, d.value());
        let eps = f64::from(f32::EPSILON);
        let angle = N::Mask::splat(fx.cutoff == CutoffTest::Angle);
        let centre = (c(1.0) - d.value().abs()).below(c(4.0 * eps));
        ctx.hard(angle & centre, hard::SPOT_CENTRE);
        let cmp = match fx.cutoff {
            CutoffTest::Angle => {
                let d = if fx.guards.acos {
                    min(d.max(N::constant(-1.0)), N::constant(1.0))
                } else {
                    let reach = c(1.0).at_most(d.value().abs() + d.bound());
                    ctx.open(reach & d.bound().finite(), open::ACOS_DOMAIN);
                    d
                };
                f.cutoff.gt(d.acos(p))
            }
            CutoffTest::Cosine => d.gt(f.cutoff),
        };
        ctx.branch_where(BRANCH_SPOT, cmp, all)
    } else {
        all
    };
    t.set_flag(|t| &mut t.inside_cone, inside);
    let nl = dot(n, l);
    t.set(|t| &mut t.n_dot_l, nl.value());
    let i = N::select(inside, nl.max(zero), zero);
    let mut spec = [zero; 4];
    if SPEC {
        let gate = match fx.gate {
            SpecularGate::Diffuse => ctx.branch_where(BRANCH_GATE, i.gt(zero), inside),
            SpecularGate::None => inside,
        };
        if gate.any() {
            spec = specular(fx, f, [n, e, l], p, ctx, t, gate);
        }
    }
    let mut out = [zero; 4];
    for (c, out) in out.iter_mut().enumerate() {
        *out = channel::<N, SPEC>(fx, f, i, spec[c], c);
    }
    t.set_flag(
        |t| &mut t.ambient_used,
        N::Mask::splat(fx.ambient != Ambient::None),
    );
    if fx.emissive {
        for (out, ke) in out.iter_mut().zip(f.ke) {
            *out = *out + ke;
        }
    }
    if fx.alpha == AlphaOut::One {
        out[3] = N::constant(1.0);
    }
    out
}

/// Channel `c` of the ambient form over diffuse (`i = max(n.l, 0)` inside
/// the cone) and specular.
#[cfg_attr(not(debug_assertions), inline(always))]
fn channel<N: Arith, const SPEC: bool>(fx: &Effects, f: &Frame<N>, i: N, spec: N, c: usize) -> N {
    let zero = N::constant(0.0);
    let with_spec = |d: N| if SPEC { d + spec } else { d };
    let lit = with_spec(if fx.diffuse { i * f.kd[c] } else { zero });
    match fx.ambient {
        Ambient::None => lit,
        Ambient::Additive => lit + f.ka[c],
        Ambient::Floor => lit.max(f.ka[c]),
        Ambient::ScaledAdditive { factor } => with_spec((i + N::constant(factor)) * f.kd[c]),
        Ambient::ScaledFloor { factor } => lit.max(N::constant(factor) * f.kd[c]),
    }
}

/// `max(n.h, 0)` with `h = normalize(l + e)`, Blinn-Phong's base.
#[cfg_attr(not(debug_assertions), inline(always))]
fn half_vector_term<N: Arith>(
    fx: &Effects,
    [n, e, l]: [V3<N>; 3],
    ctx: &mut N::Ctx,
    on: N::Mask,
) -> N {
    let c = N::F::splat;
    let le = add(l, e);
    ctx.hard(
        on & length2(values(le)).sqrt().below(c(1e-3)),
        hard::HALF_VECTOR,
    );
    let h = unit_where(le, &fx.guards, ctx, on);
    let nh = dot(h, n).max(N::constant(0.0));
    // The guarded normalize of a sum that may be rounding noise: a
    // vector of length <= 1 in any direction, so n.h is anywhere
    // in [0, 1] (finite, but not determined). Only guarded models
    // pay for the test.
    if fx.guards.normalize {
        let d = dot(le, le);
        let noise = (d.value() - d.bound()).at_most(c(0.0));
        return N::select(noise, nh.anywhere_in(0.0, 1.0), nh);
    }
    nh
}

/// GLSL's `reflect(-l, n)`: `I - 2.0 * dot(N, I) * N` with `I = -l`, in
/// that order of operations.
#[cfg_attr(not(debug_assertions), inline(always))]
fn reflect<N: Arith>(l: V3<N>, n: V3<N>) -> V3<N> {
    let i = v3(|k| -l[k]);
    let k = N::constant(2.0) * dot(n, i);
    v3(|c| i[c] - k * n[c])
}

/// The specular term `ks * pow(max(x, 0), shininess)`, `x` the form's
/// base (Blinn-Phong's `n.h`, Phong's `e.r`), where `on`
/// (inside the cone, past the gate), zero elsewhere.
#[cfg_attr(not(debug_assertions), inline(always))]
fn specular<N: Arith>(
    fx: &Effects,
    f: &Frame<N>,
    [n, e, l]: [V3<N>; 3],
    p: &Profile,
    ctx: &mut N::Ctx,
    t: &mut N::Terms,
    on: N::Mask,
) -> V4<N> {
    let c = N::F::splat;
    let zero = N::constant(0.0);
    let nh = match fx.form {
        SpecularForm::BlinnPhong => half_vector_term(fx, [n, e, l], ctx, on),
        SpecularForm::PhongReflect => dot(e, reflect(l, n)).max(zero),
    };
    t.set(|t| &mut t.n_dot_h, N::F::select(on, nh.value(), c(0.0)));
    let s = f.shininess;
    let pow_zero = s.value().at_most(c(1e-3)) & nh.value().at_most(c(1e-6));
    ctx.hard(on & pow_zero, hard::POW_ZERO);
    let k = if fx.guards.pow {
        let s = s.max(N::constant(1e-4));
        nh.max(N::constant(1e-6)).pow(s, p)
    } else {
        let zero_x = (nh.value() - nh.bound()).at_most(c(0.0));
        let zero_s = (s.value() - s.bound()).at_most(c(0.0));
        ctx.open(on & zero_x & zero_s, open::POW_ZERO);
        nh.pow(s, p)
    };
    let mut spec = f.ks;
    for s in &mut spec {
        *s = N::select(on, *s * k, zero);
    }
    spec
}
