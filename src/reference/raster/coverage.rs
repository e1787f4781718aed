//! Coverage band by band: which triangle each pixel's sample takes, by
//! lavapipe's rules, and which pixels are near enough to an edge that
//! another triangle may take them.

use super::*;

/// One triangle's sample at a band pixel it may cover.
#[derive(Debug, Clone, Copy)]
struct Sample {
    pixel: u32,
    tri: u32,
    z: f64,
    /// Depth error bound.
    z_err: f64,
    /// Within the margin of one of its edges.
    near_edge: bool,
}

/// A triangle the device may show at a pixel besides the winner.
#[derive(Debug, Clone, Copy)]
struct Extra {
    pixel: u32,
    tri: u32,
    near_edge: bool,
}

/// The values of one row of a triangle that every pixel of it uses.
struct Row {
    ti: u32,
    py: u32,
    /// The band's index of the row's pixel 0.
    pixel0: u32,
    /// The row's centre.
    y: f64,
    z_slope: f64,
    /// The edge values a pixel is kept from, and near an edge below.
    least: [i64; 3],
    near: [i64; 3],
}

/// What the first pass keeps of a pixel.
#[derive(Debug, Clone, Copy)]
struct PixelState {
    /// The strict winner so far, `NONE` before one.
    winner: u32,
    winner_z: f64,
    winner_z_err: f64,
    /// The depth some triangle surely covers the pixel at.
    sure_z: f64,
}

impl PixelState {
    const NEW: Self = Self {
        winner: NONE,
        winner_z: f64::INFINITY,
        winner_z_err: 0.0,
        sure_z: f64::INFINITY,
    };
}

const ANY: u8 = 1;
/// Some triangle is within the margin of an open edge here.
const OPEN: u8 = 2;
const WINNER_NEAR_EDGE: u8 = 4;

/// What every pixel of a band may show, from the triangles of its bin in
/// draw order. Two passes instead of a list of candidates per pixel: the
/// first keeps per pixel the strict winner and the depth that some
/// triangle surely covers at (what [`Visible`] is decided by), the second
/// keeps the few other triangles in front of that depth. All buffers are
/// reused from band to band: no allocation per pixel.
#[derive(Default)]
pub struct BandCoverage {
    /// Every sample but the winner's (a winner's is kept once displaced).
    samples: Vec<Sample>,
    /// Per pixel, valid where its flags have `ANY` (set up when a triangle
    /// first comes near: most of a band is background, and this is written
    /// only where it is not).
    px: Vec<PixelState>,
    flags: Vec<u8>,
    /// Sorted by pixel, draw order within a pixel.
    extras: Vec<Extra>,
    /// Per run of [`BLOCK`] pixels of a row, once the deferred triangles
    /// begin: the greatest `sure_z` of its pixels (infinite where one has
    /// no triangle yet), NaN until a deferred triangle asks.
    run_sure_z: Vec<f64>,
}

pub const NONE: u32 = u32::MAX;

/// Pixels per run of a row in [`BandCoverage::run_sure_z`].
const BLOCK: u32 = 8;

