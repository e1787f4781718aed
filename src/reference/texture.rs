//! Texture sampling as Vulkan defines it (specification, "Texel
//! Coordinate Transformation" and "Texel Filtering"), for one mip level:
//! the unnormalised coordinate `u * width`, nearest (`floor`) or linear
//! (the four texels around `u * width - 0.5`, bilinear weights), wrapped by
//! the address mode.
//!
//! The device may differ from the exact f64 evaluation in three ways, all
//! in the bound: the coordinate it samples at carries the interpolation
//! error (and the coordinate's conversion to `subTexelPrecisionBits` of
//! fixed point; lavapipe reports 8), the texel's conversion from UNORM8
//! is rounded to f32, and lavapipe's linear filter of an 8-bit texture
//! rounds each of its two lerps to a byte. A nearest sample whose
//! coordinate lies within that error of a texel border may be either
//! texel: both are alternatives (an ambiguous pixel). A linear sample is continuous in the coordinate, so
//! its error is the weights' error times the texel differences.

use crate::scene::texture::{Filter, TexImage, Wrap};

/// Sub-texel bits of the coordinate (lavapipe's `subTexelPrecisionBits`).
pub const SUBTEXEL_BITS: i32 = 8;

/// How far one lerp of lavapipe's 8-bit filtering (`lp_bld_sample_aos.c`:
/// `first + round(weight * (second - first) / 256)` in bytes) may put its
/// result from the exact one: half a step of UNORM8.
const LERP_ROUNDING: f64 = 0.5 / 255.0;

/// A texture the reference samples, with the mesh's texture coordinates
/// as the GPU receives them (f32).
#[derive(Debug, Clone)]
pub struct RefTexture {
    pub image: TexImage,
    pub uv: Vec<[f32; 2]>,
}

/// One value a sample may take, with its bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Texel {
    pub value: [f64; 4],
    pub bound: [f64; 4],
}

fn wrap(i: i64, n: u32, mode: Wrap) -> u32 {
    let n = i64::from(n);
    let i = match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirrorRepeat => {
            let m = i.rem_euclid(2 * n);
            if m < n {
                m
            } else {
                2 * n - 1 - m
            }
        }
    };
    i as u32
}

impl RefTexture {
    fn texel(&self, x: i64, y: i64) -> [f64; 4] {
        let img = &self.image;
        img.texel(wrap(x, img.width, img.wrap), wrap(y, img.height, img.wrap))
    }

    /// The values a sample at `(u, v)` (each with its error bound) may take.
    pub fn sample(&self, u: (f64, f64), v: (f64, f64), out: &mut Vec<Texel>) {
        out.clear();
        let img = &self.image;
        let q = 2f64.powi(-SUBTEXEL_BITS);
        // Unnormalised coordinates and their errors, in texels.
        let x = (u.0 * f64::from(img.width), u.1 * f64::from(img.width) + q);
        let y = (v.0 * f64::from(img.height), v.1 * f64::from(img.height) + q);
        match img.filter {
            Filter::Nearest => self.nearest(x, y, out),
            Filter::Linear => out.push(self.linear(x, y)),
        }
    }

    fn nearest(&self, x: (f64, f64), y: (f64, f64), out: &mut Vec<Texel>) {
        let sides = |c: (f64, f64)| {
            let (lo, hi) = ((c.0 - c.1).floor() as i64, (c.0 + c.1).floor() as i64);
            let at = c.0.floor() as i64;
            // The f64 texel first, then the neighbour within the error.
            if lo == hi {
                vec![at]
            } else {
                let mut v = vec![at];
                v.extend((lo..=hi).filter(|i| *i != at));
                v
            }
        };
        for j in sides(y) {
            for i in sides(x) {
                let value = self.texel(i, j);
                // Two texels of one colour are one value (not ambiguous).
                if out.iter().any(|t| t.value == value) {
                    continue;
                }
                out.push(Texel {
                    value,
                    bound: value.map(|t| t * crate::reference::num::U),
                });
            }
        }
    }

