//! The per-pixel comparison of a GPU image with the reference, streamed band
//! by band in parallel (the reference of a band is computed, compared and
//! dropped, so a frame of any size holds only the GPU image and the 8-bit
//! output images).
//!
//! A pixel passes when every channel of one of the reference's allowed
//! values is within its bound; a pixel that may legitimately differ (edge,
//! ambiguous, unstable) is classified, never hidden in a wider tolerance.

mod frames;
mod images;
#[cfg(test)]
mod tests;

use std::time::{Duration, Instant};

use rayon::prelude::*;
use serde::Serialize;

use crate::gpu::Image;
use crate::reference::{hard, Alt, Band, RefPixel, Reference, Terms};
pub use frames::{difference, FrameDifference};
pub use images::{class_code, class_colour, png, Images, PixelTable, TABLE_STRIDE};

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct PixelCounts {
    /// Covered in both images and compared value by value.
    pub compared: u64,
    /// Failed: a value outside its bound, a non-finite value, or coverage.
    pub mismatched: u64,
    pub edge: u64,
    pub ambiguous: u64,
    pub unstable: u64,
    /// Mismatches of coverage alone (one image covered, the other not).
    pub coverage: u64,
    /// Compared pixels whose value was measured against its bound (the
    /// compared ones not flagged unstable): what the verdict rests on.
    pub verified: u64,
    /// Judged against another frame: pixels that matched another of the
    /// reference's choices (triangle, texel, branch) than the one the
    /// other frame took, as rasterization rules let GL and Vulkan differ.
    pub other_choice: u64,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ErrorStats {
    pub max_abs: f64,
    pub mean_abs: f64,
    pub p99_abs: f64,
    pub rmse: f64,
    /// The largest error-to-bound ratio of a compared pixel (<= 1 passes).
    pub max_ratio: f64,
    /// How tight the bound is: the median, over the verified lit pixels
    /// (`n . l > 0`) that differ from the reference at all, of bound over
    /// error (of the channel nearest its bound), to within 5%; none where
    /// no such pixel is.
    pub median_bound_over_error: Option<f64>,
}

/// What a pixel was found to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Class {
    Background,
    Pass,
    Edge,
    Ambiguous,
    Unstable,
    Mismatch,
    Coverage,
}

/// One pixel of the worst list.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorstPixel {
    pub x: u32,
    pub y: u32,
    pub class: Class,
    pub gpu: [f32; 4],
    pub reference: Option<[f64; 4]>,
    pub diff: Option<[f64; 4]>,
    pub bound: Option<[f64; 4]>,
    pub ratio: f64,
    pub terms: Option<Terms>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub hard: Vec<&'static str>,
}

/// ULP-distance histogram bucket bounds: 0, 1, 2, <=4, <=8, ... (the last
/// bucket holds everything above).
pub const ULP_BUCKETS: usize = 24;

pub fn ulp_bucket_label(i: usize) -> String {
    match i {
        0 => "0".into(),
        1 => "1".into(),
        _ if i == ULP_BUCKETS - 1 => format!(">{}", 1u64 << (ULP_BUCKETS - 3)),
        _ => format!("<={}", 1u64 << (i - 1)),
    }
}

#[derive(Debug, Clone, Default)]
struct Acc {
    counts: PixelCounts,
    sum_abs: f64,
    sum_sq: f64,
    channels: u64,
    max_abs: f64,
    max_ratio: f64,
    /// Absolute errors, 20 bins a decade from 1e-12.
    abs_hist: Vec<u64>,
    /// Bound over error of the lit pixels, [`TIGHT_BINS_PER_DECADE`] bins a
    /// decade from 1.
    tight_hist: Vec<u64>,
    ulps: Vec<u64>,
    worst: Vec<WorstPixel>,
    /// Ratios at or below this cannot enter the worst list.
    worst_floor: f64,
    ref_time: Duration,
    cmp_time: Duration,
}

const ABS_BINS: usize = 20 * 13;

const TIGHT_BINS_PER_DECADE: f64 = 50.0;
/// Bound over error up to 1e16 (an error of one f64 ULP of the bound).
const TIGHT_BINS: usize = 50 * 16;

