//! The interpolation bound against an f32 emulation of lavapipe's
//! interpolation (`lp_state_setup.c`, `lp_bld_interp.c`), on random
//! triangles anywhere in a 4096x4096 frame: slivers and large ones, and
//! values of every magnitude.

use super::raster::{self, Tri, WindowVertex};
use super::{Barycentrics, Planes};

const SIZE: u32 = 4096;

/// splitmix64: the same cases on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Log-uniform in [lo, hi].
    fn log(&mut self, lo: f64, hi: f64) -> f64 {
        (self.range(lo.ln(), hi.ln())).exp()
    }
}

/// One vertex as the vertex stage hands it on, in the reference and on the
/// device: the reference's through [`raster::window`], with its error bound
/// for a clip position whose four products sum to up to 4 times its
/// magnitude; the device's from that clip position computed in another
/// order (each component moved within its bound), through the viewport
/// with fused or unfused multiply-adds.
fn vertex(rng: &mut Rng, x: f64, y: f64, w: f64) -> (WindowVertex, Device) {
    let ndc = |v: f64| (v / f64::from(SIZE)) * 2.0 - 1.0;
    let clip = [
        (ndc(x) * w) as f32,
        (-ndc(y) * w) as f32,
        (0.5 * w) as f32,
        w as f32,
    ];
    let magnitude = clip.map(|c| f64::from(c).abs() * (1.0 + 3.0 * rng.unit()));
    let reference = WindowVertex {
        err: raster::window_error(clip, magnitude, SIZE, SIZE),
        ..raster::window(clip, SIZE, SIZE)
    };
    let moved: [f32; 4] = std::array::from_fn(|i| {
        let d = 4.0 * super::num::U * magnitude[i] * rng.range(-1.0, 1.0);
        (f64::from(clip[i]) + d) as f32
    });
    let fused = rng.unit() < 0.5;
    let inv_w = 1.0 / moved[3];
    let s = SIZE as f32;
    let viewport = |n: f32, scale: f32| {
        if fused {
            n.mul_add(scale, 0.5 * s)
        } else {
            n * scale + 0.5 * s
        }
    };
    let device = Device {
        x: viewport(moved[0] * inv_w, 0.5 * s),
        y: viewport(moved[1] * inv_w, -0.5 * s),
        inv_w,
    };
    (reference, device)
}

/// A vertex's window position and `1/w` on the device.
#[derive(Debug, Clone, Copy)]
struct Device {
    x: f32,
    y: f32,
    inv_w: f32,
}

/// A random triangle in the frame: its vertices (in the order the device
/// receives them), of any size, a third of them slivers.
fn triangle(rng: &mut Rng) -> ([WindowVertex; 3], [Device; 3]) {
    let size = rng.log(0.5, f64::from(SIZE));
    let s = f64::from(SIZE);
    let (cx, cy) = (rng.range(0.0, s), rng.range(0.0, s));
    let mut p = [(0.0, 0.0); 3];
    for q in &mut p {
        *q = (
            (cx + rng.range(-size, size)).clamp(0.0, s),
            (cy + rng.range(-size, size)).clamp(0.0, s),
        );
    }
    if rng.unit() < 1.0 / 3.0 {
        // The third vertex near the line through the first two.
        let t = rng.range(-0.5, 1.5);
        let off = rng.log(1e-4, 1.0) * if rng.unit() < 0.5 { -1.0 } else { 1.0 };
        let (dx, dy) = (p[1].0 - p[0].0, p[1].1 - p[0].1);
        let len = (dx * dx + dy * dy).sqrt().max(1e-9);
        p[2] = (
            (p[0].0 + t * dx - off * dy / len).clamp(0.0, s),
            (p[0].1 + t * dy + off * dx / len).clamp(0.0, s),
        );
    }
    // Depths from nearly constant to a 100-fold spread across the triangle.
    let w0 = rng.log(0.1, 100.0);
    let spread = rng.log(1e-3, 10.0);
    let v: [_; 3] = std::array::from_fn(|i| {
        let w = w0 * (1.0 + spread * rng.unit());
        vertex(rng, p[i].0, p[i].1, w)
    });
    (v.map(|v| v.0), v.map(|v| v.1))
}

/// Values at the three vertices: of any magnitude and sign, varying over
/// the triangle by a little (as a normal does) or by anything.
fn values(rng: &mut Rng) -> [f32; 3] {
    let m = rng.log(1e-6, 1e6) * if rng.unit() < 0.5 { -1.0 } else { 1.0 };
    let vary = rng.log(1e-6, 2.0);
    std::array::from_fn(|_| (m * (1.0 + rng.range(-vary, vary))) as f32)
}

