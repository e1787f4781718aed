//! Rasterization as lavapipe does it (docs/precision.md, "Rasterization on
//! lavapipe"): window positions from the f32 clip positions (`1/w` as a true
//! divide, `ndc * scale + trans`, wgpu's negative viewport height), snapped
//! to 8 sub-pixel bits with round-half-even, integer edge functions with the
//! top-left rule, one sample at the pixel centre, depth `Less` in draw order,
//! no culling. Interpolation planes come from the unsnapped positions.
//!
//! Where the device may legitimately differ, the rasterizer keeps every
//! triangle that may be visible at a pixel: those within [`EDGE_MARGIN`]
//! sub-pixel units of an edge (clipping at the viewport moves vertices by
//! up to a unit; dEQP's verifier uses about 3), and those whose depth lies
//! within the interpolation error of the front one.

mod coverage;
pub use coverage::{BandCoverage, Visible, NONE};

/// Sub-pixel bits of lavapipe (`subPixelPrecisionBits`).
pub const SUBPIXEL: f32 = 256.0;
/// Sub-pixel units around an edge where coverage may differ.
pub const EDGE_MARGIN: f64 = 3.0;
/// Half-ULP multiples in the error of a plane equation `a0 + dadx*x + dady*y`
/// relative to `|a0| + |dadx x| + |dady y|`: setup rounds each coefficient
/// about three times (two products, a difference, the scale by 1/area) and
/// evaluation adds two multiply-adds (four roundings), so 8 half-ULPs.
pub const PLANE_K: f64 = 8.0;
/// Rows per band: the unit of parallel work and of streaming.
pub const BAND: u32 = 16;

/// A vertex after the vertex stage's position: window coordinates (f32 as
/// the device computes them) and its snapped fixed-point position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowVertex {
    pub x: f32,
    pub y: f32,
    pub z: f32,
    pub inv_w: f32,
    pub fx: i64,
    pub fy: i64,
    /// How far the device's window `x` and `y` may lie from these, and
    /// its `1/w` relatively ([`window_error`]).
    pub err: [f64; 3],
    /// How far, in pixels, the position the device rasterizes and
    /// interpolates from may lie from `x` and `y` beyond `err`: half a
    /// step of a device that snaps to fewer sub-pixel bits and takes its
    /// planes from the snapped position ([`super::Profile::window_snap`]).
    pub snap: f64,
}

/// How far beyond the image, in pixels, a vertex may lie for the set-up
/// to be exact: a snapped coordinate is below 2^29 sub-pixel units, so an
/// edge function's products stay below 2^60 in i64.
pub const MAX_WINDOW: f32 = (1 << 20) as f32;

/// Whether a window position is finite and within [`MAX_WINDOW`] pixels
/// of the image (the set-up's integer arithmetic cannot overflow).
pub fn near_enough(w: &WindowVertex) -> bool {
    let within = |v: f32| v.is_finite() && v.abs() <= MAX_WINDOW + (16 << 10) as f32;
    within(w.x) && within(w.y)
}

/// How far the device's window position (`x`, `y`) and `1/w` (relative)
/// may lie from [`window`]'s of `clip`, where the device computed the clip
/// position from the same f32 inputs in another order or with fused
/// multiply-adds: `magnitude` is, per clip component, the sum of the
/// magnitudes of its four products. Each of the two 4-term sums is within
/// 4 half-ULPs of that sum; each later operation rounds its own result on
/// both sides: `1/w` and `x/w` (2 each), the viewport's product (2, or
/// none where fused) and sum (2).
pub fn window_error(clip: [f32; 4], magnitude: [f64; 4], width: u32, height: u32) -> [f64; 3] {
    use super::num::U;
    window_error_of(clip, magnitude.map(|m| 8.0 * U * m), width, height)
}

/// [`window_error`] where the device's clip position may lie within `d`
/// of `clip`, per component (a position some other evaluation bounded).
pub fn window_error_of(clip: [f32; 4], d: [f64; 4], width: u32, height: u32) -> [f64; 3] {
    use super::num::U;
    let c = clip.map(f64::from);
    let w = c[3].abs();
    let axis = |i: usize, size: u32| {
        let half = 0.5 * f64::from(size);
        let ndc = (c[i] / w).abs();
        let window = (ndc + 1.0) * half;
        half * ((d[i] + ndc * d[3]) / w + 6.0 * U * ndc) + 2.0 * U * window
    };
    [axis(0, width), axis(1, height), d[3] / w + 4.0 * U]
}

