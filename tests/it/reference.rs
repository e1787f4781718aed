//! The reference's error bound, tested both ways on the CPU: an f32
//! evaluation of the same equations always falls inside it (thousands of
//! random inputs, every program's model), and it is not vacuous (a 1/1000
//! colour error on an ordinary lit point falls outside it).

use std::f32::consts::FRAC_1_SQRT_2;

use shadercheck::corpus::Manifest;
use shadercheck::reference::num::{Bounded, Num, Profile};
use shadercheck::reference::shade::{self, Ctx, Frame, Terms, Uniforms, V3};
use shadercheck::scene::effects::Effects;
use shadercheck::scene::Material;

/// xorshift64*: a fixed, dependency-free sequence.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f32 {
        (lo + (hi - lo) * self.next()) as f32
    }
    fn unit(&mut self) -> [f32; 3] {
        loop {
            let v = [
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            ];
            let l = v.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>().sqrt();
            if l > 0.2 && l < 1.0 {
                return v.map(|x| (f64::from(x) / l) as f32);
            }
        }
    }
}

fn material(rng: &mut Rng) -> Material {
    let mut c = || [0, 0, 0, 0].map(|_| f64::from(rng.range(0.0, 1.0)));
    let (d, a, s, e) = (c(), c(), c(), c());
    Material {
        diffuse: d,
        ambient: a,
        specular: s,
        emissive: e,
        shininess: toml::Spanned::new(0..0, f64::from(rng.range(1.0, 128.0))),
    }
}

fn uniforms(rng: &mut Rng, m: &Material) -> Uniforms {
    let col4 = |r: &mut Rng| {
        [
            r.range(-1.5, 1.5),
            r.range(-1.5, 1.5),
            r.range(-1.5, 1.5),
            0.0,
        ]
    };
    let mat4 = |r: &mut Rng| {
        let mut m = [col4(r), col4(r), col4(r), col4(r)];
        m[3] = [
            r.range(-2.0, 2.0),
            r.range(-2.0, 2.0),
            r.range(-6.0, -2.0),
            1.0,
        ];
        m
    };
    let view_model = mat4(rng);
    let view = mat4(rng);
    let f = |v: [f64; 4]| v.map(|x| x as f32);
    let d = rng.unit();
    let p = [
        rng.range(-5.0, 5.0),
        rng.range(-5.0, 5.0),
        rng.range(-5.0, 5.0),
    ];
    Uniforms {
        pvm: view_model,
        view_model,
        view,
        normal: [0, 1, 2].map(|c| [0, 1, 2].map(|r| view_model[c][r])),
        light_direction: [d[0], d[1], d[2], 0.0],
        light_position: [p[0], p[1], p[2], 1.0],
        spot_direction: rng.unit(),
        cutoff: rng.range(0.05, 1.5),
        cos_cutoff: rng.range(0.1, 0.99),
        diffuse: f(m.diffuse),
        ambient: f(m.ambient),
        specular: f(m.specular),
        emissive: f(m.emissive),
        shininess: *m.shininess.get_ref() as f32,
        ..Uniforms::default()
    }
}

/// One point lit in `N`, every side of an unsure branch for `Bounded`.
fn lit<N: Num>(fx: &Effects, u: &Uniforms, p: [f32; 3], n: [f32; 3], flips: u8) -> ([N; 4], Ctx) {
    let mut ctx = Ctx::with_flips(flips);
    let [nn, e, l] = shade::vertex_vectors::<N>(u, fx, p, n, &mut ctx);
    let g = &fx.guards;
    let v: [V3<N>; 3] = [
        shade::unit(nn, g, &mut ctx),
        shade::unit(e, g, &mut ctx),
        shade::unit(l, g, &mut ctx),
    ];
    let frame = Frame::<N>::new(u, fx);
    let c = shade::shader::<N>(fx)(
        fx,
        &frame,
        v,
        &Profile::LAVAPIPE,
        &mut ctx,
        &mut Terms::default(),
    );
    (c, ctx)
}

#[test]
fn an_f32_evaluation_always_falls_inside_the_bound() {
    let manifest = Manifest::load("glsl/programs.toml".as_ref()).unwrap();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut checked = 0;
    for _ in 0..3000 {
        for spec in &manifest.programs {
            let m = material(&mut rng);
            let fx = Effects::derive(spec.model.as_ref().unwrap(), &m);
            let u = uniforms(&mut rng, &m);
            let p = [
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ];
            let n = rng.unit();
            let (f, _) = lit::<f32>(&fx, &u, p, n, 0);
            let (b, ctx) = lit::<Bounded>(&fx, &u, p, n, 0);
            if ctx.hard != 0 {
                continue;
            }
            // The f32 run may take the other side of an unsure branch.
            let sides: Vec<[Bounded; 4]> = std::iter::once(b)
                .chain(
                    (1..=ctx.unsure)
                        .filter(|s| s & !ctx.unsure == 0)
                        .map(|s| lit::<Bounded>(&fx, &u, p, n, s).0),
                )
                .collect();
            let inside = sides
                .iter()
                .any(|b| (0..4).all(|c| (f64::from(f[c]) - b[c].v).abs() <= b[c].e));
            assert!(inside, "{}: f32 {f:?} outside {sides:?}", spec.name);
            checked += 1;
        }
    }
    assert!(checked > 20_000, "{checked}");
}