impl Acc {
    fn new() -> Self {
        Self {
            abs_hist: vec![0; ABS_BINS + 1],
            tight_hist: vec![0; TIGHT_BINS + 1],
            ulps: vec![0; ULP_BUCKETS],
            ..Self::default()
        }
    }

    fn merge(mut self, o: Acc, n: usize) -> Acc {
        let c = &mut self.counts;
        c.compared += o.counts.compared;
        c.mismatched += o.counts.mismatched;
        c.edge += o.counts.edge;
        c.ambiguous += o.counts.ambiguous;
        c.unstable += o.counts.unstable;
        c.coverage += o.counts.coverage;
        c.verified += o.counts.verified;
        c.other_choice += o.counts.other_choice;
        self.sum_abs += o.sum_abs;
        self.sum_sq += o.sum_sq;
        self.channels += o.channels;
        self.max_abs = self.max_abs.max(o.max_abs);
        self.max_ratio = self.max_ratio.max(o.max_ratio);
        for (a, b) in self.abs_hist.iter_mut().zip(&o.abs_hist) {
            *a += b;
        }
        for (a, b) in self.tight_hist.iter_mut().zip(&o.tight_hist) {
            *a += b;
        }
        for (a, b) in self.ulps.iter_mut().zip(&o.ulps) {
            *a += b;
        }
        self.worst.extend(o.worst);
        keep_worst(&mut self.worst, n);
        self.ref_time += o.ref_time;
        self.cmp_time += o.cmp_time;
        self
    }

    fn p99(&self) -> f64 {
        let total: u64 = self.abs_hist.iter().sum();
        if total == 0 {
            return 0.0;
        }
        let target = (total as f64 * 0.99).ceil() as u64;
        let mut seen = 0;
        for (i, n) in self.abs_hist.iter().enumerate() {
            seen += n;
            if seen >= target {
                // The upper edge of the bin (the value 0 has bin 0).
                return if i == 0 {
                    0.0
                } else {
                    1e-12 * 10f64.powf(i as f64 / 20.0)
                };
            }
        }
        self.max_abs
    }

    /// The median of [`Acc::tight_hist`], the geometric centre of its bin.
    fn median_tightness(&self) -> Option<f64> {
        let total: u64 = self.tight_hist.iter().sum();
        let mut seen = 0;
        for (i, n) in self.tight_hist.iter().enumerate() {
            seen += n;
            if total > 0 && 2 * seen >= total {
                return Some(10f64.powf((i as f64 + 0.5) / TIGHT_BINS_PER_DECADE));
            }
        }
        None
    }

    fn record_tightness(&mut self, a: &Alt, ratio: f64) {
        if a.terms.n_dot_l > 0.0 && ratio > 0.0 {
            let bin = ((1.0 / ratio).log10() * TIGHT_BINS_PER_DECADE).floor();
            self.tight_hist[bin.clamp(0.0, TIGHT_BINS as f64) as usize] += 1;
        }
    }

    fn record_error(&mut self, g: [f32; 4], a: &Alt, ratio: f64) {
        self.record_tightness(a, ratio);
        for (&g, &v) in g.iter().zip(&a.value) {
            let d = (f64::from(g) - v).abs();
            self.sum_abs += d;
            self.sum_sq += d * d;
            self.channels += 1;
            self.max_abs = self.max_abs.max(d);
            let bin = if d <= 0.0 {
                0
            } else {
                ((d / 1e-12).log10() * 20.0)
                    .ceil()
                    .clamp(1.0, ABS_BINS as f64) as usize
            };
            self.abs_hist[bin] += 1;
            self.ulps[ulp_bucket(g, v as f32)] += 1;
        }
        self.max_ratio = self.max_ratio.max(ratio);
    }
}

fn keep_worst(v: &mut Vec<WorstPixel>, n: usize) {
    v.sort_by(|a, b| {
        b.ratio
            .total_cmp(&a.ratio)
            .then((a.y, a.x).cmp(&(b.y, b.x)))
    });
    v.truncate(n);
}

fn ulp_bucket(a: f32, b: f32) -> usize {
    // Distance in representable f32s, through the sign-magnitude order.
    let key = |x: f32| {
        let i = x.to_bits() as i32;
        if i < 0 {
            i64::from(i32::MIN) - i64::from(i)
        } else {
            i64::from(i)
        }
    };
    let d = (key(a) - key(b)).unsigned_abs();
    match d {
        0 => 0,
        _ => (64 - (d - 1).leading_zeros() as usize + 1).min(ULP_BUCKETS - 1),
    }
}

