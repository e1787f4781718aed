//! The lighting equations of the notes, written once over [`Num`]: the
//! vertex stage (transforms, per-vertex lighting for Gouraud programs, the
//! camera-space vectors for Phong programs) and the lighting of one point.
//! Only the effects of the scene's [`Effects`] are evaluated: the expensive
//! terms (specular, spot) are const parameters, so a scene without them runs
//! code that does not contain them (as Mesa specialises its fixed-function
//! shaders on a state key).

use super::num::{Cond, Num, Profile};
use crate::corpus::{AlphaOut, Ambient, CutoffTest, LightKind, SpecularGate};
use crate::scene::effects::{Effects, Guards};

pub type V3<N> = [N; 3];
pub type V4<N> = [N; 4];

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
        match c {
            Cond::Sure(b) => b,
            Cond::Unsure(b) => {
                self.unsure |= 1 << id;
                b ^ (self.flips >> id & 1 == 1)
            }
        }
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

pub fn dot<N: Num>(a: V3<N>, b: V3<N>) -> N {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn add<N: Num>(a: V3<N>, b: V3<N>) -> V3<N> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `x * (1 / sqrt(dot(x, x)))`, as lavapipe computes it.
pub fn normalize<N: Num>(x: V3<N>) -> V3<N> {
    let k = dot(x, x).inversesqrt();
    [x[0] * k, x[1] * k, x[2] * k]
}

fn abs<N: Num>(x: N) -> N {
    x.max(-x)
}

fn min<N: Num>(a: N, b: N) -> N {
    -(-a).max(-b)
}

/// The guarded normalize ([`crate::corpus::Guard::SafeNormalize`]):
/// scaled by its largest component first, so `dot` neither overflows nor
/// underflows, and 0 for a zero vector.
pub fn safe_normalize<N: Num>(x: V3<N>) -> V3<N> {
    let m = abs(x[0])
        .max(abs(x[1]))
        .max(abs(x[2]).max(N::constant(1e-30)));
    let y = [x[0] / m, x[1] / m, x[2] / m];
    let k = dot(y, y).max(N::constant(1e-20)).inversesqrt();
    [y[0] * k, y[1] * k, y[2] * k]
}

/// `normalize(x)` as the shader writes it: the plain form (open where the
/// length may be 0) or the guarded one.
pub fn unit<N: Num>(x: V3<N>, g: &Guards, ctx: &mut Ctx) -> V3<N> {
    if g.normalize {
        return safe_normalize(x);
    }
    let d = dot(x, x);
    if d.value() > f64::from(f32::MAX) {
        ctx.hard |= hard::OVERFLOW;
    } else if d.value() - d.bound() <= 0.0 && d.bound().is_finite() {
        // (An unbounded length is an earlier failure's consequence.)
        ctx.open |= open::NORMALIZE_ZERO;
    }
    let k = d.inversesqrt();
    [x[0] * k, x[1] * k, x[2] * k]
}

fn length2(x: [f64; 3]) -> f64 {
    x[0] * x[0] + x[1] * x[1] + x[2] * x[2]
}

fn values<N: Num>(x: V3<N>) -> [f64; 3] {
    x.map(N::value)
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
pub fn flag_vectors<N: Num>(eye: V3<N>, light: V3<N>, fx: &Effects, ctx: &mut Ctx) {
    let (e2, l2) = (length2(values(eye)), length2(values(light)));
    if l2.sqrt() > 1e19 {
        ctx.hard |= hard::FAR_LIGHT;
    }
    if fx.light != LightKind::Directional && l2.sqrt() < 1e-3 * e2.sqrt() {
        ctx.hard |= hard::LIGHT_AT_SURFACE;
    }
    if e2.sqrt() < 1e-6 || l2 == 0.0 {
        ctx.hard |= hard::SHORT_VECTOR;
    }
}

/// The signature of a specialised lighting function.
pub type ShadeFn<N> = fn(&Effects, &Frame<N>, [V3<N>; 3], &Profile, &mut Ctx, &mut Terms) -> V4<N>;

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
/// inside a spot's cone.
fn light_point<N: Num, const SPEC: bool, const SPOT: bool>(
    fx: &Effects,
    f: &Frame<N>,
    [n, e, l]: [V3<N>; 3],
    p: &Profile,
    ctx: &mut Ctx,
    t: &mut Terms,
) -> V4<N> {
    let zero = N::constant(0.0);
    let inside = if SPOT {
        let d = dot(f.spot_axis, l);
        t.spot_dot = d.value();
        let eps = f64::from(f32::EPSILON);
        if fx.cutoff == CutoffTest::Angle && 1.0 - d.value().abs() < 4.0 * eps {
            ctx.hard |= hard::SPOT_CENTRE;
        }
        let c = match fx.cutoff {
            CutoffTest::Angle => {
                let d = if fx.guards.acos {
                    min(d.max(N::constant(-1.0)), N::constant(1.0))
                } else {
                    if d.value().abs() + d.bound() >= 1.0 && d.bound().is_finite() {
                        ctx.open |= open::ACOS_DOMAIN;
                    }
                    d
                };
                f.cutoff.gt(d.acos(p))
            }
            CutoffTest::Cosine => d.gt(f.cutoff),
        };
        ctx.branch(BRANCH_SPOT, c)
    } else {
        true
    };
    t.inside_cone = inside;
    let nl = dot(n, l);
    t.n_dot_l = nl.value();
    let i = if inside { nl.max(zero) } else { zero };
    let mut spec = [zero; 4];
    if SPEC && inside {
        let gate = match fx.gate {
            SpecularGate::Diffuse => ctx.branch(BRANCH_GATE, i.gt(zero)),
            SpecularGate::None => true,
        };
        if gate {
            let le = add(l, e);
            if length2(values(le)).sqrt() < 1e-3 {
                ctx.hard |= hard::HALF_VECTOR;
            }
            let h = unit(le, &fx.guards, ctx);
            let mut nh = dot(h, n).max(zero);
            // The guarded normalize of a sum that may be rounding noise: a
            // vector of length <= 1 in any direction, so n.h is anywhere
            // in [0, 1] (finite, but not determined). Only guarded models
            // pay for the test.
            if fx.guards.normalize {
                let d = dot(le, le);
                if d.value() - d.bound() <= 0.0 {
                    nh = nh.anywhere_in(0.0, 1.0);
                }
            }
            t.n_dot_h = nh.value();
            if f.shininess.value() <= 1e-3 && nh.value() <= 1e-6 {
                ctx.hard |= hard::POW_ZERO;
            }
            let k = if fx.guards.pow {
                let s = f.shininess.max(N::constant(1e-4));
                nh.max(N::constant(1e-6)).pow(s, p)
            } else {
                if nh.value() - nh.bound() <= 0.0
                    && f.shininess.value() - f.shininess.bound() <= 0.0
                {
                    ctx.open |= open::POW_ZERO;
                }
                nh.pow(f.shininess, p)
            };
            spec = f.ks.map(|s| s * k);
        }
    }
    let lit = |c: usize| {
        let d = if fx.diffuse { i * f.kd[c] } else { zero };
        if SPEC {
            d + spec[c]
        } else {
            d
        }
    };
    let mut out: V4<N> = std::array::from_fn(|c| match fx.ambient {
        Ambient::None => lit(c),
        Ambient::Additive => lit(c) + f.ka[c],
        Ambient::Floor => lit(c).max(f.ka[c]),
        Ambient::ScaledAdditive { factor } => {
            let d = (i + N::constant(factor)) * f.kd[c];
            if SPEC {
                d + spec[c]
            } else {
                d
            }
        }
        Ambient::ScaledFloor { factor } => lit(c).max(N::constant(factor) * f.kd[c]),
    });
    t.ambient_used = fx.ambient != Ambient::None;
    if fx.emissive {
        out = std::array::from_fn(|c| out[c] + f.ke[c]);
    }
    if fx.alpha == AlphaOut::One {
        out[3] = N::constant(1.0);
    }
    out
}