/// The viewport transform of one clip position, as lavapipe computes it.
pub fn window(clip: [f32; 4], width: u32, height: u32) -> WindowVertex {
    let inv_w = 1.0 / clip[3];
    let (w, h) = (width as f32, height as f32);
    // wgpu's Vulkan backend: y = h, height = -h, so row 0 is the top.
    let x = (clip[0] * inv_w) * (0.5 * w) + 0.5 * w;
    let y = (clip[1] * inv_w) * (-0.5 * h) + 0.5 * h;
    let z = clip[2] * inv_w;
    let snap = |v: f32| ((v - 0.5) * SUBPIXEL).round_ties_even() as i64;
    WindowVertex {
        x,
        y,
        z,
        inv_w,
        fx: snap(x),
        fy: snap(y),
        err: [0.0; 3],
        snap: 0.0,
    }
}

/// A plane `a0 + dx * x + dy * y` over window coordinates.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Plane {
    pub a0: f64,
    pub dx: f64,
    pub dy: f64,
}

impl Plane {
    pub fn at(&self, x: f64, y: f64) -> f64 {
        self.a0 + self.dx * x + self.dy * y
    }

    /// `|a0| + |dadx x| + |dady y|`: the magnitude the f32 evaluation's
    /// rounding is relative to.
    pub fn magnitude(&self, x: f64, y: f64) -> f64 {
        self.a0.abs() + (self.dx * x).abs() + (self.dy * y).abs()
    }
}

/// One triangle, set up: oriented so that inside is `E >= 0`.
#[derive(Debug, Clone)]
pub struct Tri {
    /// Vertex indices in the oriented order.
    pub v: [u32; 3],
    /// Edge k runs from `v[k]` to `v[(k + 1) % 3]`: `E = a*X + b*Y + c`.
    pub a: [i64; 3],
    pub b: [i64; 3],
    pub c: [i64; 3],
    pub topleft: [bool; 3],
    pub len: [f64; 3],
    /// No neighbour across the edge on its other side: a silhouette or a
    /// border, where the background may show through.
    pub open: [bool; 3],
    /// Screen-space barycentric planes of the three vertices.
    pub lambda: [Plane; 3],
    pub z: Plane,
    /// Interpolated `1/w`.
    pub w: Plane,
    /// The window extent of the unsnapped vertices:
    /// `[x min, x max, y min, y max]`.
    pub extent: [f64; 4],
    /// How much the rounding of the device's set-up area is magnified:
    /// `(|e| + |f|) / |e - f|` of its two products, the largest over the
    /// vertex it may start from.
    pub conditioning: f64,
    /// A vertex lies outside the viewport: the device clips the triangle
    /// at the sides, and interpolates the new vertices' values in f32.
    pub clipped: bool,
    /// Its vertices were turned to orient it (clockwise on the screen).
    pub flipped: bool,
    /// Drawn after the rest of its bin ([`defer_far_side`]).
    pub deferred: bool,
    /// Sub-pixel units around an edge where coverage may differ:
    /// [`EDGE_MARGIN`] and the vertices' [`WindowVertex::snap`].
    pub margin: f64,
    /// The vertices' snap may turn the triangle's orientation on the
    /// device, or flatten it (`facing_may_turn`).
    pub unsure_facing: bool,
    /// How far the depth of a plane through vertices each moved by up to
    /// their snap in x and y may lie from `z`, per unit of
    /// `sum |lambda|` at the point: to first order the plane moves as if
    /// the point moved by `-sum lambda_i d_i`, so by `(|dz/dx| + |dz/dy|)
    /// snap` per unit. 0 without a snap.
    pub z_snap: f64,
    /// Pixel bounds, inclusive, expanded by the margin.
    pub x0: u32,
    pub x1: u32,
    pub y0: u32,
    pub y1: u32,
}

/// The bound of the device's depth at a point where the plane's
/// [`Plane::magnitude`] is `magnitude`.
#[cfg_attr(not(debug_assertions), inline(always))]
fn z_err(magnitude: f64) -> f64 {
    PLANE_K * super::num::U * magnitude
}

impl Tri {
    /// The depth at `(x, y)` and its error bound (the device's plane
    /// evaluation rounds about `PLANE_K` times; a plane from snapped
    /// vertices moves by [`Tri::z_snap`] per unit of `sum |lambda|`).
    #[cfg_attr(not(debug_assertions), inline(always))]
    pub fn depth(&self, x: f64, y: f64) -> (f64, f64) {
        let mut err = z_err(self.z.magnitude(x, y));
        if self.z_snap > 0.0 {
            let l = self.lambda.map(|p| p.at(x, y).abs());
            err += self.z_snap * (l[0] + l[1] + l[2]);
        }
        (self.z.at(x, y), err)
    }

