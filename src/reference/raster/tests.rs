use super::*;

fn vert(x: f32, y: f32) -> WindowVertex {
    WindowVertex {
        x,
        y,
        z: 0.5,
        inv_w: 1.0,
        fx: ((x - 0.5) * SUBPIXEL).round_ties_even() as i64,
        fy: ((y - 0.5) * SUBPIXEL).round_ties_even() as i64,
        err: [0.0; 3],
        snap: 0.0,
    }
}

/// `v` as a device of `bits` sub-pixel bits snaps it.
fn snapped(v: &WindowVertex, bits: u32) -> (f64, f64) {
    let s = f64::from(1u32 << bits);
    let at = |c: f32| (f64::from(c - 0.5) * s).round() / s + 0.5;
    (at(v.x), at(v.y))
}

/// Random triangles (slivers among them) snapped as SwiftShader does
/// (4 bits): wherever the snapped triangle turns or flattens, the
/// reference said its facing was unsure.
#[test]
fn a_triangle_turns_at_a_coarser_snap_only_where_its_facing_is_unsure() {
    let mut next = xorshift(0x51f7_5a4d_0000_0001);
    let (mut turned, mut unsure) = (0, 0);
    for _ in 0..20_000 {
        let (cx, cy) = (4.0 + next(24.0), 4.0 + next(24.0));
        let (dx, dy) = (next(6.0) - 3.0, next(6.0) - 3.0);
        // Nearly collinear third vertex: a sliver of width up to 0.2 px.
        let (t, off) = (next(2.0) - 0.5, next(0.4) - 0.2);
        let (nx, ny) = (-dy, dx);
        let n = (nx * nx + ny * ny).sqrt().max(1e-3);
        let mut w = vec![
            vert(cx, cy),
            vert(cx + dx, cy + dy),
            vert(cx + t * dx + off * nx / n, cy + t * dy + off * ny / n),
        ];
        for v in &mut w {
            v.snap = 1.0 / 32.0;
        }
        let Some(tri) = setup([0, 1, 2], &w, 40, 40) else {
            continue;
        };
        let s: Vec<(f64, f64)> = tri.v.iter().map(|&i| snapped(&w[i as usize], 4)).collect();
        let area = (s[1].0 - s[0].0) * (s[2].1 - s[0].1) - (s[1].1 - s[0].1) * (s[2].0 - s[0].0);
        // The oriented triangle has positive area in the reference's
        // (y-down) edge convention; the snapped one must agree.
        let reference = {
            let p: Vec<&WindowVertex> = tri.v.iter().map(|&i| &w[i as usize]).collect();
            ((p[1].fx - p[0].fx) * (p[2].fy - p[0].fy) - (p[1].fy - p[0].fy) * (p[2].fx - p[0].fx))
                .signum() as f64
        };
        unsure += usize::from(tri.unsure_facing);
        if area * reference <= 0.0 {
            turned += 1;
            assert!(tri.unsure_facing, "{s:?} turned, facing said sure");
        }
    }
    // Not vacuous: slivers do turn, and not every triangle is unsure.
    assert!(turned > 100, "{turned}");
    assert!(unsure < 20_000, "{unsure}");
}

/// The depth of a plane through vertices snapped to 4 bits lies within
/// [`Tri::depth`]'s bound of the reference's plane, at the pixel
/// centres of triangles whose facing is sure.
#[test]
fn depth_from_coarsely_snapped_vertices_is_within_its_bound() {
    let mut next = xorshift(0x51f7_5a4d_0000_0002);
    let mut checked = 0;
    for _ in 0..5_000 {
        let mut w: Vec<WindowVertex> = (0..3)
            .map(|_| {
                let mut v = vert(2.0 + next(28.0), 2.0 + next(28.0));
                v.z = next(1.0);
                v.snap = 1.0 / 32.0;
                v
            })
            .collect();
        w.iter_mut().for_each(|v| v.inv_w = 1.0);
        let Some(t) = setup([0, 1, 2], &w, 32, 32) else {
            continue;
        };
        if t.unsure_facing {
            continue;
        }
        let s: Vec<(f64, f64)> = t.v.iter().map(|&i| snapped(&w[i as usize], 4)).collect();
        let moved: [WindowVertex; 3] = std::array::from_fn(|k| WindowVertex {
            x: s[k].0 as f32,
            y: s[k].1 as f32,
            ..w[t.v[k] as usize]
        });
        let lambda = barycentric_planes(&moved);
        let z = combine(&lambda, moved.map(|q| f64::from(q.z)));
        for py in t.y0..=t.y1 {
            for px in t.x0..=t.x1 {
                let (x, y) = (f64::from(px) + 0.5, f64::from(py) + 0.5);
                let inside = t.lambda.iter().all(|l| l.at(x, y) >= 0.0);
                if !inside {
                    continue;
                }
                let (zr, err) = t.depth(x, y);
                let d = (z.at(x, y) - zr).abs();
                assert!(d <= err, "{d} > {err} at ({x}, {y}) of {s:?}");
                checked += 1;
            }
        }
    }
    assert!(checked > 10_000, "{checked}");
}