#[test]
fn the_bound_is_not_vacuous_on_an_ordinary_lit_point() {
    let manifest = Manifest::load("glsl/programs.toml".as_ref()).unwrap();
    let mut rng = Rng(7);
    for spec in &manifest.programs {
        let m = Material {
            diffuse: [0.6, 0.8, 0.6, 1.0],
            ambient: [0.2, 0.266, 0.2, 1.0],
            specular: [1.0; 4],
            emissive: [0.0, 0.0, 0.0, 1.0],
            shininess: toml::Spanned::new(0..0, 32.0),
        };
        let fx = Effects::derive(spec.model.as_ref().unwrap(), &m);
        let mut u = uniforms(&mut rng, &m);
        // Camera at the origin looking down -z at a point facing it, light
        // from 45 degrees, inside any spot cone.
        let id = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, -3.0, 1.0],
        ];
        u.view_model = id;
        u.view = id;
        u.normal = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        u.light_direction = [0.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.0];
        u.light_position = [0.0, 3.0, 3.0, 1.0];
        u.spot_direction = [0.0, -FRAC_1_SQRT_2, -FRAC_1_SQRT_2];
        u.cutoff = 0.5;
        u.cos_cutoff = 0.9;
        let (b, ctx) = lit::<Bounded>(&fx, &u, [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0);
        assert_eq!(ctx.unsure, 0, "{}", spec.name);
        for (c, v) in b.iter().enumerate() {
            assert!(
                v.e < 1e-3,
                "{} channel {c}: bound {} admits a 1/1000 error",
                spec.name,
                v.e
            );
            assert!(
                v.e > 0.0 || c == 3,
                "{} channel {c}: a zero bound",
                spec.name
            );
        }
    }
}

/// Every pixel of a frame, lit in lane groups of `kind` and by the scalar
/// path.
fn bands_agree(scene: &std::path::Path, kind: shadercheck::reference::LaneKind) -> (usize, usize) {
    use shadercheck::reference::{Band, Reference};
    use shadercheck::render;
    let p = render::prepare(scene).expect("the scene prepares");
    let spec = &p.program.spec;
    let build = || {
        Reference::new(
            spec.model.as_ref().unwrap(),
            Effects::derive(spec.model.as_ref().unwrap(), &p.scene.material),
            &p.values,
            &p.mesh,
            (p.scene.width(), p.scene.height()),
            p.scene.image.background,
            Profile::LAVAPIPE,
        )
        .unwrap()
    };
    let (lanes, scalar) = (build(), build().scalar_only());
    if !lanes.lanes() {
        return (0, 0);
    }
    let lanes = lanes
        .with_lane_kind(kind)
        .expect("a lane type this CPU has");
    assert_eq!(lanes.lane_kind(), Some(kind));
    let (mut a, mut b) = (Band::default(), Band::default());
    let (mut lit, mut laned) = (0, 0);
    for band in 0..lanes.bands() {
        lanes.band(band, &mut a);
        scalar.band(band, &mut b);
        assert_eq!(a.pixels.len(), b.pixels.len());
        for (i, (pa, pb)) in a.pixels.iter().zip(&b.pixels).enumerate() {
            let at = format!("{}: band {band} pixel {i}", scene.display());
            let strip = |p: &shadercheck::reference::RefPixel| {
                (
                    p.covered,
                    p.background_ok,
                    p.likely_background,
                    p.edge,
                    p.ambiguous,
                    p.hard,
                )
            };
            assert_eq!(strip(pa), strip(pb), "{at}");
            let (xa, xb) = (a.alts_of(pa), b.alts_of(pb));
            assert_eq!(xa.len(), xb.len(), "{at}");
            for (x, y) in xa.iter().zip(xb) {
                // Bit for bit: the same operations in the same order.
                assert_eq!(x.value.map(f64::to_bits), y.value.map(f64::to_bits), "{at}");
                assert_eq!(x.bound.map(f64::to_bits), y.bound.map(f64::to_bits), "{at}");
                assert_eq!(x.terms, y.terms, "{at}");
            }
            lit += usize::from(pa.covered);
        }
        laned += a.lane_lit as usize;
        assert_eq!(b.lane_lit, 0);
    }
    (lit, laned)
}

/// The scenes whose model is lit per pixel by the notes' equations (Phong
/// shading, no GL 2.1 state; a texture is left out of these frames).
const LANE_SCENES: usize = 12;

#[test]
fn lane_groups_light_every_pixel_as_the_scalar_path_does() {
    let mut scenes: Vec<_> = std::fs::read_dir("scenes")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    // Every lane type this CPU can run, each forced in turn (a type it
    // cannot run cannot be tested here: AVX-512 on a CPU without it).
    let kinds = shadercheck::reference::LaneKind::available();
    eprintln!("lane types this CPU runs: {kinds:?}");
    for kind in kinds {
        let mut checked = 0;
        for s in &scenes {
            let (lit, laned) = bands_agree(s, kind);
            eprintln!(
                "{kind:?} {}: {laned} of {lit} covered pixels lit in lanes",
                s.display()
            );
            // Not vacuous: most pixels take the lane path (edges, depth ties
            // and unsure branches are a minority); a scene off it gives
            // (0, 0).
            assert!(
                lit == 0 || laned * 2 > lit,
                "{kind:?} {}: {laned} of {lit} in lanes",
                s.display()
            );
            checked += usize::from(lit > 0);
        }
        assert_eq!(checked, LANE_SCENES, "{kind:?}: scenes on the lane path");
    }
}
