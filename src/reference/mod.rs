//! The CPU reference: an f64 renderer that never reads the shader source.
//! It evaluates the lighting model the manifest declares for a program,
//! over the same mesh and the same f32 uniform values the GPU receives,
//! rasterized as lavapipe rasterizes ([`raster`]), and carries beside every
//! value a bound of the error an f32 device may make ([`num::Bounded`]).
//!
//! Work is done in bands of [`raster::BAND`] rows, so that a caller (the
//! comparison) can stream a frame of any size through a fixed amount of
//! memory, in parallel.

#[cfg(target_arch = "x86_64")]
mod avx512;
pub mod gl;
pub mod inputs;
#[cfg(test)]
mod interpolation_tests;
pub mod lanes;
pub mod num;
pub mod raster;
pub mod shade;
pub mod texture;

use glam::DVec3;

use crate::model::{LightingModel, Shading};
use crate::scene::effects::Effects;
use crate::scene::values::{SceneValues, Value};
use crate::scene::Mesh;
pub use num::{Arith, Bounded, Num, Profile};
use raster::{BandCoverage, Tri, Visible, WindowVertex, BAND};
pub use shade::Ctx;
pub use shade::{hard, Terms, Uniforms};
use shade::{Frame, ShadeFn, V3, V4};

/// Half-ULPs of a plane's magnitude at the pixel that the device's
/// rounding of `a0` (two products, a sum, a difference) and of the
/// evaluation (two multiply-adds, unfused) may cost: `|dadx x0|` and
/// `|dady y0|` twice, `|a0|` twice, `|dadx x|` twice, `|dady y|` and the
/// value once, with the vertex `(x0, y0)` moved to the pixel in the
/// triangle-relative part.
const ORIGIN_K: f64 = 5.0;

/// The relative error of the interpolated `1/w` above which a pixel is
/// flagged [`shade::hard::SLIVER`].
const SLIVER: f64 = 1e-3;

/// The barycentrics of a pixel centre in one triangle, and what the bound
/// of the device's interpolation there is made of (see
/// [`Barycentrics::interpolate`]); per lane in [`lanes::F64s`].
#[derive(Debug, Clone, Copy)]
struct Barycentrics<F = f64> {
    /// Perspective-correct barycentrics.
    b: [F; 3],
    /// Each vertex's `1/w` over the interpolated `1/w`: a vertex value's
    /// premultiplied value, over the interpolated `1/w`, is itself times
    /// this.
    o: [F; 3],
    /// Each vertex's barycentric plane's `a0`, `dx` and `dy`, times its
    /// `o`.
    p0: [F; 3],
    gx: [F; 3],
    gy: [F; 3],
    /// `|x|` and `|y|` of the pixel centre.
    at: [F; 2],
    /// The sums of `gx` and of `gy`: `1/w`'s gradient over `1/w`.
    g: [F; 2],
    /// How far the device's vertices may lie from the reference's, times
    /// the sum of the pixel's `|l|`: what a value's gradient is multiplied
    /// by for the error of the device's vertex positions.
    moved: F,
    /// The relative error of the device's vertex `1/w`, times the sum of
    /// `|b|`: what the range of the values is multiplied by for it.
    w_eps: F,
    /// What the range of a vertex value's premultiplied values is
    /// multiplied by in the triangle-relative part of the bound.
    local: F,
    /// The relative error of the device's `1/interp(1/w)` and its
    /// multiplication.
    w_rel: F,
    /// The rounding of the premultiplication by `1/w` (and, where the
    /// device clipped the triangle, of its new vertices), per ULP of the
    /// vertices' values.
    vertex_k: F,
}

impl<F: num::Real> Barycentrics<F> {
    /// The same barycentrics in another lane type.
    fn map<G>(self, f: impl Fn(F) -> G) -> Barycentrics<G> {
        let f = &f;
        Barycentrics {
            b: self.b.map(f),
            o: self.o.map(f),
            p0: self.p0.map(f),
            gx: self.gx.map(f),
            gy: self.gy.map(f),
            at: self.at.map(f),
            g: self.g.map(f),
            moved: f(self.moved),
            w_eps: f(self.w_eps),
            local: f(self.local),
            w_rel: f(self.w_rel),
            vertex_k: f(self.vertex_k),
        }
    }

    /// A vertex value (with its bound) interpolated, and the bound of the
    /// device's interpolation of it.
    ///
    /// lavapipe (`lp_state_setup.c`, `lp_bld_interp.c`) premultiplies each
    /// vertex value by its `1/w`, sets up the plane `a0 + dadx x + dady y`
    /// in f32 with `a0` at the framebuffer origin, evaluates it at the
    /// pixel with two multiply-adds and multiplies by `1/interp(1/w)`.
    /// Its error, over the interpolated `1/w`, is bounded by:
    /// - the premultiplication: one rounding of each vertex's value;
    /// - the slopes' rounding, which moves the plane about the vertex it
    ///   is anchored at, so relative to the range of the vertices' values
    ///   and to the pixel's distance from the triangle ([`Planes::at`]);
    /// - the rounding of `a0` and of the evaluation, 5 half-ULPs of the
    ///   plane's own magnitude `|a0| + |dadx x| + |dady y|` at the pixel:
    ///   what grows with the distance from the origin, with the value's
    ///   gradient, not with the triangle's size;
    /// - the same of `1/w`'s plane, and the division (`w_rel`);
    /// - the device's vertex positions, which lie within `moved` of the
    ///   reference's: the value's gradient times that;
    /// - the device's vertex `1/w`, off by `w_eps` relatively: the range
    ///   of the values times that.
    #[inline(always)]
    fn interpolate(&self, a: [(F, F); 3]) -> (F, F) {
        let (b, o) = (self.b, self.o);
        let v = b[0] * a[0].0 + b[1] * a[1].0 + b[2] * a[2].0;
        let carried = b[0].abs() * a[0].1 + b[1].abs() * a[1].1 + b[2].abs() * a[2].1;
        let c = [a[0].0 * o[0], a[1].0 * o[1], a[2].0 * o[2]];
        let range = c[0].max(c[1]).max(c[2]) + (-c[0]).max(-c[1]).max(-c[2]);
        let values = [a[0].0, a[1].0, a[2].0];
        let spread =
            values[0].max(values[1]).max(values[2]) + (-values[0]).max(-values[1]).max(-values[2]);
        let sum = |t: &[F; 3]| a[0].0 * t[0] + a[1].0 * t[1] + a[2].0 * t[2];
        let (sx, sy) = (sum(&self.gx), sum(&self.gy));
        let magnitude = sum(&self.p0).abs() + self.at[0] * sx.abs() + self.at[1] * sy.abs();
        let gradient = (sx - v * self.g[0]).abs() + (sy - v * self.g[1]).abs();
        let premultiplied =
            b[0].abs() * a[0].0.abs() + b[1].abs() * a[1].0.abs() + b[2].abs() * a[2].0.abs();
        let u = F::splat(num::U);
        let e = carried
            + u * (self.vertex_k * premultiplied
                + range * self.local
                + F::splat(ORIGIN_K) * magnitude)
            + self.moved * gradient
            + self.w_eps * spread
            + v.abs() * self.w_rel;
        (v, e)
    }
}