/// The worst error-to-bound ratio of `g` against an allowed value.
fn ratio(g: [f32; 4], a: &Alt) -> f64 {
    (0..4)
        .map(|c| {
            let g = f64::from(g[c]);
            // No bound (a value beyond f32's range): no statement about
            // the device, so no mismatch; the pixel is unstable.
            if a.bound[c] == f64::INFINITY {
                return 0.0;
            }
            if !g.is_finite() || !a.value[c].is_finite() {
                return f64::INFINITY;
            }
            let d = (g - a.value[c]).abs();
            if d == 0.0 {
                0.0
            } else if a.bound[c] > 0.0 {
                d / a.bound[c]
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max)
}

/// The comparison of one frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub pixels: PixelCounts,
    pub error: ErrorStats,
    pub worst: Vec<WorstPixel>,
    /// `[bucket label, channel count]`.
    pub ulp_histogram: Vec<(String, u64)>,
    #[serde(skip)]
    pub images: Option<Images>,
    /// Thread time spent on the reference and on comparing, summed over
    /// the bands (they run together, band by band).
    #[serde(skip)]
    pub reference_cpu: Duration,
    #[serde(skip)]
    pub compare_cpu: Duration,
    #[serde(skip)]
    pub wall: Duration,
}

impl Comparison {
    pub fn passed(&self) -> bool {
        self.pixels.mismatched == 0
    }
}

/// Options of a comparison.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    pub worst: usize,
    pub images: bool,
}

/// What a frame is judged against.
#[derive(Debug, Clone, Copy)]
pub enum Against<'a> {
    /// The reference: each pixel within the bound of one of its values.
    Reference,
    /// Another implementation's frame (OpenGL's): each pixel within the
    /// reference's bound of the choice it took plus that of the choice the
    /// other frame took, of the other frame's value (each of the two f32
    /// implementations may be off by its bound); the classes the
    /// reference's.
    Frame(&'a Image),
    /// The reference, each bound widened by this much per channel: another
    /// f32 program of the same equations, whose operations may run in
    /// another order (Mesa's own fixed-function pipeline).
    Widened([f64; 4]),
}

/// Compares a GPU image with the reference, every pixel.
pub fn compare(r: &Reference, gpu: &Image, o: Options) -> Comparison {
    compare_all(r, &[(gpu, Against::Reference)], o)
        .pop()
        .expect("one comparison a frame")
}

/// Judges several frames in one streamed pass over the reference's bands
/// (the reference is evaluated once): a comparison each, in order. The
/// images of the first (with the second's values in its per-pixel table,
/// when there is one) are made when `o.images`.
pub fn compare_all(r: &Reference, judged: &[(&Image, Against)], o: Options) -> Vec<Comparison> {
    for (img, against) in judged {
        assert_eq!(
            (img.width, img.height),
            (r.width, r.height),
            "image and reference sizes differ"
        );
        if let Against::Frame(f) = against {
            assert_eq!(
                (f.width, f.height),
                (r.width, r.height),
                "frame sizes differ"
            );
        }
    }
    let start = Instant::now();
    let table = r.width * r.height <= images::MAX_TABLE_PIXELS;
    // The frame shown beside the first in the table: the second judged,
    // or the one the first is judged against.
    let second = judged.get(1).map(|(img, _)| *img).or(match judged.first() {
        Some((_, Against::Frame(f))) => Some(*f),
        _ => None,
    });
    type BandResult = (Vec<Acc>, Option<Images>);
    let bands: Vec<BandResult> = (0..r.bands())
        .into_par_iter()
        .map_init(Band::default, |band, b| {
            let t0 = Instant::now();
            r.band(b, band);
            let t1 = Instant::now();
            let mut img = o
                .images
                .then(|| Images::new(r.width, band.rows).with_table(table));
            let accs: Vec<Acc> = judged
                .iter()
                .enumerate()
                .map(|(k, (frame, against))| {
                    let mut acc = Acc::new();
                    let shown = (k == 0).then_some(()).and(img.as_mut());
                    let seen = Seen {
                        images: shown,
                        second,
                    };
                    compare_band(r, frame, *against, band, &mut acc, seen, o.worst);
                    acc
                })
                .collect();
            let mut accs = accs;
            if let Some(a) = accs.first_mut() {
                a.ref_time = t1 - t0;
                a.cmp_time = t1.elapsed();
            }
            (accs, img)
        })
        .collect();
    let mut totals: Vec<Acc> = judged.iter().map(|_| Acc::new()).collect();
    let mut images = o.images.then(|| Images::new(r.width, 0).with_table(table));
    for (accs, img) in bands {
        for (t, a) in totals.iter_mut().zip(accs) {
            *t = std::mem::take(t).merge(a, o.worst);
        }
        if let (Some(all), Some(i)) = (images.as_mut(), img) {
            all.append(i);
        }
    }
    let wall = start.elapsed();
    totals
        .into_iter()
        .enumerate()
        .map(|(k, acc)| acc.into_comparison(if k == 0 { images.take() } else { None }, wall))
        .collect()
}