impl BandCoverage {
    /// Rasterizes the triangles of `bin` over the band of `rows` rows from
    /// `y0`. (Inlined into the band's build for the CPU's extensions.)
    #[cfg_attr(not(debug_assertions), inline(always))]
    pub fn fill(&mut self, tris: &[Tri], bin: &[u32], width: u32, y0: u32, rows: u32) {
        let n = (width * rows) as usize;
        self.samples.clear();
        self.extras.clear();
        if self.px.len() < n {
            self.px.resize(n, PixelState::NEW);
        }
        self.flags.clear();
        self.flags.resize(n, 0);
        for &ti in bin {
            let t = &tris[ti as usize];
            if !t.deferred {
                self.triangle(t, ti, width, y0, rows);
            }
        }
        self.run_sure_z.clear();
        self.run_sure_z
            .resize((width.div_ceil(BLOCK) * rows) as usize, f64::NAN);
        for &ti in bin {
            let t = &tris[ti as usize];
            if t.deferred {
                self.triangle(t, ti, width, y0, rows);
            }
        }
        for s in &self.samples {
            let p = s.pixel as usize;
            // (Not `a < b`: a NaN depth may show.)
            let behind = s.z - s.z_err >= self.px[p].sure_z;
            if !behind {
                self.extras.push(Extra {
                    pixel: s.pixel,
                    tri: s.tri,
                    near_edge: s.near_edge,
                });
            }
        }
        // Draw order within a pixel (a displaced winner's sample comes
        // after the ones drawn between): triangles are numbered in it.
        self.extras.sort_unstable_by_key(|e| (e.pixel, e.tri));
    }