impl<F: num::Real> Barycentrics<F> {
    /// A vertex value of the equations interpolated, its bound the
    /// vertices' carried through and the interpolation's own.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn at<A: Arith<F = F>>(&self, a: [A; 3]) -> A {
        let (v, e) = self.interpolate(shade::v3(|i| (a[i].value(), a[i].bound())));
        A::approx(v, e)
    }

    /// Vector `k` of the vertices' `vs`, interpolated component by component.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn vector<A: Arith<F = F>>(&self, vs: &[[V3<A>; 3]; 3], k: usize) -> V3<A> {
        // (Written out: a closure here is not always inlined into the lane
        // kernel, and its call costs more than the interpolation.)
        let c = |c: usize| [vs[0][k][c], vs[1][k][c], vs[2][k][c]];
        [self.at(c(0)), self.at(c(1)), self.at(c(2))]
    }
}

/// What a triangle's barycentrics are computed from: `1/w` at its vertices,
/// its barycentric planes `a0 + dx * x + dy * y`, the extent of its
/// vertices and its set-up's conditioning; per lane in a lane group that
/// spans several triangles.
#[derive(Debug, Clone, Copy)]
struct Planes<F> {
    inv_w: [F; 3],
    a0: [F; 3],
    dx: [F; 3],
    dy: [F; 3],
    /// The window extent of the vertices: `[x min, x max, y min, y max]`.
    extent: [F; 4],
    /// [`Tri::conditioning`].
    cond: F,
    /// [`Barycentrics::vertex_k`].
    vertex_k: F,
    /// The largest of the vertices' [`WindowVertex::err`] in x and y, and
    /// in `1/w`.
    delta: F,
    eps_w: F,
}

impl<F: num::Real> Planes<F> {
    /// Triangle `t`'s, of the window vertices `window`, in every lane.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn of(t: &Tri, window: &[WindowVertex]) -> Self {
        let c = F::splat;
        Planes {
            inv_w: shade::v3(|i| c(f64::from(window[t.v[i] as usize].inv_w))),
            a0: shade::v3(|i| c(t.lambda[i].a0)),
            dx: shade::v3(|i| c(t.lambda[i].dx)),
            dy: shade::v3(|i| c(t.lambda[i].dy)),
            extent: t.extent.map(c),
            cond: c(t.conditioning),
            // Clipping's new vertices: their values and `1/w` interpolated
            // and premultiplied in f32, 4 roundings more.
            vertex_k: c(if t.clipped { 5.0 } else { 1.0 }),
            delta: c(t.v.iter().fold(0.0, |m: f64, &i| {
                let e = window[i as usize].err;
                m.max(e[0]).max(e[1])
            })),
            eps_w: c(t
                .v
                .iter()
                .fold(0.0, |m: f64, &i| m.max(window[i as usize].err[2]))),
        }
    }

    /// Perspective-correct barycentrics at the pixel centre `(x, y)`, with
    /// the terms of the bound of the device's interpolation.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn at(&self, x: F, y: F) -> Barycentrics<F> {
        // (Methods, not closures: a closure here is not always inlined
        // into the lane group's build, and is then built without its
        // vector extensions.)
        let l = [self.l(0, x, y), self.l(1, x, y), self.l(2, x, y)];
        let q = [
            l[0] * self.inv_w[0],
            l[1] * self.inv_w[1],
            l[2] * self.inv_w[2],
        ];
        let rw = F::splat(1.0) / (q[0] + q[1] + q[2]);
        let o = [self.inv_w[0] * rw, self.inv_w[1] * rw, self.inv_w[2] * rw];
        let by = |p: &[F; 3]| [p[0] * o[0], p[1] * o[1], p[2] * o[2]];
        let (p0, gx, gy) = (by(&self.a0), by(&self.dx), by(&self.dy));
        let g = [gx[0] + gx[1] + gx[2], gy[0] + gy[1] + gy[2]];
        let at = [x.abs(), y.abs()];
        let local = self.local(l, x, y);
        let u = F::splat(num::U);
        let range = o[0].max(o[1]).max(o[2]) + (-o[0]).max(-o[1]).max(-o[2]);
        let magnitude = (p0[0] + p0[1] + p0[2]).abs() + at[0] * g[0].abs() + at[1] * g[1].abs();
        let b = [q[0] * rw, q[1] * rw, q[2] * rw];
        Barycentrics {
            b,
            o,
            p0,
            gx,
            gy,
            at,
            g,
            local,
            w_rel: u * (range * local + F::splat(ORIGIN_K) * magnitude) + F::splat(2.0) * u,
            vertex_k: self.vertex_k,
            moved: self.delta * (l[0].abs() + l[1].abs() + l[2].abs()),
            w_eps: self.eps_w * (b[0].abs() + b[1].abs() + b[2].abs()),
        }
    }

    /// Barycentric plane `i` at `(x, y)`.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn l(&self, i: usize, x: F, y: F) -> F {
        self.a0[i] + self.dx[i] * x + self.dy[i] * y
    }

    /// What the range of the premultiplied vertex values is multiplied by
    /// for the triangle-relative rounding at `(x, y)`, with `l` the linear
    /// barycentrics there. The vertex a plane is anchored at is not known,
    /// so the pixel's distance from it is bounded by the vertices' extent:
    /// - the differences of the values: 2 per unit of the largest `|l|`;
    /// - the slopes (5 roundings of each product, 1 of their difference,
    ///   times the distance from the anchor; 2 vertex differences): 12 per
    ///   unit of `s`, the largest slope of a barycentric times the
    ///   distance, summed over x and y;
    /// - the area's rounding, which scales the slopes: `1 + 3 cond` of
    ///   each of 2 differences, per unit of the largest `|l|`;
    /// - the anchor's distance in `a0`'s rounding (the origin term is at
    ///   the pixel): 6 per unit of `s`.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn local(&self, l: [F; 3], x: F, y: F) -> F {
        let [x_lo, x_hi, y_lo, y_hi] = self.extent;
        // The half-pixel the device's origin sits off the centre's: 1.
        let one = F::splat(1.0);
        let ext_x = (x - x_lo).max(x_hi - x) + one;
        let ext_y = (y - y_lo).max(y_hi - y) + one;
        let big = |v: [F; 3]| v[0].abs().max(v[1].abs()).max(v[2].abs());
        let s = big(self.dx) * ext_x + big(self.dy) * ext_y;
        let lambda = big(l);
        let c = |k: f64| F::splat(k);
        lambda * (c(4.0) + c(6.0) * self.cond) + c(18.0) * s
    }

    /// `a` in the lanes of `m`, `b` elsewhere.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn select(m: F::Mask, a: Self, b: Self) -> Self {
        let s = |a: [F; 3], b: [F; 3]| shade::v3(|i| F::select(m, a[i], b[i]));
        Planes {
            inv_w: s(a.inv_w, b.inv_w),
            a0: s(a.a0, b.a0),
            dx: s(a.dx, b.dx),
            dy: s(a.dy, b.dy),
            extent: std::array::from_fn(|i| F::select(m, a.extent[i], b.extent[i])),
            cond: F::select(m, a.cond, b.cond),
            vertex_k: F::select(m, a.vertex_k, b.vertex_k),
            delta: F::select(m, a.delta, b.delta),
            eps_w: F::select(m, a.eps_w, b.eps_w),
        }
    }
}

