//! What a point of the sweep costs and how far it is from the ideal image.

use std::time::Instant;

use serde::Serialize;

use super::ideal::Picture;

/// Median and spread of repeated timings, milliseconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Timing {
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub runs: usize,
}

impl Timing {
    /// The median and range of values in milliseconds.
    pub fn of(mut ms: Vec<f64>) -> Timing {
        ms.sort_by(f64::total_cmp);
        Timing {
            median: ms[ms.len() / 2],
            min: ms[0],
            max: ms[ms.len() - 1],
            runs: ms.len(),
        }
    }
}

/// Times `f` after `warm` untimed runs.
pub fn time<T>(warm: usize, runs: usize, mut f: impl FnMut() -> T) -> (Timing, T) {
    let mut last = None;
    for _ in 0..warm {
        last = Some(f());
    }
    let mut ms = Vec::with_capacity(runs.max(1));
    for _ in 0..runs.max(1) {
        let s = Instant::now();
        last = Some(f());
        ms.push(s.elapsed().as_secs_f64() * 1e3);
    }
    let timing = Timing::of(ms);
    (timing, last.expect("ran at least once"))
}

/// The specular highlight: the brightest pixel (mean of RGB) and where.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Peak {
    pub value: f64,
    pub at: [u32; 2],
}

/// Errors of an image against the ideal one, over the pixels both cover
/// (per pixel the largest RGB difference); coverage differences (the
/// tessellated silhouette) are counted apart.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Errors {
    pub max: f64,
    pub mean: f64,
    pub p99: f64,
    pub compared: u64,
    pub coverage_mismatch: u64,
    pub peak: Peak,
    pub ideal_peak: Peak,
    /// `peak.value - ideal_peak.value`.
    pub peak_error: f64,
    /// Distance between the two peaks, pixels.
    pub peak_shift: f64,
}

fn peak(img: &Picture, width: u32) -> Peak {
    let mut best = Peak {
        value: f64::NEG_INFINITY,
        at: [0, 0],
    };
    for (i, c) in img.iter().enumerate() {
        if let Some(c) = c {
            let y = (c[0] + c[1] + c[2]) / 3.0;
            if y > best.value {
                best = Peak {
                    value: y,
                    at: [i as u32 % width, i as u32 / width],
                };
            }
        }
    }
    best
}

/// A GPU image as a picture: a pixel equal to the clear colour is the
/// background.
pub fn gpu_picture(img: &crate::gpu::Image, clear: [f64; 4]) -> Picture {
    let clear = clear.map(|c| c as f32);
    img.pixels
        .iter()
        .map(|p| (*p != clear).then(|| p.map(f64::from)))
        .collect()
}

pub fn errors(got: &Picture, ideal: &Picture, width: u32) -> Errors {
    let mut d: Vec<f64> = Vec::with_capacity(got.len());
    let mut coverage_mismatch = 0;
    for (g, i) in got.iter().zip(ideal) {
        match (g, i) {
            (Some(g), Some(i)) => {
                let e = (0..3).map(|c| (g[c] - i[c]).abs()).fold(0.0, f64::max);
                d.push(if e.is_finite() { e } else { f64::INFINITY });
            }
            (None, None) => {}
            _ => coverage_mismatch += 1,
        }
    }
    d.sort_by(f64::total_cmp);
    let n = d.len();
    let (p, ip) = (peak(got, width), peak(ideal, width));
    let dx = f64::from(p.at[0]) - f64::from(ip.at[0]);
    let dy = f64::from(p.at[1]) - f64::from(ip.at[1]);
    Errors {
        max: d.last().copied().unwrap_or(0.0),
        mean: if n == 0 {
            0.0
        } else {
            d.iter().sum::<f64>() / n as f64
        },
        p99: if n == 0 {
            0.0
        } else {
            d[(n * 99 / 100).min(n - 1)]
        },
        compared: n as u64,
        coverage_mismatch,
        peak: p,
        ideal_peak: ip,
        peak_error: p.value - ip.value,
        peak_shift: (dx * dx + dy * dy).sqrt(),
    }
}

/// The points no other point beats in both time and error (lower is
/// better in both): indices into `points`.
pub fn pareto(points: &[(f64, f64)]) -> Vec<usize> {
    (0..points.len())
        .filter(|&i| {
            let (t, e) = points[i];
            !points
                .iter()
                .enumerate()
                .any(|(j, &(tj, ej))| j != i && tj <= t && ej <= e && (tj < t || ej < e))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_keeps_only_undominated_points() {
        let p = [(1.0, 5.0), (2.0, 1.0), (3.0, 3.0), (0.5, 9.0)];
        assert_eq!(pareto(&p), vec![0, 1, 3]);
    }

    #[test]
    fn errors_count_coverage_apart() {
        let ideal: Picture = vec![Some([0.5; 4]), None, Some([1.0; 4])];
        let got: Picture = vec![Some([0.25; 4]), Some([0.0; 4]), Some([1.0; 4])];
        let e = errors(&got, &ideal, 3);
        assert_eq!(e.compared, 2);
        assert_eq!(e.coverage_mismatch, 1);
        assert_eq!(e.max, 0.25);
        assert_eq!(e.mean, 0.125);
        assert_eq!(e.ideal_peak.at, [2, 0]);
        assert_eq!(e.peak_shift, 0.0);
    }
}