    /// Edge function values at pixel `(px, py)` (its centre, in fixed point).
    #[cfg_attr(not(debug_assertions), inline(always))]
    pub fn edges(&self, px: u32, py: u32) -> [i64; 3] {
        let (x, y) = (i64::from(px) << 8, i64::from(py) << 8);
        std::array::from_fn(|k| self.a[k] * x + self.b[k] * y + self.c[k])
    }
}

impl Tri {
    /// The pixels of row `py` (within the bounds) where no edge function
    /// is below `-thr` (exactly those, or a pixel more at an end: the
    /// caller tests each pixel), or `None` where there is none: the rows of
    /// a triangle are walked from span to span, not across the whole
    /// bounding box.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn span(&self, py: u32, thr: &[f64; 3]) -> Option<(u32, u32)> {
        let (mut lo, mut hi) = (i64::from(self.x0), i64::from(self.x1));
        let y = i64::from(py) << 8;
        for (k, thr) in thr.iter().enumerate() {
            // E = slope * px + base, integer; E >= -thr iff E >= least,
            // iff px >= (least - base) / slope for a rising E (<= for a
            // falling one). The quotient in f64 (an integer division per
            // edge and row costs more than the row's pixels): rounding is
            // monotonic, so where both operands convert exactly (below
            // 2^53) `ceil` of the rounded quotient is at most the exact
            // one's and `floor` at least; elsewhere a pixel of margin covers
            // the conversions (a relative 2^-52 of a quotient that matters
            // only within the image).
            let (slope, base) = (self.a[k] << 8, self.b[k] * y + self.c[k]);
            let least = (-thr).ceil() as i64;
            let exact = |v: i64| v.unsigned_abs() <= 1 << 53;
            let m = i64::from(!(exact(least - base) && exact(slope)));
            let q = (least - base) as f64 / slope as f64;
            match slope.signum() {
                1 => lo = lo.max(q.ceil() as i64 - m),
                -1 => hi = hi.min(q.floor() as i64 + m),
                _ if base < least => return None,
                _ => {}
            }
        }
        (lo <= hi).then_some((lo as u32, hi as u32))
    }

    /// The pixels `a..b` of row `py` within `lo..=hi` where every edge
    /// function is at least `inner`: exactly those (the span's bounds
    /// may take in a pixel more at an end; each end is tested and moved
    /// in). Empty as `hi + 1..hi + 1`.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn interior(&self, py: u32, inner: &[i64; 3], lo: u32, hi: u32) -> (u32, u32) {
        let none = (hi + 1, hi + 1);
        let Some((a, b)) = self.span(py, &inner.map(|n| -(n as f64))) else {
            return none;
        };
        let inside = |px: u32| {
            let e = self.edges(px, py);
            (0..3).all(|k| e[k] >= inner[k])
        };
        let (mut a, mut b) = (i64::from(a.max(lo)), i64::from(b.min(hi)));
        while a <= b && !inside(a as u32) {
            a += 1;
        }
        while b >= a && !inside(b as u32) {
            b -= 1;
        }
        if a > b {
            return none;
        }
        (a as u32, b as u32 + 1)
    }
}