/// The longest of a triangle's vertex normals (what a short interpolated
/// normal is measured against): a constant of the triangle, computed once
/// for the lane groups.
fn longest_normal<A: Arith>(vs: &[[V3<A>; 3]; 3]) -> A::F {
    use num::Real;
    (A::F::splat(0.0).max(length(&vs[0][0])))
        .max(length(&vs[1][0]))
        .max(length(&vs[2][0]))
}

/// A vector's length by its values.
#[cfg_attr(not(debug_assertions), inline(always))]
fn length<A: Arith>(v: &V3<A>) -> A::F {
    use num::Real;
    shade::length2(shade::values(*v)).sqrt()
}

/// The unit vectors a per-pixel (Phong) point is lit from: the vertices'
/// `[n, e, l]` interpolated at `bary` and normalised (GL 2.1 keeps `e` and
/// `l` as they are), with their hard cases in `ctx`; `longest` is
/// [`longest_normal`] of `vs`.
#[cfg_attr(not(debug_assertions), inline(always))]
fn phong_vectors<A: Arith>(
    fx: &Effects,
    vs: &[[V3<A>; 3]; 3],
    longest: A::F,
    bary: &Barycentrics<A::F>,
    ctx: &mut A::Ctx,
) -> [V3<A>; 3] {
    use num::{Real, Track};
    let (n, e, l) = (bary.vector(vs, 0), bary.vector(vs, 1), bary.vector(vs, 2));
    ctx.hard(
        length(&n).below(A::F::splat(1e-3) * longest),
        shade::hard::SHORT_NORMAL,
    );
    shade::flag_vectors(e, l, fx, ctx);
    let g = &fx.guards;
    if fx.gl.is_some() {
        [shade::unit(n, g, ctx), e, l]
    } else {
        [
            shade::unit(n, g, ctx),
            shade::unit(e, g, ctx),
            shade::unit(l, g, ctx),
        ]
    }
}

/// What a lane group is lit from: its vertices' `[n, e, l]` (per vertex)
/// and its barycentrics, with the frame's values.
struct LaneInputs<'a, L: lanes::Wide> {
    fx: &'a Effects,
    frame: &'a Frame<L>,
    profile: &'a Profile,
    vs: &'a [[V3<L>; 3]; 3],
    longest: L::F,
    bary: Barycentrics<L::F>,
}

/// A lane group's colours, what it met, and its terms.
struct LaneOutput<L: lanes::Wide> {
    colour: V4<L>,
    ctx: L::Ctx,
    terms: [Terms; lanes::LANES],
}

/// A lane group's per-pixel vectors and lighting: the equations every
/// scalar pixel runs, monomorphised for a lane type and one effect set so
/// that the whole group inlines into one function of moderate size (each
/// `flush_with!` build; debug builds keep the calls, and small stack
/// frames).
#[cfg_attr(not(debug_assertions), inline(always))]
fn light_lanes<L: lanes::Wide, const SPEC: bool, const SPOT: bool>(
    g: &LaneInputs<L>,
) -> LaneOutput<L> {
    let mut ctx = L::Ctx::default();
    let mut terms = [Terms::default(); lanes::LANES];
    let unit = phong_vectors::<L>(g.fx, g.vs, g.longest, &g.bary, &mut ctx);
    let colour =
        shade::light_point::<L, SPEC, SPOT>(g.fx, g.frame, unit, g.profile, &mut ctx, &mut terms);
    LaneOutput { colour, ctx, terms }
}

/// A lane group's set-up, kernel and write-back ([`Reference::flush_in`])
/// built for CPUs with the given vector extensions, in lane type `$lanes`.
macro_rules! flush_with {
    ($name:ident, $lanes:ty, $features:literal) => {
        /// [`Reference::flush_in`] built for CPUs with these vector
        /// extensions.
        ///
        /// # Safety
        /// The CPU must have them (checked at run time by the caller).
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        unsafe fn $name<N: Num, const SPEC: bool, const SPOT: bool>(
            r: &Reference<N>,
            frame: &Frame<$lanes>,
            group: Group<'_, N>,
        ) {
            // (A closure: it has this function's vector extensions, where
            // the function item's `Fn` shim would not.)
            r.flush_in(frame, |g| light_lanes::<$lanes, SPEC, SPOT>(g), group)
        }
    };
}

/// [`Reference::band`] built for CPUs with AVX2 (the same IEEE operations:
/// Rust never fuses a multiply and an add).
///
/// # Safety
/// The CPU must have AVX2 (checked at run time by the caller).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn band_avx2<N: Num>(r: &Reference<N>, b: usize, out: &mut Band) {
    r.band_in(b, out)
}

flush_with!(flush_avx512, avx512::Lanes, "avx512f");
flush_with!(flush_avx2, lanes::Lanes, "avx2");

/// A pending lane group and where it goes.
struct Group<'a, N> {
    vectors: &'a [[V3<N>; 3]],
    pending: &'a mut Vec<Pending>,
    out: &'a mut Band,
}

/// Why a scene cannot be evaluated.
#[derive(Debug, Clone, PartialEq)]
pub enum RefError {
    /// A triangle crosses the near or far plane (the device would clip it
    /// into new triangles; the reference refuses rather than guess).
    Clipped { triangle: usize },
    /// A triangle reaches beyond [`raster::MAX_WINDOW`] pixels from the
    /// image (its fixed-point edge functions would overflow; the device
    /// clips it at the sides, which the reference does not).
    Far { triangle: usize },
    /// A quantity the model needs is missing from the scene.
    Quantity(String),
}

impl std::fmt::Display for RefError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RefError::Clipped { triangle } => write!(
                f,
                "triangle {triangle} crosses the near or far plane; the reference does not \
                    clip: move the camera or the planes so the mesh lies between them"
            ),
            RefError::Far { triangle } => write!(
                f,
                "triangle {triangle} reaches more than {} pixels beyond the image (or is \
                    not finite there); the reference does not clip at the sides: scale the \
                    model or move the camera so the mesh lies nearer the view",
                raster::MAX_WINDOW
            ),
            RefError::Quantity(e) => write!(f, "{e}"),
        }
    }
}

/// `x` clamped to [0, 1], as exactly as a device clamps (negation and
/// `max` round nothing). An input beyond any bound (an f32 overflow) still
/// gives a value somewhere in the range.
fn unit_range<N: Num>(x: N) -> N {
    (-(-x.max(N::constant(0.0))).max(N::constant(-1.0))).inside(0.0, 1.0)
}

/// Up to four values of a Gouraud vertex (the sides of unsure branches).
#[derive(Debug, Clone, Copy)]
struct VertexColours<N> {
    n: u8,
    c: [V4<N>; 4],
    terms: Terms,
    hard: u16,
}