#[test]
fn a_shared_edge_through_pixel_centres_covers_each_pixel_once() {
    // Two triangles splitting a square along its diagonal, every vertex
    // on a pixel centre: each pixel centre on the diagonal belongs to
    // exactly one of them.
    let w = [
        vert(0.5, 0.5),
        vert(8.5, 0.5),
        vert(8.5, 8.5),
        vert(0.5, 8.5),
    ];
    let t1 = setup([0, 1, 2], &w, 16, 16).unwrap();
    let t2 = setup([0, 2, 3], &w, 16, 16).unwrap();
    for py in 0..16 {
        for px in 0..16 {
            let cov = |t: &Tri| {
                let e = t.edges(px, py);
                (0..3).all(|k| e[k] > 0 || (e[k] == 0 && t.topleft[k]))
            };
            let inside = px <= 8 && py <= 8;
            let n = usize::from(cov(&t1)) + usize::from(cov(&t2));
            assert!(n <= 1, "pixel {px},{py} covered twice");
            if inside && px < 8 && py < 8 {
                assert_eq!(n, 1, "pixel {px},{py} not covered");
            }
        }
    }
}

/// A fixed xorshift sequence of numbers in `[0, m)`.
fn xorshift(mut x: u64) -> impl FnMut(f32) -> f32 {
    move |m| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x % 100_000) as f32 / 100_000.0 * m
    }
}

/// Triangles of every orientation and size, slivers and pixel-sized
/// ones included, with their edge margins.
fn random_triangles(seed: u64) -> Vec<(Tri, [f64; 3])> {
    let mut next = xorshift(seed);
    (0..500)
        .filter_map(|_| {
            let s = if next(1.0) < 0.5 { 4.0 } else { 40.0 };
            let (cx, cy) = (next(20.0), next(20.0));
            let w = [0, 1, 2].map(|_| vert(cx + next(s), cy + next(s)));
            let t = setup([0, 1, 2], &w, 64, 64)?;
            let thr = std::array::from_fn(|k| t.margin * t.len[k]);
            Some((t, thr))
        })
        .collect()
}

#[test]
fn a_row_span_holds_every_pixel_the_edge_test_keeps() {
    let mut kept = 0;
    for (t, thr) in random_triangles(0x9e37_79b9_7f4a_7c15) {
        for py in t.y0..=t.y1 {
            let span = t.span(py, &thr);
            let mut row = None;
            for px in t.x0..=t.x1 {
                let e = t.edges(px, py).map(|v| v as f64);
                if (0..3).all(|k| e[k] >= -thr[k]) {
                    kept += 1;
                    let (lo, hi) = span.expect("a row with a kept pixel has a span");
                    assert!(
                        (lo..=hi).contains(&px),
                        "pixel {px},{py} outside {lo}..={hi}"
                    );
                    row = Some((row.map_or(px, |(a, _)| a), px));
                }
            }
            // And tight: at most a pixel more at an end.
            if let (Some((lo, hi)), Some((a, b))) = (span, row) {
                assert!(a - lo <= 1 && hi - b <= 1, "{lo}..={hi} for {a}..={b}");
            }
        }
    }
    assert!(kept > 10_000, "{kept}");
}

#[test]
fn nearest_is_below_every_depth_the_first_pass_tests() {
    // Depth planes of every slope and offset (a far side skipped by it
    // must leave each of its pixels at the first depth test).
    let mut tested = 0;
    for (mut t, _) in random_triangles(0x1234_5678_9abc_def1) {
        let mut next = xorshift(t.a[0] as u64 ^ 0x9e37_79b9);
        t.z = Plane {
            a0: f64::from(next(2.0)) - 1.0,
            dx: (f64::from(next(2.0)) - 1.0) * 1e-2,
            dy: (f64::from(next(2.0)) - 1.0) * 1e3,
        };
        let (first, last) = (t.y0 + (t.y1 - t.y0) / 3, t.y1);
        let nearest = BandCoverage::nearest(&t, first, last);
        for py in first..=last {
            for px in t.x0..=t.x1 {
                let (x, y) = (f64::from(px) + 0.5, f64::from(py) + 0.5);
                let (z, z_err) = t.depth(x, y);
                let z = z - z_err;
                assert!(z >= nearest, "{z} < {nearest} at {px},{py}");
                tested += 1;
            }
        }
    }
    assert!(tested > 10_000, "{tested}");
}

#[test]
fn a_row_interior_is_exactly_the_pixels_inside_by_more_than_the_margin() {
    // The fast run of `triangle` skips the edge tests: it must hold
    // every pixel that passes them strictly and far from every edge,
    // and no other.
    let mut inside = 0;
    for (t, thr) in random_triangles(0x2545_f491_4f6c_dd1d) {
        let inner = thr.map(|t| (t.ceil() as i64).max(1));
        for py in t.y0..=t.y1 {
            let Some((lo, hi)) = t.span(py, &thr) else {
                continue;
            };
            let (a, b) = t.interior(py, &inner, lo, hi);
            assert!(lo <= a && a <= b && b <= hi + 1, "{a}..{b} in {lo}..={hi}");
            for px in lo..=hi {
                let e = t.edges(px, py);
                let far = (0..3).all(|k| e[k] > 0 && e[k].abs() >= inner[k]);
                assert_eq!(far, (a..b).contains(&px), "pixel {px},{py}, {a}..{b}");
                inside += usize::from(far);
            }
        }
    }
    assert!(inside > 10_000, "{inside}");
}