impl Acc {
    fn into_comparison(self, images: Option<Images>, wall: Duration) -> Comparison {
        let n = self.channels.max(1) as f64;
        Comparison {
            pixels: self.counts,
            error: ErrorStats {
                max_abs: self.max_abs,
                mean_abs: self.sum_abs / n,
                p99_abs: self.p99(),
                rmse: (self.sum_sq / n).sqrt(),
                max_ratio: self.max_ratio,
                median_bound_over_error: self.median_tightness(),
            },
            ulp_histogram: self
                .ulps
                .iter()
                .enumerate()
                .map(|(i, n)| (ulp_bucket_label(i), *n))
                .collect(),
            worst: self.worst,
            images,
            reference_cpu: self.ref_time,
            compare_cpu: self.cmp_time,
            wall,
        }
    }
}

/// What a band's comparison draws into and what its table records beside
/// the judged frame (the second frame's values).
struct Seen<'a> {
    images: Option<&'a mut Images>,
    second: Option<&'a Image>,
}

/// The values a pixel of another frame stands for: that frame's value,
/// within twice the bound of the reference's value nearest to it, first;
/// then, where the reference allows other choices (another triangle,
/// texel or branch), that frame's value moved by the reference's
/// difference between the choices. The judged frame is within its
/// choice's bound of the reference, the other frame within its own: the
/// two bounds summed.
fn frame_alts(alts: &[Alt], v: [f32; 4], out: &mut Vec<Alt>) {
    let dist = |x: &Alt| {
        (0..4)
            .map(|c| (f64::from(v[c]) - x.value[c]).abs())
            .fold(0.0, f64::max)
    };
    let Some(j) = (0..alts.len()).min_by(|&a, &b| dist(&alts[a]).total_cmp(&dist(&alts[b]))) else {
        return;
    };
    let near = alts[j];
    let moved = |a: &Alt| Alt {
        value: std::array::from_fn(|c| {
            let shift = a.value[c] - near.value[c];
            f64::from(v[c]) + if shift.is_finite() { shift } else { 0.0 }
        }),
        bound: std::array::from_fn(|c| a.bound[c] + near.bound[c]),
        ..*a
    };
    out.push(moved(&near));
    out.extend(
        alts.iter()
            .enumerate()
            .filter(|(k, _)| *k != j)
            .map(|(_, a)| moved(a)),
    );
}