enum Varyings<N> {
    /// Per-vertex colours, interpolated (Gouraud) or the provoking
    /// vertex's (flat).
    Colour {
        vertices: Vec<VertexColours<N>>,
        flat: bool,
    },
    /// Normal, eye, light per vertex.
    Vectors(Vec<[V3<N>; 3]>),
}

/// One way the device may compute a pixel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Alt {
    pub value: [f64; 4],
    pub bound: [f64; 4],
    pub terms: Terms,
}

/// The reference of one pixel.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RefPixel {
    /// Some triangle may cover it.
    pub covered: bool,
    /// The clear colour may show instead (a silhouette).
    pub background_ok: bool,
    /// No triangle covers it by the rules; one may by a sub-pixel margin.
    pub likely_background: bool,
    pub edge: bool,
    /// A branch (spot cutoff, `n.l > 0`, the depth test) within its bound.
    pub ambiguous: bool,
    /// Hard-case flags ([`hard`]).
    pub hard: u16,
    /// `alts[first..first + count]` of the band; the first is the most
    /// likely value (the strict winner, every branch as f64 decides it).
    pub first: u32,
    pub count: u16,
}

/// The reference of one band of rows.
#[derive(Default)]
pub struct Band {
    pub y0: u32,
    pub rows: u32,
    pub pixels: Vec<RefPixel>,
    pub alts: Vec<Alt>,
    /// Pixels the lane path lit (the rest: the scalar path).
    pub lane_lit: u32,
    coverage: BandCoverage,
    visible: Visible,
    pending: Vec<Pending>,
}

/// A pixel waiting for its lane group: its single triangle, its centre.
#[derive(Debug, Clone, Copy)]
struct Pending {
    pixel: u32,
    tri: u32,
    x: f64,
    y: f64,
}

/// The lane path of a per-pixel model of the notes in [`Bounded`]:
/// pixels covered by a single triangle are lit [`lanes::LANES`] at a time,
/// from the frame's own vertex vectors.
struct LanePath {
    /// The lane type groups are lit in: the widest this CPU has, unless
    /// forced narrower ([`Reference::with_lane_kind`]).
    kind: LaneKind,
    frame: Frame<lanes::Lanes>,
    /// The same frame in AVX-512 lanes, where the CPU has them.
    #[cfg(target_arch = "x86_64")]
    frame512: Option<Frame<avx512::Lanes>>,
}

impl LanePath {
    fn new(frame: Frame<Bounded>) -> Self {
        LanePath {
            kind: *LaneKind::available()
                .last()
                .expect("portable lanes run anywhere"),
            frame: frame.map(lanes::Lanes::splat),
            #[cfg(target_arch = "x86_64")]
            frame512: std::arch::is_x86_feature_detected!("avx512f")
                .then(|| frame.map(<avx512::Lanes as lanes::Wide>::splat)),
        }
    }
}

/// The lane types a group of pixels can be lit in. Each computes the same
/// IEEE operations in the same order, so the choice changes the time, not
/// a bit of the result (what the frame tests assert, for every type the
/// CPU can run).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LaneKind {
    /// Lane by lane in plain Rust, built for the baseline CPU.
    Portable,
    /// The same code built for AVX2.
    Avx2,
    /// One AVX-512F instruction per step over the eight lanes.
    Avx512,
}

impl LaneKind {
    /// The lane types this CPU can run, narrowest first.
    pub fn available() -> Vec<LaneKind> {
        let mut kinds = vec![LaneKind::Portable];
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                kinds.push(LaneKind::Avx2);
            }
            if std::arch::is_x86_feature_detected!("avx512f") {
                kinds.push(LaneKind::Avx512);
            }
        }
        kinds
    }
}

impl Band {
    pub fn alts_of(&self, p: &RefPixel) -> &[Alt] {
        &self.alts[p.first as usize..p.first as usize + p.count as usize]
    }
}

/// A frame set up for evaluation: vertices transformed, triangles set up
/// and binned into bands. `N` is the number type of the equations:
/// [`Bounded`] (values with their error bound: what `check` gates on), or
/// plain `f64` / `f32` (the accuracy-versus-time study).
pub struct Reference<N: Num = Bounded> {
    pub effects: Effects,
    pub profile: Profile,
    pub width: u32,
    pub height: u32,
    pub clear: [f32; 4],
    frame: Frame<N>,
    shade: ShadeFn<N>,
    window: Vec<WindowVertex>,
    varyings: Varyings<N>,
    tris: Vec<Tri>,
    bins: Vec<Vec<u32>>,
    /// Per triangle, [`longest_normal`] of its vertices (per-pixel models).
    longest: Vec<f64>,
    /// The texture the model applies to the lit colour, if any.
    texture: Option<texture::RefTexture>,
    lanes: Option<LanePath>,
}

fn f32s(v: &Value) -> Vec<f32> {
    match v {
        Value::Scalar(x) => vec![*x as f32],
        Value::Vector(v) => v.iter().map(|x| *x as f32).collect(),
        Value::Matrix(c) => c.iter().flatten().map(|x| *x as f32).collect(),
    }
}

impl Uniforms {
    /// The uniform values by the same quantity names the packer feeds
    /// (`SceneValues::quantity`), cast to f32 as they are packed.
    pub fn of(values: &SceneValues) -> Result<Uniforms, RefError> {
        let q = |name: &str| {
            let q: crate::scene::quantity::Quantity = name.parse().map_err(RefError::Quantity)?;
            values
                .quantity(&q)
                .map(|v| f32s(&v))
                .map_err(RefError::Quantity)
        };
        let m4 = |v: Vec<f32>| -> [[f32; 4]; 4] {
            std::array::from_fn(|c| std::array::from_fn(|r| v[c * 4 + r]))
        };
        let m3 = |v: Vec<f32>| -> [[f32; 3]; 3] {
            std::array::from_fn(|c| std::array::from_fn(|r| v[c * 3 + r]))
        };
        let v4 = |v: Vec<f32>| -> [f32; 4] { std::array::from_fn(|i| v[i]) };
        let v3 = |v: Vec<f32>| -> [f32; 3] { std::array::from_fn(|i| v[i]) };
        Ok(Uniforms {
            pvm: m4(q("pvm")?),
            view_model: m4(q("view_model")?),
            view: m4(q("view")?),
            normal: m3(q("normal_matrix")?),
            light_direction: v4(q("light.direction")?),
            light_position: v4(q("light.position")?),
            spot_direction: v3(q("light.spot_direction@camera")?),
            cutoff: q("light.cutoff")?[0],
            cos_cutoff: q("light.cos_cutoff")?[0],
            diffuse: v4(q("material.diffuse")?),
            ambient: v4(q("material.ambient")?),
            specular: v4(q("material.specular")?),
            emissive: v4(q("material.emissive")?),
            shininess: q("material.shininess")?[0],
            gl: gl::GlUniforms::of(values)?,
        })
    }
}