/// Sets up a triangle; `None` when it has zero area in fixed point or lies
/// outside the image.
pub fn setup(idx: [u32; 3], w: &[WindowVertex], width: u32, height: u32) -> Option<Tri> {
    let p = idx.map(|i| w[i as usize]);
    let e = |i: usize, j: usize, x: i64, y: i64| {
        (p[j].fx - p[i].fx) * (y - p[i].fy) - (p[j].fy - p[i].fy) * (x - p[i].fx)
    };
    let area = e(0, 1, p[2].fx, p[2].fy);
    if area == 0 {
        return None;
    }
    let (v, p) = if area > 0 {
        (idx, p)
    } else {
        ([idx[0], idx[2], idx[1]], [p[0], p[2], p[1]])
    };
    let mut a = [0; 3];
    let mut b = [0; 3];
    let mut c = [0; 3];
    let mut topleft = [false; 3];
    let mut len = [0.0; 3];
    for k in 0..3 {
        let (i, j) = (k, (k + 1) % 3);
        let (dx, dy) = (p[j].fx - p[i].fx, p[j].fy - p[i].fy);
        // E(X, Y) = dx * (Y - yi) - dy * (X - xi)
        a[k] = -dy;
        b[k] = dx;
        c[k] = dy * p[i].fx - dx * p[i].fy;
        // y down, inside on the left of i -> j: a top edge runs right
        // (dy == 0, dx > 0), a left edge runs up the screen (dy < 0).
        topleft[k] = dy < 0 || (dy == 0 && dx > 0);
        len[k] = ((dx * dx + dy * dy) as f64).sqrt();
    }
    // The device's edges lie within its snap of these, besides the margin.
    let snap = p[0].snap.max(p[1].snap).max(p[2].snap);
    let margin = EDGE_MARGIN + f64::from(SUBPIXEL) * snap;
    let m = margin / f64::from(SUBPIXEL);
    let xs = p.map(|q| q.fx as f64 / f64::from(SUBPIXEL));
    let ys = p.map(|q| q.fy as f64 / f64::from(SUBPIXEL));
    let lo = |v: [f64; 3]| (v[0].min(v[1]).min(v[2]) - m).floor().max(0.0);
    let hi = |v: [f64; 3], n: u32| {
        (v[0].max(v[1]).max(v[2]) + m)
            .ceil()
            .min(f64::from(n) - 1.0)
    };
    let (x0, x1, y0, y1) = (lo(xs), hi(xs, width), lo(ys), hi(ys, height));
    if x0 > x1 || y0 > y1 {
        return None;
    }
    let lambda = barycentric_planes(&p);
    let plane = |vals: [f64; 3]| combine(&lambda, vals);
    let z = plane(p.map(|q| f64::from(q.z)));
    let (wx, wy) = (p.map(|q| f64::from(q.x)), p.map(|q| f64::from(q.y)));
    let min = |v: [f64; 3]| v[0].min(v[1]).min(v[2]);
    let max = |v: [f64; 3]| v[0].max(v[1]).max(v[2]);
    let extent = [min(wx), max(wx), min(wy), max(wy)];
    let clipped = extent[0] < 0.0
        || extent[2] < 0.0
        || extent[1] > f64::from(width)
        || extent[3] > f64::from(height);
    Some(Tri {
        v,
        a,
        b,
        c,
        topleft,
        len,
        open: [true; 3],
        flipped: area < 0,
        deferred: false,
        lambda,
        z,
        z_snap: (z.dx.abs() + z.dy.abs()) * snap,
        w: plane(p.map(|q| f64::from(q.inv_w))),
        extent,
        conditioning: conditioning(wx, wy),
        clipped,
        margin,
        unsure_facing: facing_may_turn(area, &len, snap),
        x0: x0 as u32,
        x1: x1 as u32,
        y0: y0 as u32,
        y1: y1 as u32,
    })
}

/// Whether moving each vertex by up to `snap` pixels in x and y (and the
/// half sub-pixel unit of this snapping) may turn a triangle of doubled
/// area `area` (sub-pixel units squared) and edge lengths `len` or flatten
/// it. With `e1`, `e2` two edges from a vertex and `D1`, `D2` the moves
/// of their far ends relative to it (each at most `2 sqrt(2) d` long),
/// the area changes by `e1 x D2 + D1 x e2 + D1 x D2`: at most
/// `2 sqrt(2) d (|e1| + |e2|) + 8 d^2`, and `|e1| + |e2|` is below the
/// perimeter. Never, without a snap.
fn facing_may_turn(area: i64, len: &[f64; 3], snap: f64) -> bool {
    if snap <= 0.0 {
        return false;
    }
    let d = f64::from(SUBPIXEL) * snap + 0.5;
    let perimeter = len[0] + len[1] + len[2];
    (area.abs() as f64) <= 2.0 * std::f64::consts::SQRT_2 * d * perimeter + 8.0 * d * d
}

/// Marks the triangles of one orientation to be drawn after the rest of
/// their bin: the side whose vertices lie farther on average (of a closed
/// mesh, the back faces), which then mostly land behind what already
/// surely covers and cost a depth comparison per pixel. The first pass
/// gives the same result in any order (its winner is the least
/// `(z, triangle)`, the rest are sets) as long as no depth is NaN; with a
/// non-finite depth plane nothing is deferred.
pub fn defer_far_side(tris: &mut [Tri], w: &[WindowVertex]) {
    let finite = |t: &Tri| [t.z.a0, t.z.dx, t.z.dy].iter().all(|v| v.is_finite());
    if !tris.iter().all(finite) {
        return;
    }
    // Per orientation: the sum of the vertices' depths, and the triangles.
    let mut sum = [(0.0, 0u32); 2];
    for t in tris.iter() {
        let s = &mut sum[usize::from(t.flipped)];
        s.0 += t.v.iter().map(|&v| f64::from(w[v as usize].z)).sum::<f64>();
        s.1 += 1;
    }
    let mean = sum.map(|(z, n)| z / f64::from(3 * n.max(1)));
    let far = mean[1] > mean[0];
    for t in tris.iter_mut() {
        t.deferred = t.flipped == far;
    }
}

