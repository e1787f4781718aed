//! The band pass: each band's pixels queued by coverage, single-triangle
//! pixels shaded in lane groups, the rest one at a time, and each pixel's
//! alternatives where a rasterization rule or a branch leaves a choice.

use super::*;

impl<N: Num> Reference<N> {
    /// [`Self::band`], inlined into [`band_avx2`] so that the rasterizer's
    /// loops and roundings (`ceil`, `floor`: a library call each without
    /// SSE4.1) are built for the CPU's vector extensions.
    #[cfg_attr(not(debug_assertions), inline(always))]
    pub(super) fn band_in(&self, b: usize, out: &mut Band) {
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
            (Some(lp), Varyings::Vectors { vectors, .. }) => Some((lp, vectors.as_slice())),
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
    pub(super) fn queue(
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
    pub(super) fn coverage(vis: &Visible, first: usize) -> RefPixel {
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

    pub(super) fn pixel(&self, x: f64, y: f64, vis: &Visible, alts: &mut Vec<Alt>) -> RefPixel {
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
    pub(super) fn flush(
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
    pub(super) fn flush_in<L: lanes::Wide>(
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
    pub(super) fn shade_at(&self, t: &Tri, x: f64, y: f64, alts: &mut Vec<Alt>) -> (bool, u16) {
        let start = alts.len();
        let bary = self.barycentrics(t, x, y);
        let (unsure, hard) = self.lit_at(t, &bary, (x, y), alts);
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
    pub(super) fn barycentrics<F: num::Real>(&self, t: &Tri, x: F, y: F) -> Barycentrics<F> {
        self.planes(t).at(x, y)
    }

    /// What a triangle's barycentrics are computed from, in every lane.
    #[cfg_attr(not(debug_assertions), inline(always))]
    pub(super) fn planes<F: num::Real>(&self, t: &Tri) -> Planes<F> {
        Planes::of(t, &self.window)
    }

    /// The lit values of one triangle at a pixel centre.
    pub(super) fn lit_at(
        &self,
        t: &Tri,
        bary: &Barycentrics,
        at: (f64, f64),
        alts: &mut Vec<Alt>,
    ) -> (bool, u16) {
        let b = bary.b;
        let sliver = if bary.w_rel > SLIVER {
            shade::hard::SLIVER
        } else {
            0
        };
        match &self.varyings {
            Varyings::Program(p) => {
                let others = |x, y| self.barycentrics(t, x, y);
                (
                    false,
                    p.lit(t, bary, &others, at, self.clear, alts) | sliver,
                )
            }
            Varyings::Vectors {
                vectors,
                frame,
                shade,
            } => {
                let vs = t.v.map(|v| vectors[v as usize]);
                let mut ctx = Ctx::default();
                let longest = longest_normal::<N>(&vs);
                let unit = phong_vectors::<N>(&self.effects, &vs, longest, bary, &mut ctx);
                let c = lit_all(
                    *shade,
                    &self.effects,
                    frame,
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