/// Every subset of the set bits of `mask`, the empty one excluded.
fn submasks(mask: u8) -> impl Iterator<Item = u8> {
    (1..=mask).filter(move |s| s & !mask == 0)
}

/// Evaluates a lighting function and every side of its unsure branches.
fn lit_all<N: Num>(
    shade: ShadeFn<N>,
    fx: &Effects,
    f: &Frame<N>,
    v: [V3<N>; 3],
    p: &Profile,
    mut sink: impl FnMut(V4<N>, Terms),
) -> Ctx {
    let mut ctx = Ctx::default();
    let mut terms = Terms::default();
    sink(shade(fx, f, v, p, &mut ctx, &mut terms), terms);
    for s in submasks(ctx.unsure) {
        let mut alt = Ctx::with_flips(s);
        let mut t = Terms::default();
        sink(shade(fx, f, v, p, &mut alt, &mut t), t);
        // Either side may be what the device runs: its open rules count.
        ctx.open |= alt.open;
    }
    ctx
}

/// The reference of one probed point: every way the device may compute
/// it (the sides of its unsure branches, the first the most likely) and
/// what the evaluation met (hard cases, open rules).
#[derive(Debug, Clone)]
pub struct PointRef {
    /// Per alternative, the stage's output components with their bounds.
    pub alts: Vec<Vec<Bounded>>,
    pub ctx: Ctx,
}

/// What a point's stage takes: a fragment stage's raw (interpolated)
/// camera-space vectors, or a vertex stage's attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointInputs {
    Vectors {
        normal: [f32; 3],
        eye: [f32; 3],
        light: [f32; 3],
    },
    Attributes {
        position: [f32; 3],
        normal: [f32; 3],
    },
}

/// What a point's stage outputs: the lit colour, or (a Phong vertex
/// stage) the camera-space normal, eye and light vectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointOutput {
    Colour,
    Vectors,
}

/// Evaluates one point as a probe runs it: the same equations the frame
/// reference evaluates, on exact stage inputs.
pub fn evaluate_point(
    u: &Uniforms,
    fx: &Effects,
    profile: &Profile,
    inputs: PointInputs,
    output: PointOutput,
) -> PointRef {
    let input = |v: [f32; 3]| v.map(Bounded::input);
    let mut ctx = Ctx::default();
    let raw = match inputs {
        PointInputs::Vectors { normal, eye, light } => [input(normal), input(eye), input(light)],
        PointInputs::Attributes { position, normal } => {
            shade::vertex_vectors::<Bounded>(u, fx, position, normal, &mut ctx)
        }
    };
    if output == PointOutput::Vectors {
        return PointRef {
            alts: vec![raw.iter().flatten().copied().collect()],
            ctx,
        };
    }
    let g = &fx.guards;
    let n = match inputs {
        // The vertex stage has normalised its normal already.
        PointInputs::Attributes { .. } => raw[0],
        PointInputs::Vectors { .. } => shade::unit(raw[0], g, &mut ctx),
    };
    shade::flag_vectors(raw[1], raw[2], fx, &mut ctx);
    let unit = [
        n,
        shade::unit(raw[1], g, &mut ctx),
        shade::unit(raw[2], g, &mut ctx),
    ];
    let frame = Frame::<Bounded>::new(u, fx);
    let mut alts = Vec::new();
    let lit = lit_all(shade::shader(fx), fx, &frame, unit, profile, |c, _| {
        alts.push(c.to_vec())
    });
    ctx.hard |= lit.hard;
    ctx.open |= lit.open;
    ctx.unsure |= lit.unsure;
    PointRef { alts, ctx }
}

impl Reference<Bounded> {
    /// The reference `check` gates on: every value with its error bound.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: &LightingModel,
        effects: Effects,
        values: &SceneValues,
        mesh: &Mesh,
        size: (u32, u32),
        clear: [f64; 4],
        profile: Profile,
    ) -> Result<Reference, RefError> {
        Self::build(model, effects, values, mesh, size, clear, profile)
    }
}