fn compare_band(
    r: &Reference,
    gpu: &Image,
    against: Against,
    band: &Band,
    acc: &mut Acc,
    mut seen: Seen,
    worst: usize,
) {
    let mut own = Vec::new();
    for (i, p) in band.pixels.iter().enumerate() {
        let (x, y) = (i as u32 % r.width, band.y0 + i as u32 / r.width);
        let g = gpu.at(x, y);
        let alts: &[Alt] = match against {
            Against::Reference => band.alts_of(p),
            Against::Widened(by) => {
                own.clear();
                own.extend(band.alts_of(p).iter().map(|a| Alt {
                    bound: std::array::from_fn(|c| a.bound[c] + by[c]),
                    ..*a
                }));
                &own
            }
            Against::Frame(f) => {
                own.clear();
                frame_alts(band.alts_of(p), f.at(x, y), &mut own);
                &own
            }
        };
        let (class, best) = classify(r, p, alts, g, acc);
        let other = best.is_some_and(|(a, q)| q <= 1.0 && !std::ptr::eq(a, &alts[0]));
        if other && matches!(against, Against::Frame(_)) {
            acc.counts.other_choice += 1;
        }
        let ratio = best.map_or(f64::INFINITY, |(_, q)| q);
        let listed = matches!(class, Class::Mismatch | Class::Coverage) || best.is_some();
        if worst > 0 && listed && (acc.worst.len() < worst || ratio > acc.worst_floor) {
            let alt = best.map(|(a, _)| a);
            acc.worst.push(WorstPixel {
                x,
                y,
                class,
                gpu: g,
                reference: alt.map(|a| a.value),
                diff: alt.map(|a| std::array::from_fn(|c| f64::from(g[c]) - a.value[c])),
                bound: alt.map(|a| a.bound),
                ratio,
                terms: alt.map(|a| a.terms),
                hard: hard::names(p.hard),
            });
            if acc.worst.len() >= 2 * worst {
                keep_worst(&mut acc.worst, worst);
                acc.worst_floor = acc.worst.last().map_or(0.0, |w| w.ratio);
            }
        }
        if let Some(img) = seen.images.as_deref_mut() {
            let shown = band
                .alts_of(p)
                .first()
                .filter(|_| !p.likely_background)
                .map(|a| a.value);
            img.put(i, g, shown, r.clear, best.map(|(_, q)| q), class);
            if class != Class::Background {
                let alt = best.map(|(a, _)| a).or_else(|| band.alts_of(p).first());
                img.record(i, g, alt, class, seen.second.map(|s| s.at(x, y)));
            }
        }
    }
    keep_worst(&mut acc.worst, worst);
}

/// Classifies a pixel and counts it; returns the allowed value it is
/// closest to, with its ratio.
fn classify<'a>(
    r: &Reference,
    p: &RefPixel,
    alts: &'a [Alt],
    g: [f32; 4],
    acc: &mut Acc,
) -> (Class, Option<(&'a Alt, f64)>) {
    let is_clear = g == r.clear;
    let c = &mut acc.counts;
    if !p.covered {
        if is_clear {
            return (Class::Background, None);
        }
        c.mismatched += 1;
        c.coverage += 1;
        return (Class::Coverage, None);
    }
    if p.edge {
        c.edge += 1;
    }
    if p.ambiguous {
        c.ambiguous += 1;
    }
    if p.hard != 0 {
        c.unstable += 1;
    }
    let best = alts
        .iter()
        .map(|a| (a, ratio(g, a)))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((a, q)) = best.filter(|(_, q)| *q <= 1.0) {
        if p.hard == 0 && a.bound.contains(&f64::INFINITY) {
            c.unstable += 1;
            return (Class::Unstable, best);
        }
        c.compared += 1;
        // Unstable pixels are counted, not measured: their bound is not a
        // statement about the device.
        if p.hard == 0 {
            c.verified += 1;
            acc.record_error(g, a, q);
        }
        return (flagged(p).unwrap_or(Class::Pass), best);
    }
    if p.background_ok && is_clear {
        return (Class::Edge, None);
    }
    let finite_ref = best.is_some_and(|(a, _)| a.value.iter().all(|v| v.is_finite()));
    if p.hard != 0 || !finite_ref {
        // A reference that is not finite is unstable too, and counted so.
        if p.hard == 0 {
            c.unstable += 1;
        }
        return (Class::Unstable, best);
    }
    c.mismatched += 1;
    if is_clear {
        c.coverage += 1;
        return (Class::Coverage, best);
    }
    c.compared += 1;
    c.verified += 1;
    if let Some((a, q)) = best {
        acc.record_error(g, a, q);
    }
    (Class::Mismatch, best)
}

fn flagged(p: &RefPixel) -> Option<Class> {
    if p.hard != 0 {
        Some(Class::Unstable)
    } else if p.ambiguous {
        Some(Class::Ambiguous)
    } else if p.edge {
        Some(Class::Edge)
    } else {
        None
    }
}