/// [`Tri::conditioning`] of the window positions `x`, `y`.
fn conditioning(x: [f64; 3], y: [f64; 3]) -> f64 {
    (0..3)
        .map(|i| {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let e = (x[i] - x[j]) * (y[k] - y[i]);
            let f = (x[k] - x[i]) * (y[i] - y[j]);
            (e.abs() + f.abs()) / (e - f).abs()
        })
        .fold(0.0, f64::max)
}

/// The planes of the three screen-space barycentrics, from the unsnapped
/// window positions.
fn barycentric_planes(p: &[WindowVertex; 3]) -> [Plane; 3] {
    let (x, y) = (p.map(|q| f64::from(q.x)), p.map(|q| f64::from(q.y)));
    let area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    std::array::from_fn(|i| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        // lambda_i = ((x_k - x_j)(Y - y_j) - (y_k - y_j)(X - x_j)) / area
        // with the sign that makes lambda_i(vertex i) = 1.
        let dx = -(y[k] - y[j]) / area;
        let dy = (x[k] - x[j]) / area;
        let a0 = -(dx * x[j] + dy * y[j]);
        Plane { a0, dx, dy }
    })
}

/// The plane of a per-vertex value.
pub fn combine(lambda: &[Plane; 3], v: [f64; 3]) -> Plane {
    Plane {
        a0: lambda.iter().zip(v).map(|(l, v)| l.a0 * v).sum(),
        dx: lambda.iter().zip(v).map(|(l, v)| l.dx * v).sum(),
        dy: lambda.iter().zip(v).map(|(l, v)| l.dy * v).sum(),
    }
}

/// Marks the edges that have a neighbour across them on their other side
/// (by snapped endpoint positions, so patch borders with duplicated
/// vertices count as shared).
pub fn link_edges(tris: &mut [Tri], w: &[WindowVertex]) {
    // Vertices numbered by snapped position (equal positions, one number).
    let mut order: Vec<u32> = (0..w.len() as u32).collect();
    order.sort_unstable_by_key(|&i| (w[i as usize].fx, w[i as usize].fy));
    let mut id = vec![0u32; w.len()];
    let mut n = 0;
    for (k, &i) in order.iter().enumerate() {
        let at = |i: u32| (w[i as usize].fx, w[i as usize].fy);
        if k > 0 && at(i) != at(order[k - 1]) {
            n += 1;
        }
        id[i as usize] = n;
    }
    let ends = |t: &Tri, k: usize| (id[t.v[k] as usize], id[t.v[(k + 1) % 3] as usize]);
    // Every edge listed at its smaller endpoint (a counting sort): the
    // other endpoint, where it runs from, its triangle and edge.
    let mut start = vec![0u32; n as usize + 3];
    for t in tris.iter() {
        for k in 0..3 {
            let (a, b) = ends(t, k);
            start[a.min(b) as usize + 2] += 1;
        }
    }
    for i in 2..start.len() {
        start[i] += start[i - 1];
    }
    let mut edges = vec![(0u32, 0u32, 0u32); tris.len() * 3];
    for (ti, t) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = ends(t, k);
            let slot = &mut start[a.min(b) as usize + 1];
            edges[*slot as usize] = (a.max(b), a, ti as u32);
            *slot += 1;
        }
    }
    // The side of the edge a triangle's third vertex lies on (all
    // triangles are oriented, so a neighbour across the edge runs it the
    // other way).
    // A triangle whose orientation the device's snap may turn runs its
    // edges either way there: none of them is surely shared.
    let unsure: Vec<bool> = tris.iter().map(|t| t.unsure_facing).collect();
    for (ti, t) in tris.iter_mut().enumerate() {
        t.open = std::array::from_fn(|k| {
            let (a, b) = ends(t, k);
            let lo = a.min(b) as usize;
            let at = &edges[start[lo] as usize..start[lo + 1] as usize];
            unsure[ti]
                || !at.iter().any(|&(hi, from, tj)| {
                    hi == a.max(b) && tj != ti as u32 && from != a && !unsure[tj as usize]
                })
        });
    }
}

#[cfg(test)]
mod tests;
