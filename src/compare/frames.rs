//! Two frames of one scene compared with no reference to judge them (a
//! program without a lighting model): how far apart they are, as
//! information. Without a bound no difference is a pass or a failure.

use serde::Serialize;

use crate::gpu::Image;

/// How two frames differ.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FrameDifference {
    /// Pixels either frame draws (a value other than the clear colour).
    pub covered: u64,
    /// Covered pixels whose values differ in any channel (bit for bit: a
    /// NaN is its own value).
    pub differing: u64,
    /// Pixels one frame draws and the other leaves clear.
    pub coverage: u64,
    /// The largest absolute difference of a channel, over pixels both
    /// draw; 0 where none differ.
    pub max_abs: f64,
    /// The mean over covered pixels both draw of their largest channel
    /// difference.
    pub mean_abs: f64,
    /// Where `max_abs` was found (x, y).
    pub worst_at: Option<[u32; 2]>,
    /// Pixels where one frame has NaN or an infinity and the other not.
    pub non_finite: u64,
}

/// Compares `a` with `b`, both cleared to `clear` before the draw.
pub fn difference(a: &Image, b: &Image, clear: [f64; 4]) -> FrameDifference {
    assert_eq!(
        (a.width, a.height),
        (b.width, b.height),
        "frame sizes differ"
    );
    let clear = clear.map(|c| c as f32);
    let mut d = FrameDifference::default();
    let mut both = 0u64;
    let mut sum = 0.0f64;
    for (i, (p, q)) in a.pixels.iter().zip(&b.pixels).enumerate() {
        let (pa, pb) = (*p != clear, *q != clear);
        if !pa && !pb {
            continue;
        }
        d.covered += 1;
        if pa != pb {
            d.coverage += 1;
            d.differing += 1;
            continue;
        }
        if p.iter().all(|c| c.is_finite()) != q.iter().all(|c| c.is_finite()) {
            d.non_finite += 1;
            d.differing += 1;
            continue;
        }
        both += 1;
        let worst = (0..4)
            .map(|c| (f64::from(p[c]) - f64::from(q[c])).abs())
            .filter(|x| !x.is_nan())
            .fold(0.0, f64::max);
        if p.map(f32::to_bits) != q.map(f32::to_bits) {
            d.differing += 1;
        }
        sum += worst;
        if worst > d.max_abs {
            d.max_abs = worst;
            d.worst_at = Some([i as u32 % a.width, i as u32 / a.width]);
        }
    }
    if both > 0 {
        d.mean_abs = sum / both as f64;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(pixels: Vec<[f32; 4]>) -> Image {
        Image {
            depth: None,
            width: 2,
            height: 2,
            pixels,
            gpu_ms: None,
        }
    }

    #[test]
    fn differences_are_counted_by_kind() {
        let k = [0.0, 0.0, 0.0, 1.0];
        let a = image(vec![
            k,
            [0.5, 0.5, 0.5, 1.0],
            [0.25, 0.0, 0.0, 1.0],
            [f32::NAN; 4],
        ]);
        let b = image(vec![k, [0.5, 0.75, 0.5, 1.0], k, [1.0, 1.0, 1.0, 1.0]]);
        let d = difference(&a, &b, [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(d.covered, 3);
        assert_eq!(d.coverage, 1);
        assert_eq!(d.non_finite, 1);
        assert_eq!(d.differing, 3);
        assert_eq!(d.max_abs, 0.25);
        assert_eq!(d.worst_at, Some([1, 0]));
        assert_eq!(difference(&a, &a, [0.0, 0.0, 0.0, 1.0]).differing, 0);
    }
}