#[test]
fn the_first_pass_gives_the_same_coverage_whichever_triangles_it_defers() {
    // Overlapping triangles of both orientations at a few depths (ties
    // included), some sharing vertices (shared edges): deferring any of
    // them to the end of the bin must not change what any pixel may
    // show.
    let mut next = xorshift(0x0bad_5eed_1234_5678);
    let (width, rows) = (32, 16);
    let (mut deferred, mut overlaps) = (0, 0);
    for _ in 0..60 {
        let mut w = Vec::new();
        for _ in 0..24 {
            let z = (next(3.0).floor() + 1.0) / 4.0;
            let (cx, cy) = (next(28.0), next(14.0));
            for _ in 0..3 {
                let z = if next(1.0) < 0.3 { next(1.0) } else { z };
                w.push(WindowVertex {
                    z,
                    ..vert(cx + next(10.0), cy + next(10.0))
                });
            }
        }
        let idx = |i: u32| {
            // Every fourth triangle takes a vertex of the one before.
            let v = [3 * i, 3 * i + 1, 3 * i + 2];
            if i % 4 == 3 {
                [v[0], v[1], v[2] - 3]
            } else {
                v
            }
        };
        let mut tris: Vec<Tri> = (0..24)
            .filter_map(|i| setup(idx(i), &w, width, 64))
            .collect();
        link_edges(&mut tris, &w);
        let bin: Vec<u32> = (0..tris.len() as u32)
            .filter(|&i| tris[i as usize].y0 < rows)
            .collect();
        let visible = |tris: &[Tri]| {
            let mut c = BandCoverage::default();
            c.fill(tris, &bin, width, 0, rows);
            let (mut next_extra, mut v) = (0, Visible::default());
            (0..(width * rows) as usize)
                .map(|p| {
                    c.resolve(p, &mut next_extra, &mut v);
                    v.clone()
                })
                .collect::<Vec<_>>()
        };
        let in_order = visible(&tris);
        overlaps += in_order.iter().filter(|v| v.accepted.len() > 1).count();
        for t in tris.iter_mut() {
            t.deferred = next(1.0) < 0.5;
            deferred += usize::from(t.deferred);
        }
        assert_eq!(in_order, visible(&tris));
    }
    assert!(deferred > 200 && overlaps > 100, "{deferred} {overlaps}");
}

#[test]
fn an_edge_is_shared_only_with_a_neighbour_on_its_other_side() {
    // A quad of two triangles whose diagonal's ends are duplicated
    // vertices (a patch seam), and a third triangle lying over the
    // first, on the same side of their common edge.
    let w = [
        vert(1.0, 1.0),
        vert(9.0, 1.0),
        vert(9.0, 9.0),
        vert(1.0, 9.0),
        vert(1.0, 1.0),
        vert(9.0, 9.0),
        vert(5.0, 4.0),
    ];
    let mut tris: Vec<Tri> = [[0, 1, 2], [4, 5, 3], [0, 1, 6]]
        .into_iter()
        .map(|i| setup(i, &w, 16, 16).unwrap())
        .collect();
    link_edges(&mut tris, &w);
    let open = |t: &Tri, a: usize, b: usize| {
        let at = |i: u32| (w[i as usize].fx, w[i as usize].fy);
        let (pa, pb) = (at(a as u32), at(b as u32));
        let k = (0..3)
            .find(|&k| {
                let e = (at(t.v[k]), at(t.v[(k + 1) % 3]));
                e == (pa, pb) || e == (pb, pa)
            })
            .unwrap();
        t.open[k]
    };
    // The diagonal is shared; the quad's border is not.
    assert!(!open(&tris[0], 0, 2) && !open(&tris[1], 4, 5));
    assert!(open(&tris[0], 0, 1) && open(&tris[0], 1, 2));
    assert!(open(&tris[1], 5, 3) && open(&tris[1], 3, 4));
    // The edge 0-1 of the overlapping triangle runs the same way as the
    // first triangle's: no neighbour across it.
    assert!(open(&tris[2], 0, 1) && open(&tris[2], 1, 6));
}

#[test]
fn barycentrics_are_one_at_their_vertex() {
    let w = [vert(1.0, 1.0), vert(9.0, 2.0), vert(3.0, 7.0)];
    let t = setup([0, 1, 2], &w, 16, 16).unwrap();
    for (i, &vi) in t.v.iter().enumerate() {
        let p = w[vi as usize];
        let l = t.lambda[i].at(f64::from(p.x), f64::from(p.y));
        assert!((l - 1.0).abs() < 1e-12);
    }
}