    /// The first pass over one triangle's pixels.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn triangle(&mut self, t: &Tri, ti: u32, width: u32, y0: u32, rows: u32) {
        let thr: [f64; 3] = std::array::from_fn(|k| t.margin * t.len[k]);
        // The tests of integer edge values against the real thresholds,
        // exactly: `E >= -thr` iff `E >= ceil(-thr)`, `|E| < thr` iff
        // `|E| < ceil(thr)`.
        let least = thr.map(|t| (-t).ceil() as i64);
        let near = thr.map(|t| t.ceil() as i64);
        // Inside by more than the margin (and strictly inside): what most
        // of a triangle's pixels are, visited without the edge tests.
        let inner = near.map(|n| n.max(1));
        let z_slope = (t.z.dx.abs() + t.z.dy.abs()) * t.margin / f64::from(SUBPIXEL);
        let (first, last) = (t.y0.max(y0), t.y1.min(y0 + rows - 1));
        let nearest = t.deferred.then(|| Self::nearest(t, first, last));
        for py in first..=last {
            let Some((lo, hi)) = t.span(py, &thr) else {
                continue;
            };
            if nearest.is_some_and(|n| self.behind(n, py - y0, width, lo, hi)) {
                // (Every pixel of the row would leave at its first depth
                // test: most of a closed mesh's far side.)
                continue;
            }
            let row = Row {
                ti,
                py,
                pixel0: (py - y0) * width,
                y: f64::from(py) + 0.5,
                z_slope,
                least,
                near,
            };
            let (ia, ib) = t.interior(py, &inner, lo, hi);
            self.edge_run(t, &row, lo, ia);
            for px in ia..ib {
                self.visit(t, &row, px, true, false, false);
            }
            self.edge_run(t, &row, ib, hi + 1);
        }
    }

    /// A lower bound of `z - z_err` ([`Tri::depth`]) at any pixel centre of
    /// the triangle's bounds in rows `first..=last`: the plane's least value
    /// over the box (it is linear), less the greatest `z_err` there, less a
    /// margin for f64's roundings of both (a few units of 2^-53 of the
    /// magnitude; 1e-12 of it here).
    pub(super) fn nearest(t: &Tri, first: u32, last: u32) -> f64 {
        let xs = [f64::from(t.x0) + 0.5, f64::from(t.x1) + 0.5];
        let ys = [f64::from(first) + 0.5, f64::from(last) + 0.5];
        let z = &t.z;
        let least = z.a0 + (z.dx * xs[0]).min(z.dx * xs[1]) + (z.dy * ys[0]).min(z.dy * ys[1]);
        let magnitude = z.a0.abs()
            + (z.dx * xs[0]).abs().max((z.dx * xs[1]).abs())
            + (z.dy * ys[0]).abs().max((z.dy * ys[1]).abs());
        // The snap's term at its largest over the box: each `|lambda|` is
        // greatest at a corner (it is linear).
        let corners = [(0, 0), (0, 1), (1, 0), (1, 1)];
        let lambda: f64 = t
            .lambda
            .iter()
            .map(|l| {
                corners
                    .iter()
                    .map(|&(i, j)| l.at(xs[i], ys[j]).abs())
                    .fold(0.0, f64::max)
            })
            .sum();
        least - (z_err(magnitude) + t.z_snap * lambda) * (1.0 + 1e-9) - 1e-12 * magnitude
    }

    /// Whether every pixel `lo..=hi` of the band's row `row` lies behind
    /// what surely covers it by more than `nearest`: where each would
    /// leave [`Self::visit`] at its first test (a pixel no triangle has
    /// reached is not behind; a NaN `nearest` is behind nothing).
    /// `sure_z` only comes nearer, so a run's greatest, taken once, stays
    /// an upper bound.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn behind(&mut self, nearest: f64, row: u32, width: u32, lo: u32, hi: u32) -> bool {
        let (run0, pixel0) = (row * width.div_ceil(BLOCK), row * width);
        (lo / BLOCK..=hi / BLOCK).all(|b| {
            let run = (run0 + b) as usize;
            if self.run_sure_z[run].is_nan() {
                let end = ((b + 1) * BLOCK).min(width);
                let pixels = (pixel0 + b * BLOCK) as usize..(pixel0 + end) as usize;
                self.run_sure_z[run] = pixels.fold(f64::NEG_INFINITY, |m, p| {
                    if self.flags[p] & ANY == 0 || self.px[p].sure_z.is_nan() {
                        f64::INFINITY
                    } else {
                        m.max(self.px[p].sure_z)
                    }
                });
            }
            nearest > self.run_sure_z[run]
        })
    }

    /// Pixels `from..to` of a row, each tested against the edges.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn edge_run(&mut self, t: &Tri, row: &Row, from: u32, to: u32) {
        if from >= to {
            return;
        }
        let (least, near) = (&row.least, &row.near);
        let mut e = t.edges(from, row.py);
        let step = t.a.map(|a| a << 8);
        for px in from..to {
            let here = e;
            for k in 0..3 {
                e[k] += step[k];
            }
            if (0..3).any(|k| here[k] < least[k]) {
                continue;
            }
            let strict = (0..3).all(|k| here[k] > 0 || (here[k] == 0 && t.topleft[k]));
            let nears: [bool; 3] = std::array::from_fn(|k| here[k].abs() < near[k]);
            let near_edge = nears[0] | nears[1] | nears[2];
            let near_open = (0..3).any(|k| nears[k] && t.open[k]);
            self.visit(t, row, px, strict, near_edge, near_open);
        }
    }

    /// The first pass at one pixel of a triangle that comes near it.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn visit(
        &mut self,
        t: &Tri,
        row: &Row,
        px: u32,
        strict: bool,
        near_edge: bool,
        near_open: bool,
    ) {
        let x = f64::from(px) + 0.5;
        let (z, z_err) = t.depth(x, row.y);
        let pixel = row.pixel0 + px;
        let p = pixel as usize;
        let mut flags = self.flags[p];
        if flags & ANY == 0 {
            self.px[p] = PixelState::NEW;
            flags = ANY;
        } else if z - z_err > self.px[p].sure_z {
            // Behind what surely covers: it changes nothing here (it is
            // behind the winner too, and `OPEN` only matters where nothing
            // surely covers).
            return;
        }
        let here = &mut self.px[p];
        if near_open {
            flags |= OPEN;
        }
        // The sample to keep (this one, or the winner it displaces).
        let mut keep = Sample {
            pixel,
            tri: row.ti,
            z,
            z_err,
            near_edge,
        };
        if strict {
            // The device's winner is the nearest, the first drawn of equal
            // depths: the least `(z, triangle)`, in whatever order the
            // triangles come ([`defer_far_side`]).
            let first = z == here.winner_z && row.ti < here.winner;
            if z < here.winner_z || here.winner == NONE || first {
                keep = Sample {
                    pixel,
                    tri: here.winner,
                    z: here.winner_z,
                    z_err: here.winner_z_err,
                    near_edge: flags & WINNER_NEAR_EDGE != 0,
                };
                here.winner = row.ti;
                here.winner_z = z;
                here.winner_z_err = z_err;
                flags = if near_edge {
                    flags | WINNER_NEAR_EDGE
                } else {
                    flags & !WINNER_NEAR_EDGE
                };
            }
            // A strict sample whose near edges are all shared: it, or its
            // neighbour across the edge (at the same depth there), surely
            // covers.
            if !near_open {
                here.sure_z = here.sure_z.min(z + z_err + row.z_slope);
            }
        }
        let sure_z = here.sure_z;
        self.flags[p] = flags;
        // Behind what surely covers now, it is behind in the end (that
        // depth only comes nearer): never shown, not kept. (A pixel's
        // first winner displaces nothing.)
        if keep.tri == NONE || keep.z - keep.z_err >= sure_z {
            return;
        }
        self.samples.push(keep);
    }

    /// How many pixels from `pixel` on (up to `end`) no triangle comes near.
    #[inline]
    pub fn empty_run(&self, pixel: usize, end: usize) -> usize {
        self.flags[pixel..end]
            .iter()
            .position(|f| f & ANY != 0)
            .unwrap_or(end - pixel)
    }

    /// The winner of `pixel` where it is all the device may show (no other
    /// triangle near, the background surely covered), with whether it is
    /// near an edge: what [`Self::resolve`] gives there, without building
    /// a [`Visible`] (most covered pixels).
    #[inline]
    pub fn sole(&self, pixel: usize, next_extra: usize) -> Option<(u32, bool)> {
        let flags = self.flags[pixel];
        let here = &self.px[pixel];
        let extra = self.extras.get(next_extra).map(|e| e.pixel as usize);
        let background = self.background(pixel);
        (flags & ANY != 0 && here.winner != NONE && extra != Some(pixel) && !background)
            .then_some((here.winner, flags & WINNER_NEAR_EDGE != 0))
    }

    /// Whether the background may show at a pixel a triangle comes near: no
    /// triangle surely covers it, and one is near an open edge.
    #[inline]
    fn background(&self, pixel: usize) -> bool {
        self.px[pixel].sure_z.is_infinite() && self.flags[pixel] & OPEN != 0
    }

    /// What the device may show at `pixel`; `next_extra` is the caller's
    /// place in the band's extras (pixels are visited in order).
    #[inline]
    pub fn resolve(&self, pixel: usize, next_extra: &mut usize, out: &mut Visible) {
        out.accepted.clear();
        out.winner = None;
        out.background = false;
        out.edge = false;
        out.depth_tie = false;
        let flags = self.flags[pixel];
        if flags & ANY == 0 {
            return;
        }
        let here = &self.px[pixel];
        let w = here.winner;
        if w != NONE {
            out.winner = Some(w);
            out.accepted.push(w);
            out.edge = flags & WINNER_NEAR_EDGE != 0;
        }
        while let Some(e) = self.extras.get(*next_extra) {
            if e.pixel as usize != pixel {
                break;
            }
            *next_extra += 1;
            out.accepted.push(e.tri);
            if e.near_edge {
                out.edge = true;
            } else {
                out.depth_tie = true;
            }
        }
        out.background = self.background(pixel);
        if out.background {
            out.edge = true;
        }
    }
}

/// Which triangles the device may show at a pixel.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Visible {
    /// The triangle the rules above pick (first the strict winner).
    pub winner: Option<u32>,
    /// Every triangle the device may show instead (the winner first).
    pub accepted: Vec<u32>,
    /// The background may show (near a silhouette, no triangle surely covers).
    pub background: bool,
    pub edge: bool,
    /// Several triangles at depths within their error: a depth-test branch.
    pub depth_tie: bool,
}