/// lavapipe's interpolated value of `a` (perspective-correct) at pixel
/// `(px, py)`, vertex 0 first, every operation in f32; its multiply-adds
/// fused or not (LLVM's `fmuladd`, by the host CPU).
fn device(v: &[Device; 3], a: [f32; 3], px: u32, py: u32, fused: bool) -> f32 {
    let mad = |a: f32, b: f32, c: f32| if fused { a.mul_add(b, c) } else { a * b + c };
    // init_args: the position's differences, the area and its inverse.
    let (x0c, y0c) = (v[0].x - 0.5, v[0].y - 0.5);
    let (dx01, dy01) = (v[0].x - v[1].x, v[0].y - v[1].y);
    let (dx20, dy20) = (v[2].x - v[0].x, v[2].y - v[0].y);
    let e = dx01 * dy20;
    let f = dy01 * dx20;
    let ooa = 1.0 / (e - f);
    let (dx20_ooa, dy20_ooa) = (dx20 * ooa, dy20 * ooa);
    let (dx01_ooa, dy01_ooa) = (dx01 * ooa, dy01 * ooa);
    // calc_coef4: one plane, `a0` at the framebuffer origin.
    let coef = |c: [f32; 3]| {
        let da01 = c[0] - c[1];
        let da20 = c[2] - c[0];
        let dadx = da01 * dy20_ooa - da20 * dy01_ooa;
        let dady = da20 * dx01_ooa - da01 * dx20_ooa;
        let attr_v0 = dadx * x0c + dady * y0c;
        (c[0] - attr_v0, dadx, dady)
    };
    let eval = |(a0, dadx, dady): (f32, f32, f32)| {
        let (x, y) = (px as f32, py as f32);
        mad(dady, y, mad(dadx, x, a0))
    };
    // apply_perspective_corr: premultiplied by 1/w; the position's w (1/w)
    // interpolated linearly, its reciprocal a true division.
    let c = std::array::from_fn(|i| a[i] * v[i].inv_w);
    let w = eval(coef(v.map(|q| q.inv_w)));
    eval(coef(c)) * (1.0 / w)
}

/// A pixel whose centre the device covers, or none after a few tries.
fn covered(rng: &mut Rng, t: &Tri, v: &[WindowVertex; 3]) -> Option<(u32, u32)> {
    for _ in 0..16 {
        let (r, s) = (rng.unit(), rng.unit());
        let (r, s) = if r + s > 1.0 {
            (1.0 - r, 1.0 - s)
        } else {
            (r, s)
        };
        let at = |c: fn(&WindowVertex) -> f32| {
            let c = v.map(|q| f64::from(c(&q)));
            c[0] + r * (c[1] - c[0]) + s * (c[2] - c[0])
        };
        let (x, y) = (at(|q| q.x).floor(), at(|q| q.y).floor());
        if !(0.0..f64::from(SIZE)).contains(&x) || !(0.0..f64::from(SIZE)).contains(&y) {
            continue;
        }
        let (px, py) = (x as u32, y as u32);
        if t.edges(px, py).iter().all(|&e| e >= 0) {
            return Some((px, py));
        }
    }
    None
}

/// The reference's value and bound of `a` at pixel `(px, py)`, its bound
/// with no term for the rounding relative to the origin, and with none
/// for the device's vertex positions.
fn reference(
    t: &Tri,
    v: &[WindowVertex; 3],
    a: [f32; 3],
    px: u32,
    py: u32,
) -> (f64, f64, f64, f64) {
    let planes = Planes::<f64>::of(t, v);
    let bary: Barycentrics = planes.at(f64::from(px) + 0.5, f64::from(py) + 0.5);
    let vals = t.v.map(|i| (f64::from(a[i as usize]), 0.0));
    let (value, bound) = bary.interpolate(vals);
    let relative = Barycentrics {
        p0: [0.0; 3],
        at: [0.0; 2],
        w_rel: 2.0 * super::num::U,
        ..bary
    };
    let unmoved = Barycentrics {
        moved: 0.0,
        w_eps: 0.0,
        ..bary
    };
    (
        value,
        bound,
        relative.interpolate(vals).1,
        unmoved.interpolate(vals).1,
    )
}

#[test]
fn the_interpolation_bound_holds_for_lavapipe_s_f32_interpolation_anywhere_in_the_frame() {
    let mut rng = Rng(0x5eed_1e55);
    let (mut pairs, mut slivers, mut outside_relative, mut outside_unmoved) = (0u32, 0, 0, 0);
    let mut ratios = Vec::new();
    let mut worst: f64 = 0.0;
    while pairs < 100_000 {
        let (v, d) = triangle(&mut rng);
        let Some(t) = raster::setup([0, 1, 2], &v, SIZE, SIZE) else {
            continue;
        };
        if t.conditioning > 1e3 {
            slivers += 1;
        }
        for _ in 0..4 {
            let Some((px, py)) = covered(&mut rng, &t, &v) else {
                break;
            };
            let a = values(&mut rng);
            let (value, bound, relative, unmoved) = reference(&t, &v, a, px, py);
            for fused in [false, true] {
                let got = f64::from(device(&d, a, px, py, fused));
                let err = (got - value).abs();
                assert!(
                    err <= bound,
                    "pixel ({px}, {py}) of {v:?}, values {a:?} (fused: {fused}): \
                     device {got}, reference {value}, error {err:e} > bound {bound:e}"
                );
                if err > relative {
                    outside_relative += 1;
                }
                if err > unmoved {
                    outside_unmoved += 1;
                }
                worst = worst.max(err / bound);
                if err > 0.0 {
                    ratios.push(bound / err);
                }
            }
            pairs += 1;
        }
    }
    ratios.sort_by(f64::total_cmp);
    let median = ratios[ratios.len() / 2];
    eprintln!(
        "{pairs} pairs ({slivers} sliver triangles): median bound / error {median:.1}, \
         largest error / bound {worst:.3}, {outside_relative} errors beyond the \
         triangle-relative part alone, {outside_unmoved} beyond the bound without \
         the vertex positions' error"
    );
    assert!(slivers > 1000, "too few slivers: {slivers}");
    // The origin-anchored term is what lavapipe needs (its `a0` at the
    // framebuffer origin): without it the bound fails far from the origin.
    assert!(
        outside_relative > 0,
        "no error needed the origin term: the emulation does not anchor a0 at the origin"
    );
    // And the device's vertices, computed in another order than the
    // reference's, move its values by their gradient.
    assert!(outside_unmoved > 0, "no error needed the position term");
}