impl<N: Num> Reference<N> {
    /// The reference in number type `N` (`Reference::<f64>::build`).
    pub fn build(
        model: &LightingModel,
        effects: Effects,
        values: &SceneValues,
        mesh: &Mesh,
        (width, height): (u32, u32),
        clear: [f64; 4],
        profile: Profile,
    ) -> Result<Reference<N>, RefError> {
        if let Some(g) = effects
            .gl
            .filter(|g| g.lights == 0 || g.lights > gl::GL_LIGHTS)
        {
            return Err(RefError::Quantity(format!(
                "the model sums {} GL lights; the reference evaluates 1 to {}",
                g.lights,
                gl::GL_LIGHTS
            )));
        }
        let u = Uniforms::of(values)?;
        let f32v = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32];
        // (Per vertex and per triangle in parallel: set-up is part of every
        // frame's cost.)
        use rayon::prelude::*;
        let window: Vec<WindowVertex> = mesh
            .positions
            .par_iter()
            .map(|p| {
                let p = f32v(*p);
                let v = [p[0], p[1], p[2], 1.0];
                let clip = shade::mat4_mul::<f32>(&u.pvm, v);
                let magnitude = std::array::from_fn(|r| {
                    (0..4)
                        .map(|i| (f64::from(u.pvm[i][r]) * f64::from(v[i])).abs())
                        .sum()
                });
                raster::WindowVertex {
                    err: raster::window_error(clip, magnitude, width, height),
                    ..raster::window(clip, width, height)
                }
            })
            .collect();
        let shade = shade::shader::<N>(&effects);
        let frame = Frame::<N>::new(&u, &effects);
        let vectors: Vec<[V3<N>; 3]> = mesh
            .positions
            .par_iter()
            .zip(&mesh.normals)
            .map(|(p, n)| {
                let mut ctx = Ctx::default();
                shade::vertex_vectors::<N>(&u, &effects, f32v(*p), f32v(*n), &mut ctx)
            })
            .collect();
        let lanes = (N::BOUNDED && model.shading == Shading::Phong && effects.gl.is_none())
            .then(|| LanePath::new(Frame::<Bounded>::new(&u, &effects)));
        let varyings = match model.shading {
            Shading::Phong => Varyings::Vectors(vectors),
            Shading::Gouraud | Shading::Flat => Varyings::Colour {
                flat: model.shading == Shading::Flat,
                vertices: vectors
                    .par_iter()
                    .map(|&[n, e, l]| {
                        let mut vctx = Ctx::default();
                        let g = &effects.guards;
                        // GL 2.1's equation takes the vector to the eye as
                        // it is (it needs the position).
                        let unit = if effects.gl.is_some() {
                            [n, e, l]
                        } else {
                            [
                                n,
                                shade::unit(e, g, &mut vctx),
                                shade::unit(l, g, &mut vctx),
                            ]
                        };
                        let mut out = VertexColours {
                            n: 0,
                            c: [[N::constant(0.0); 4]; 4],
                            terms: Terms::default(),
                            hard: 0,
                        };
                        shade::flag_vectors(e, l, &effects, &mut vctx);
                        // GL clamps the colours its lighting (or a
                        // shader's `gl_FrontColor`) gives a vertex to
                        // [0, 1] before they are interpolated (GL 2.1
                        // section 2.14.6).
                        let clamped = effects.gl.is_some();
                        let ctx = lit_all(shade, &effects, &frame, unit, &profile, |c, t| {
                            if out.n == 0 {
                                out.terms = t;
                            }
                            if (out.n as usize) < 4 {
                                out.c[out.n as usize] = if clamped { c.map(unit_range) } else { c };
                                out.n += 1;
                            }
                        });
                        out.hard = ctx.hard | vctx.hard;
                        out
                    })
                    .collect(),
            },
        };
        let outside = |v: &u32| {
            let w = &window[*v as usize];
            !(0.0..=1.0).contains(&w.z) || w.inv_w <= 0.0
        };
        // A triangle partly outside, or wholly outside but not wholly in
        // front of the eye, would be clipped: the first one is reported.
        let clipped = |t: &[u32]| match t.iter().filter(|v| outside(v)).count() {
            0 => false,
            3 => t.iter().any(|&v| window[v as usize].inv_w <= 0.0),
            _ => true,
        };
        if let Some(triangle) = mesh.indices.par_chunks_exact(3).position_first(clipped) {
            return Err(RefError::Clipped { triangle });
        }
        let far = |t: &[u32]| t.iter().any(|&v| !raster::near_enough(&window[v as usize]));
        if let Some(triangle) = mesh.indices.par_chunks_exact(3).position_first(far) {
            return Err(RefError::Far { triangle });
        }
        let mut tris: Vec<Tri> = mesh
            .indices
            .par_chunks_exact(3)
            .filter(|t| !t.iter().any(outside))
            .filter_map(|t| raster::setup([t[0], t[1], t[2]], &window, width, height))
            .collect();
        raster::link_edges(&mut tris, &window);
        raster::defer_far_side(&mut tris, &window);
        let longest = match (&varyings, &lanes) {
            // (By the vertices' values alone: `N` is `Bounded` wherever
            // there are lanes, and no copy of them is needed.)
            (Varyings::Vectors(vv), Some(_)) => tris
                .par_iter()
                .map(|t| longest_normal::<N>(&t.v.map(|v| vv[v as usize])))
                .collect(),
            _ => Vec::new(),
        };
        let bands = height.div_ceil(BAND) as usize;
        let mut bins = vec![Vec::new(); bands];
        for (i, t) in tris.iter().enumerate() {
            for bin in &mut bins[(t.y0 / BAND) as usize..=(t.y1 / BAND) as usize] {
                bin.push(i as u32);
            }
        }
        Ok(Reference {
            effects,
            profile,
            width,
            height,
            clear: clear.map(|c| c as f32),
            frame,
            shade,
            window,
            varyings,
            tris,
            bins,
            longest,
            texture: None,
            lanes,
        })
    }

    /// Applies a texture to every lit value (the model's `texture`),
    /// sampled at the mesh's texture coordinates cast to f32.
    pub fn with_texture(
        mut self,
        image: crate::scene::texture::TexImage,
        texcoords: &[DVec3],
    ) -> Self {
        let uv = texcoords.iter().map(|t| [t.x as f32, t.y as f32]).collect();
        self.texture = Some(texture::RefTexture { image, uv });
        // (Textured values are the scalar path's.)
        self.lanes = None;
        self
    }

    /// The same reference with every pixel lit by the scalar path (what the
    /// lane path must reproduce bit for bit; what it saves, in benches).
    pub fn scalar_only(mut self) -> Self {
        self.lanes = None;
        self
    }

    /// Whether pixels covered by a single triangle are lit in lane groups.
    pub fn lanes(&self) -> bool {
        self.lanes.is_some()
    }

    /// The lane type groups are lit in, where they are.
    pub fn lane_kind(&self) -> Option<LaneKind> {
        self.lanes.as_ref().map(|l| l.kind)
    }

    /// The same reference lighting its lane groups in `kind`, and
    /// rasterizing for the baseline CPU where `kind` is
    /// [`LaneKind::Portable`]; `None` where this CPU cannot run `kind`.
    /// A reference without a lane path is returned as it is.
    pub fn with_lane_kind(mut self, kind: LaneKind) -> Option<Self> {
        if !LaneKind::available().contains(&kind) {
            return None;
        }
        if let Some(l) = &mut self.lanes {
            l.kind = kind;
        }
        Some(self)
    }

    /// Evaluates every band (in parallel) and returns the number of covered
    /// pixels: the reference alone, for benchmarks.
    pub fn evaluate(&self) -> usize {
        use rayon::prelude::*;
        (0..self.bands())
            .into_par_iter()
            .map_init(Band::default, |band, b| {
                self.band(b, band);
                band.pixels.iter().filter(|p| p.covered).count()
            })
            .sum()
    }

    pub fn bands(&self) -> usize {
        self.bins.len()
    }

    pub fn triangles(&self) -> usize {
        self.tris.len()
    }

    /// Evaluates band `b` into `out` (reusing its buffers).
    pub fn band(&self, b: usize, out: &mut Band) {
        #[cfg(target_arch = "x86_64")]
        if self.lane_kind() != Some(LaneKind::Portable)
            && std::arch::is_x86_feature_detected!("avx2")
        {
            // SAFETY: the CPU has AVX2.
            return unsafe { band_avx2(self, b, out) };
        }
        self.band_in(b, out)
    }

    /// [`Self::band`], inlined into [`band_avx2`] so that the rasterizer's
    /// loops and roundings (`ceil`, `floor`: a library call each without
    /// SSE4.1) are built for the CPU's vector extensions.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn band_in(&self, b: usize, out: &mut Band) {
        out.y0 = b as u32 * BAND;
        out.rows = BAND.min(self.height - out.y0);
        out.pixels.clear();
        out.alts.clear();
        out.lane_lit = 0;
        // Room for the band at once (a pixel has one value, usually): a
        // band's buffers are new where a thread starts a run of bands, and
        // growing them was a copy each time.
        let n = (self.width * out.rows) as usize;
        out.pixels.reserve(n);
        out.alts.reserve(n);
        let mut cover = std::mem::take(&mut out.coverage);
        cover.fill(&self.tris, &self.bins[b], self.width, out.y0, out.rows);
        let mut next_extra = 0;
        let mut visible = std::mem::take(&mut out.visible);
        let mut pending = std::mem::take(&mut out.pending);
        let lanes = match (&self.lanes, &self.varyings) {
            (Some(lp), Varyings::Vectors(vv)) => Some((lp, vv.as_slice())),
            _ => None,
        };
        for row in 0..out.rows {
            let mut px = 0;
            while px < self.width {
                let pixel = (row * self.width + px) as usize;
                let run = cover.empty_run(pixel, ((row + 1) * self.width) as usize);
                if run > 0 {
                    // (Most of a frame, usually: no triangle comes near.)
                    let p = RefPixel {
                        first: out.alts.len() as u32,
                        ..RefPixel::default()
                    };
                    out.pixels.extend(std::iter::repeat_n(p, run));
                    px += run as u32;
                    continue;
                }
                let (x, y) = (f64::from(px) + 0.5, f64::from(out.y0 + row) + 0.5);
                px += 1;
                if let (Some(lanes), Some((tri, edge))) = (lanes, cover.sole(pixel, next_extra)) {
                    // `coverage` of a sole winner.
                    let p = RefPixel {
                        covered: true,
                        edge,
                        ..RefPixel::default()
                    };
                    self.queue(lanes, &mut pending, out, p, (tri, x, y));
                    continue;
                }
                cover.resolve(pixel, &mut next_extra, &mut visible);
                match (lanes, visible.accepted.as_slice()) {
                    (Some(lanes), &[tri]) => {
                        let p = Self::coverage(&visible, 0);
                        self.queue(lanes, &mut pending, out, p, (tri, x, y));
                    }
                    _ => {
                        let p = self.pixel(x, y, &visible, &mut out.alts);
                        out.pixels.push(p);
                    }
                }
            }
        }
        if let Some(lanes) = lanes {
            self.flush(lanes, &mut pending, out);
        }
        out.visible = visible;
        out.coverage = cover;
        out.pending = pending;
    }

    /// Adds pixel `p` to the band, to be lit later with its lane group
    /// (which gives it its alternatives), with its triangle and centre
    /// `(tri, x, y)`. A full group is lit at once.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn queue(
        &self,
        lanes: (&LanePath, &[[V3<N>; 3]]),
        pending: &mut Vec<Pending>,
        out: &mut Band,
        p: RefPixel,
        (tri, x, y): (u32, f64, f64),
    ) {
        pending.push(Pending {
            pixel: out.pixels.len() as u32,
            tri,
            x,
            y,
        });
        out.pixels.push(p);
        if pending.len() == lanes::LANES {
            self.flush(lanes, pending, out);
        }
    }

    /// A pixel's coverage flags, its alternatives to start at `first`.
    fn coverage(vis: &Visible, first: usize) -> RefPixel {
        let mut p = RefPixel {
            first: first as u32,
            ..RefPixel::default()
        };
        if vis.accepted.is_empty() {
            return p;
        }
        p.covered = true;
        p.likely_background = vis.winner.is_none();
        p.background_ok = vis.background || p.likely_background;
        p.edge = vis.edge;
        p.ambiguous = vis.depth_tie;
        p
    }

    fn pixel(&self, x: f64, y: f64, vis: &Visible, alts: &mut Vec<Alt>) -> RefPixel {
        let mut p = Self::coverage(vis, alts.len());
        for &t in &vis.accepted {
            let (unsure, hard) = self.shade_at(&self.tris[t as usize], x, y, alts);
            p.ambiguous |= unsure;
            p.hard |= hard;
        }
        p.count = (alts.len() - p.first as usize) as u16;
        p
    }

    /// Lights the pending pixels as one lane group (the last repeated to
    /// fill it), in the widest lanes this CPU has: the same IEEE operations
    /// in the same order whatever the width, so the results do not depend
    /// on it.
    fn flush(
        &self,
        (lp, vectors): (&LanePath, &[[V3<N>; 3]]),
        pending: &mut Vec<Pending>,
        out: &mut Band,
    ) {
        if pending.is_empty() {
            return;
        }
        let group = Group {
            vectors,
            pending,
            out,
        };
        macro_rules! variant {
            ($k:ident, $frame:expr) => {
                match (self.effects.specular, self.effects.spot) {
                    (true, true) => $k::<N, true, true>(self, $frame, group),
                    (true, false) => $k::<N, true, false>(self, $frame, group),
                    (false, true) => $k::<N, false, true>(self, $frame, group),
                    (false, false) => $k::<N, false, false>(self, $frame, group),
                }
            };
        }
        #[cfg(target_arch = "x86_64")]
        match (lp.kind, &lp.frame512) {
            (LaneKind::Avx512, Some(frame)) => {
                // SAFETY: `frame512` is only set where the CPU has AVX-512F.
                return unsafe { variant!(flush_avx512, frame) };
            }
            (LaneKind::Avx2 | LaneKind::Avx512, _)
                if std::arch::is_x86_feature_detected!("avx2") =>
            {
                // SAFETY: the CPU has AVX2.
                return unsafe { variant!(flush_avx2, &lp.frame) };
            }
            _ => {}
        }
        match (self.effects.specular, self.effects.spot) {
            (true, true) => self.flush_in(&lp.frame, light_lanes::<_, true, true>, group),
            (true, false) => self.flush_in(&lp.frame, light_lanes::<_, true, false>, group),
            (false, true) => self.flush_in(&lp.frame, light_lanes::<_, false, true>, group),
            (false, false) => self.flush_in(&lp.frame, light_lanes::<_, false, false>, group),
        }
    }

    /// [`Self::flush`] in lane type `L` with its kernel: a lane the group
    /// cannot decide (a hard case, an open rule, an unsure branch) is lit
    /// by the scalar path, its alternatives appended to the band's list.
    /// (Inlined into each `flush_with!` build, so that the group's set-up
    /// and write-back are built for its vector extensions too.)
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn flush_in<L: lanes::Wide>(
        &self,
        frame: &Frame<L>,
        kernel: impl Fn(&LaneInputs<L>) -> LaneOutput<L>,
        Group {
            vectors,
            pending,
            out,
        }: Group<'_, N>,
    ) {
        use lanes::LANES;
        let Some(last) = pending.len().checked_sub(1) else {
            return;
        };
        let at = |i: usize| pending[i.min(last)];
        // The group's triangles (a row's group spans one to three, usually),
        // each with the lanes it covers: a lane's values are its triangle's,
        // blended in.
        let mut spans: [(u32, u8); LANES] = [(0, 0); LANES];
        let mut n = 0;
        for i in 0..LANES {
            let t = at(i).tri;
            match spans[..n].iter_mut().find(|(u, _)| *u == t) {
                Some((_, m)) => *m |= 1 << i,
                None => {
                    spans[n] = (t, 1 << i);
                    n += 1;
                }
            }
        }
        let spans = &spans[..n];
        let tri = |k: usize| &self.tris[spans[k].0 as usize];
        // (In the portable lanes, which compile to vector code anywhere:
        // the same IEEE operations lane by lane as any `L`.)
        let mut planes = self.planes::<lanes::F64s>(tri(0));
        for (k, &(_, m)) in spans.iter().enumerate().skip(1) {
            planes = Planes::select(
                <lanes::Lanes as lanes::Wide>::mask(m),
                self.planes(tri(k)),
                planes,
            );
        }
        // (A loop: `from_fn` over a function pointer was a call per lane.)
        let (mut xs, mut ys) = ([0.0; LANES], [0.0; LANES]);
        for i in 0..LANES {
            let q = at(i);
            (xs[i], ys[i]) = (q.x, q.y);
        }
        let bary = planes.at(lanes::F64s(xs), lanes::F64s(ys));
        let bary = bary.map(|x| L::reals(x.0));
        // The vertices' vectors (`N` is `Bounded` here: its value and bound
        // are its own).
        let vertex = |k: usize, v: usize, j: usize, c: usize| {
            let b = vectors[tri(k).v[v] as usize][j][c];
            L::splat(Bounded::new(b.value(), b.bound()))
        };
        // (Not cleared first: 3 KiB of stores per group, each overwritten.)
        let mut slots = [[[std::mem::MaybeUninit::<L>::uninit(); 3]; 3]; 3];
        for (v, slots) in slots.iter_mut().enumerate() {
            for (j, slots) in slots.iter_mut().enumerate() {
                for (c, slot) in slots.iter_mut().enumerate() {
                    let mut x = vertex(0, v, j, c);
                    for (k, &(_, m)) in spans.iter().enumerate().skip(1) {
                        x = L::select(L::mask(m), vertex(k, v, j, c), x);
                    }
                    slot.write(x);
                }
            }
        }
        // SAFETY: every slot is written above, and `MaybeUninit<L>` has the
        // layout of `L` (so arrays of them have the same layout too).
        let vs = unsafe { &*(&slots as *const _ as *const [[V3<L>; 3]; 3]) };
        let mut longest = L::reals([self.longest[spans[0].0 as usize]; LANES]);
        for &(t, m) in spans.iter().skip(1) {
            let other = L::reals([self.longest[t as usize]; LANES]);
            longest = num::Real::select(L::mask(m), other, longest);
        }
        let w_rel = bary.w_rel;
        let LaneOutput {
            colour: c,
            ctx,
            terms,
        } = kernel(&LaneInputs {
            fx: &self.effects,
            frame,
            profile: &self.profile,
            vs,
            longest,
            bary,
        });
        // (The count of lane-lit pixels kept in a register, and room made
        // once: this loop is a store per field.)
        let mut lit = 0;
        out.alts.reserve(pending.len());
        for (i, q) in pending.iter().enumerate() {
            let sliver = L::real(&w_rel, i) > SLIVER;
            let first = out.alts.len();
            let p = &mut out.pixels[q.pixel as usize];
            p.first = first as u32;
            if L::slow(&ctx, i) || sliver {
                let t = &self.tris[q.tri as usize];
                let (unsure, hard) = self.shade_at(t, q.x, q.y, &mut out.alts);
                p.ambiguous |= unsure;
                p.hard |= hard;
                p.count = (out.alts.len() - first) as u16;
            } else {
                lit += 1;
                out.alts.push(Alt {
                    value: shade::v4(|k| c[k].lane(i).v),
                    bound: shade::v4(|k| c[k].lane(i).e),
                    terms: terms[i],
                });
                p.count = 1;
            }
        }
        out.lane_lit += lit;
        pending.clear();
    }

    /// The values of one triangle at a pixel centre, textured where the
    /// model says so; returns whether a branch was unsure and the hard
    /// cases met.
    fn shade_at(&self, t: &Tri, x: f64, y: f64, alts: &mut Vec<Alt>) -> (bool, u16) {
        let start = alts.len();
        let bary = self.barycentrics(t, x, y);
        let (unsure, hard) = self.lit_at(t, &bary, alts);
        let Some(tex) = &self.texture else {
            return (unsure, hard);
        };
        // A texture coordinate: an f32 input interpolated (its bound is
        // the interpolation's alone).
        let coord =
            |c: usize| bary.interpolate(t.v.map(|v| (f64::from(tex.uv[v as usize][c]), 0.0)));
        let mut texels = Vec::with_capacity(4);
        tex.sample(coord(0), coord(1), &mut texels);
        let lit: Vec<Alt> = alts.drain(start..).collect();
        for a in &lit {
            for t in &texels {
                let value = std::array::from_fn(|c| a.value[c] * t.value[c]);
                let bound = std::array::from_fn(|c| {
                    let (av, ae, tv, te) = (a.value[c].abs(), a.bound[c], t.value[c], t.bound[c]);
                    av * te + tv * ae + ae * te + num::U * av * tv
                });
                alts.push(Alt {
                    value,
                    bound,
                    terms: a.terms,
                });
            }
        }
        (unsure || texels.len() > 1, hard)
    }

    /// Perspective-correct barycentrics at a pixel centre, with the terms of
    /// the device's plane-evaluation rounding.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn barycentrics<F: num::Real>(&self, t: &Tri, x: F, y: F) -> Barycentrics<F> {
        self.planes(t).at(x, y)
    }

    /// What a triangle's barycentrics are computed from, in every lane.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn planes<F: num::Real>(&self, t: &Tri) -> Planes<F> {
        Planes::of(t, &self.window)
    }

    /// The lit values of one triangle at a pixel centre.
    fn lit_at(&self, t: &Tri, bary: &Barycentrics, alts: &mut Vec<Alt>) -> (bool, u16) {
        let b = bary.b;
        let sliver = if bary.w_rel > SLIVER {
            shade::hard::SLIVER
        } else {
            0
        };
        match &self.varyings {
            Varyings::Vectors(vv) => {
                let vs = t.v.map(|v| vv[v as usize]);
                let mut ctx = Ctx::default();
                let longest = longest_normal::<N>(&vs);
                let unit = phong_vectors::<N>(&self.effects, &vs, longest, bary, &mut ctx);
                let c = lit_all(
                    self.shade,
                    &self.effects,
                    &self.frame,
                    unit,
                    &self.profile,
                    |c, terms| {
                        alts.push(Alt {
                            value: c.map(N::value),
                            bound: c.map(N::bound),
                            terms,
                        })
                    },
                );
                (c.unsure != 0, ctx.hard | c.hard | sliver)
            }
            Varyings::Colour { vertices, flat } => {
                let vs = t.v.map(|v| &vertices[v as usize]);
                if *flat {
                    // The provoking vertex (Vulkan: the triangle's first,
                    // which set-up keeps first when it turns a triangle).
                    let p = vs[0];
                    for c in &p.c[..p.n as usize] {
                        alts.push(Alt {
                            value: c.map(N::value),
                            bound: c.map(N::bound),
                            terms: p.terms,
                        });
                    }
                    return (p.n > 1, sliver | p.hard);
                }
                let terms = Terms {
                    n_dot_l: (0..3).map(|i| b[i] * vs[i].terms.n_dot_l).sum(),
                    n_dot_h: (0..3).map(|i| b[i] * vs[i].terms.n_dot_h).sum(),
                    spot_dot: (0..3).map(|i| b[i] * vs[i].terms.spot_dot).sum(),
                    ..vs[0].terms
                };
                for i0 in 0..vs[0].n as usize {
                    for i1 in 0..vs[1].n as usize {
                        for i2 in 0..vs[2].n as usize {
                            let c: [N; 4] = std::array::from_fn(|ch| {
                                bary.at([vs[0].c[i0][ch], vs[1].c[i1][ch], vs[2].c[i2][ch]])
                            });
                            alts.push(Alt {
                                value: c.map(N::value),
                                bound: c.map(N::bound),
                                terms,
                            });
                        }
                    }
                }
                let unsure = vs.iter().any(|v| v.n > 1);
                (unsure, vs.iter().fold(sliver, |h, v| h | v.hard))
            }
        }
    }
}
