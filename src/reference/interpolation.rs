//! Where a pixel centre lies in a triangle, and the bound of the device's
//! interpolation there: the barycentrics and the planes lavapipe's set-up
//! builds, per lane in a lane group.

use super::*;

/// The barycentrics of a pixel centre in one triangle, and what the bound
/// of the device's interpolation there is made of (see
/// [`Barycentrics::interpolate`]); per lane in [`lanes::F64s`].
#[derive(Debug, Clone, Copy)]
pub(super) struct Barycentrics<F = f64> {
    /// Perspective-correct barycentrics.
    pub(super) b: [F; 3],
    /// Each vertex's `1/w` over the interpolated `1/w`: a vertex value's
    /// premultiplied value, over the interpolated `1/w`, is itself times
    /// this.
    pub(super) o: [F; 3],
    /// Each vertex's barycentric plane's `a0`, `dx` and `dy`, times its
    /// `o`.
    pub(super) p0: [F; 3],
    pub(super) gx: [F; 3],
    pub(super) gy: [F; 3],
    /// `|x|` and `|y|` of the pixel centre.
    pub(super) at: [F; 2],
    /// The sums of `gx` and of `gy`: `1/w`'s gradient over `1/w`.
    pub(super) g: [F; 2],
    /// How far the device's vertices may lie from the reference's, times
    /// the sum of the pixel's `|l|`: what a value's gradient is multiplied
    /// by for the error of the device's vertex positions.
    pub(super) moved: F,
    /// The relative error of the device's vertex `1/w`, times the sum of
    /// `|b|`: what the range of the values is multiplied by for it.
    pub(super) w_eps: F,
    /// What the range of a vertex value's premultiplied values is
    /// multiplied by in the triangle-relative part of the bound.
    pub(super) local: F,
    /// The relative error of the device's `1/interp(1/w)` and its
    /// multiplication.
    pub(super) w_rel: F,
    /// The rounding of the premultiplication by `1/w` (and, where the
    /// device clipped the triangle, of its new vertices), per ULP of the
    /// vertices' values.
    pub(super) vertex_k: F,
}

impl<F: num::Real> Barycentrics<F> {
    /// The same barycentrics in another lane type.
    pub(super) fn map<G>(self, f: impl Fn(F) -> G) -> Barycentrics<G> {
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
    pub(super) fn interpolate(&self, a: [(F, F); 3]) -> (F, F) {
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
    pub(super) fn at<A: Arith<F = F>>(&self, a: [A; 3]) -> A {
        let (v, e) = self.interpolate(shade::v3(|i| (a[i].value(), a[i].bound())));
        A::approx(v, e)
    }

    /// Vector `k` of the vertices' `vs`, interpolated component by component.
    #[cfg_attr(not(debug_assertions), inline(always))]
    pub(super) fn vector<A: Arith<F = F>>(&self, vs: &[[V3<A>; 3]; 3], k: usize) -> V3<A> {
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
pub(super) struct Planes<F> {
    pub(super) inv_w: [F; 3],
    pub(super) a0: [F; 3],
    pub(super) dx: [F; 3],
    pub(super) dy: [F; 3],
    /// The window extent of the vertices: `[x min, x max, y min, y max]`.
    pub(super) extent: [F; 4],
    /// [`Tri::conditioning`].
    pub(super) cond: F,
    /// [`Barycentrics::vertex_k`].
    pub(super) vertex_k: F,
    /// The largest of the vertices' [`WindowVertex::err`] in x and y (with
    /// their snap), and in `1/w`.
    pub(super) delta: F,
    pub(super) eps_w: F,
}

impl<F: num::Real> Planes<F> {
    /// Triangle `t`'s, of the window vertices `window`, in every lane.
    #[cfg_attr(not(debug_assertions), inline(always))]
    pub(super) fn of(t: &Tri, window: &[WindowVertex]) -> Self {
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
                let v = &window[i as usize];
                m.max(v.err[0] + v.snap).max(v.err[1] + v.snap)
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
    pub(super) fn at(&self, x: F, y: F) -> Barycentrics<F> {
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
    pub(super) fn l(&self, i: usize, x: F, y: F) -> F {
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
    pub(super) fn local(&self, l: [F; 3], x: F, y: F) -> F {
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
    pub(super) fn select(m: F::Mask, a: Self, b: Self) -> Self {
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