    fn linear(&self, x: (f64, f64), y: (f64, f64)) -> Texel {
        let (xs, ys) = (x.0 - 0.5, y.0 - 0.5);
        let (i0, j0) = (xs.floor() as i64, ys.floor() as i64);
        let (a, b) = (xs - xs.floor(), ys - ys.floor());
        let t = |di: i64, dj: i64| self.texel(i0 + di, j0 + dj);
        let (t00, t10, t01, t11) = (t(0, 0), t(1, 0), t(0, 1), t(1, 1));
        // The largest change of a texel along each axis near the sample
        // (a coordinate error that crosses a texel centre meets the next
        // pair, so one more texel on each side counts).
        let spread = |c: usize, along_x: bool| {
            let mut m: f64 = 0.0;
            for d in -1..=1 {
                for e in 0..=1 {
                    let (p, q) = if along_x {
                        (t(d, e), t(d + 1, e))
                    } else {
                        (t(e, d), t(e, d + 1))
                    };
                    m = m.max((p[c] - q[c]).abs());
                }
            }
            m
        };
        let value: [f64; 4] = std::array::from_fn(|c| {
            (1.0 - a) * (1.0 - b) * t00[c]
                + a * (1.0 - b) * t10[c]
                + (1.0 - a) * b * t01[c]
                + a * b * t11[c]
        });
        let bound = std::array::from_fn(|c| {
            let (sx, sy) = (spread(c, true), spread(c, false));
            // lavapipe filters 8-bit textures in bytes: each of the two
            // lerps' results rounded to a multiple of 1/255 where its
            // inputs differ.
            let bytes = LERP_ROUNDING
                * (f64::from(u8::from(sx > 0.0)) + f64::from(u8::from(sx + sy > 0.0)));
            // The weights' error (the coordinate's), times the change of
            // the texels; the UNORM conversion and the three lerps' rounding.
            x.1 * sx + y.1 * sy + bytes + 4.0 * crate::reference::num::U * value[c].abs()
        });
        Texel { value, bound }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tex(filter: Filter, wrap: Wrap) -> RefTexture {
        // 2x1: black, white.
        RefTexture {
            image: TexImage {
                sampler: "t".into(),
                width: 2,
                height: 1,
                texels: vec![0, 0, 0, 255, 255, 255, 255, 255],
                filter,
                wrap,
            },
            uv: Vec::new(),
        }
    }

    #[test]
    fn nearest_picks_the_texel_and_both_at_a_border() {
        let t = tex(Filter::Nearest, Wrap::Repeat);
        let mut out = Vec::new();
        t.sample((0.25, 0.0), (0.5, 0.0), &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].value[0], 0.0);
        t.sample((0.5, 1e-6), (0.5, 0.0), &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        assert_eq!(out[0].value[0], 1.0);
        // Within the sub-texel precision of the border, either texel.
        t.sample((0.5 - 2f64.powi(-11), 0.0), (0.5, 0.0), &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        t.sample((0.5 - 2f64.powi(-6), 0.0), (0.5, 0.0), &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
    }

    #[test]
    fn linear_interpolates_and_wraps() {
        let t = tex(Filter::Linear, Wrap::Repeat);
        let mut out = Vec::new();
        t.sample((0.5, 0.0), (0.5, 0.0), &mut out);
        assert!((out[0].value[0] - 0.5).abs() < 1e-12);
        // At u = 0 the sample is between the last texel and the first.
        t.sample((0.0, 0.0), (0.5, 0.0), &mut out);
        assert!((out[0].value[0] - 0.5).abs() < 1e-12);
        let c = tex(Filter::Linear, Wrap::ClampToEdge);
        c.sample((0.0, 0.0), (0.5, 0.0), &mut out);
        assert_eq!(out[0].value[0], 0.0);
        assert!(out[0].bound[0] > 0.0 && out[0].bound[0] < 0.01);
    }
}
