//! Property tests (proptest) of the CPU reference: for random finite
//! in-domain inputs of every corpus lighting model, lighting one point is
//! finite, each term stays in its range, a tiny input change gives a
//! bounded output change away from flagged points, rotating the whole
//! camera-space configuration changes no lit colour, and scaling the
//! colours scales the result. No GPU: these test the reference itself.

use proptest::prelude::*;

use shadercheck::corpus::{Ambient, LightingModel, Manifest};
use shadercheck::reference::{
    evaluate_point, Bounded, PointInputs, PointOutput, PointRef, Profile, Uniforms,
};
use shadercheck::scene::effects::Effects;
use shadercheck::scene::Material;

fn models() -> Vec<LightingModel> {
    let m = Manifest::load("glsl/programs.toml".as_ref()).unwrap();
    m.programs.iter().filter_map(|p| p.model.clone()).collect()
}

/// One lighting configuration in camera space.
#[derive(Debug, Clone)]
struct Config {
    model: usize,
    n: [f64; 3],
    e: [f64; 3],
    l: [f64; 3],
    kd: [f64; 4],
    ka: [f64; 4],
    ks: [f64; 4],
    shininess: f64,
    /// The spot's axis is `-(l rotated by this angle)`: inside or outside.
    spot_off: f64,
}

fn vector() -> impl Strategy<Value = [f64; 3]> {
    // Length 0.1 to 10, any direction: in the domain (no zero vectors).
    (prop::array::uniform3(-1.0f64..1.0), 0.1f64..10.0)
        .prop_filter("not too short to give a direction", |(v, _)| {
            v.iter().map(|c| c * c).sum::<f64>() > 0.01
        })
        .prop_map(|(v, len)| {
            let k = len / v.iter().map(|c| c * c).sum::<f64>().sqrt();
            v.map(|c| c * k)
        })
}

fn colour() -> impl Strategy<Value = [f64; 4]> {
    prop::array::uniform4(0.0f64..1.0)
}

fn config() -> impl Strategy<Value = Config> {
    (
        0..models().len(),
        (vector(), vector(), vector()),
        (colour(), colour(), colour()),
        1.0f64..200.0,
        0.0f64..0.6,
    )
        .prop_map(
            |(model, (n, e, l), (kd, ka, ks), shininess, spot_off)| Config {
                model,
                n,
                e,
                l,
                kd,
                ka,
                ks,
                shininess,
                spot_off,
            },
        )
}

fn f32s<const N: usize>(v: [f64; N]) -> [f32; N] {
    v.map(|c| c as f32)
}

fn normalized(v: [f64; 3]) -> [f64; 3] {
    let k = 1.0 / v.iter().map(|c| c * c).sum::<f64>().sqrt();
    v.map(|c| c * k)
}

/// Rotation about the y axis then the x axis.
fn rotate(v: [f64; 3], a: f64, b: f64) -> [f64; 3] {
    let (s, c) = a.sin_cos();
    let v = [c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]];
    let (s, c) = b.sin_cos();
    [v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]]
}

fn spot_axis(c: &Config) -> [f64; 3] {
    // Pointing away from the light: minus the light vector, turned.
    rotate(normalized(c.l), c.spot_off, 0.0).map(|x| -x)
}

fn uniforms(c: &Config, spot: [f64; 3]) -> Uniforms {
    Uniforms {
        spot_direction: f32s(spot),
        cutoff: 0.3,
        cos_cutoff: 0.3f32.cos(),
        diffuse: f32s(c.kd),
        ambient: f32s(c.ka),
        specular: f32s(c.ks),
        emissive: [0.0; 4],
        shininess: c.shininess as f32,
        ..Uniforms::default()
    }
}

fn material(c: &Config) -> Material {
    Material {
        diffuse: c.kd,
        ambient: c.ka,
        specular: c.ks,
        emissive: [0.0, 0.0, 0.0, 1.0],
        shininess: toml::Spanned::new(0..0, c.shininess),
    }
}

fn light(fx: &Effects, u: &Uniforms, n: [f64; 3], e: [f64; 3], l: [f64; 3]) -> PointRef {
    let inputs = PointInputs::Vectors {
        normal: f32s(n),
        eye: f32s(e),
        light: f32s(l),
    };
    evaluate_point(u, fx, &Profile::LAVAPIPE, inputs, PointOutput::Colour)
}

fn lit(c: &Config) -> (Effects, PointRef) {
    let fx = Effects::derive(&models()[c.model], &material(c));
    let u = uniforms(c, spot_axis(c));
    let r = light(&fx, &u, c.n, c.e, c.l);
    (fx, r)
}

/// A point where a branch is within its bound or a hard case is met.
fn flagged(r: &PointRef) -> bool {
    r.ctx.unsure != 0 || r.ctx.hard != 0 || r.ctx.open != 0
}

fn first(r: &PointRef) -> &[Bounded] {
    &r.alts[0]
}

/// 2,000 cases; under `CI=true` a fixed seed (`PROPTEST_RNG_SEED`
/// overrides it), so a CI failure repeats; elsewhere proptest's own.
fn run_config() -> ProptestConfig {
    let mut c = ProptestConfig::with_cases(2000);
    if std::env::var("CI").as_deref() == Ok("true") && std::env::var("PROPTEST_RNG_SEED").is_err() {
        c.rng_seed = proptest::test_runner::RngSeed::Fixed(0x5eed_5eed);
    }
    c
}

proptest! {
    #![proptest_config(run_config())]

    #[test]
    fn lighting_a_point_in_the_domain_is_finite(c in config()) {
        let (_, r) = lit(&c);
        for alt in &r.alts {
            for b in alt {
                prop_assert!(b.v.is_finite() && b.e.is_finite(), "{c:?}: {alt:?}");
            }
        }
    }

    #[test]
    fn each_term_stays_within_its_range(c in config()) {
        let model = &models()[c.model];
        let all = Effects::derive(model, &material(&c));
        let only = |diffuse: bool, specular: bool| Effects {
            diffuse,
            specular: specular && all.specular,
            ambient: Ambient::None,
            emissive: false,
            ..all.clone()
        };
        let u = uniforms(&c, spot_axis(&c));
        // Diffuse alone lies in [0, Kd]; specular alone in [0, Ks].
        for (fx, top) in [(only(true, false), c.kd), (only(false, true), c.ks)] {
            let r = light(&fx, &u, c.n, c.e, c.l);
            for alt in &r.alts {
                for (ch, b) in alt.iter().enumerate().take(3) {
                    prop_assert!(b.v >= -b.e && b.v <= top[ch] + b.e, "{c:?}: {b:?} vs {top:?}");
                }
            }
        }
    }

    #[test]
    fn a_tiny_input_change_gives_a_bounded_output_change(c in config(), axis in 0usize..3) {
        let (fx, r) = lit(&c);
        let delta = 1e-5;
        let mut l2 = c.l;
        let len = c.l.iter().map(|x| x * x).sum::<f64>().sqrt();
        l2[axis] += delta * len;
        let u = uniforms(&c, spot_axis(&c));
        let r2 = light(&fx, &u, c.n, c.e, l2);
        // Away from branches (n.l or the cone's border within 1e-3) and
        // the half vector's singularity, the equations are Lipschitz in l.
        // With |d l| / |l| <= d (the step and both inputs' f32 rounding):
        // - a normalised vector moves by at most 2 d (|a/|a| - b/|b|| <=
        //   2 |a - b| / |a|), so n.l by 2 d and the diffuse term by 2 Kd d;
        // - the half vector, normalize(l + e), by 2 (2 d) / |l + e|, and the
        //   reflection vector, -l + 2 (n.l) n, by 3 (2 d); x^s moves by at
        //   most s |d x| for x in [0, 1] (the mean value theorem), so the
        //   specular term by Ks s 6 d / min(1, |l + e|) either way;
        // - the rest (ambient, emissive, a hard spot cutoff away from its
        //   border, GL's constant attenuation) does not depend on l.
        let (nu, eu, lu) = (normalized(c.n), normalized(c.e), normalized(c.l));
        let nl: f64 = (0..3).map(|i| nu[i] * lu[i]).sum();
        let le = (0..3).map(|i| (lu[i] + eu[i]).powi(2)).sum::<f64>().sqrt();
        let near_branch = nl.abs() < 1e-3 || (c.spot_off - 0.3).abs() < 1e-3;
        prop_assume!(!flagged(&r) && !flagged(&r2) && !near_branch && le > 0.1);
        // The step, and each input's rounding to f32 (half an ULP a
        // component: 2^-24 of |l| in length, twice).
        let d = delta + 2.0 * 3f64.sqrt() * 2f64.powi(-24);
        for ch in 0..4 {
            let allowed = (2.0 * c.kd[ch] + 6.0 * c.shininess * c.ks[ch] / le.min(1.0)) * d;
            let (a, b) = (first(&r)[ch], first(&r2)[ch]);
            prop_assert!((a.v - b.v).abs() <= allowed + a.e + b.e, "{c:?} ch {ch}: {a:?} -> {b:?}");
        }
    }

    #[test]
    fn rotating_camera_model_and_light_together_changes_no_colour(
        c in config(),
        a in -3.1f64..3.1,
        b in -1.5f64..1.5,
    ) {
        let (fx, r) = lit(&c);
        let rot = |v: [f64; 3]| rotate(v, a, b);
        let u = uniforms(&c, rot(spot_axis(&c)));
        let r2 = light(&fx, &u, rot(c.n), rot(c.e), rot(c.l));
        prop_assume!(!flagged(&r) && !flagged(&r2));
        for ch in 0..4 {
            let (x, y) = (first(&r)[ch], first(&r2)[ch]);
            // The rotated inputs are rounded to f32 again: a relative
            // change of 2^-24 per component, through the Lipschitz bound.
            let k = c.kd[ch] + c.shininess * c.ks[ch] + 1.0;
            let rounding = 10.0 * k * 6e-8;
            prop_assert!((x.v - y.v).abs() <= x.e + y.e + rounding, "{c:?} ch {ch}: {x:?} vs {y:?}");
        }
    }

    #[test]
    fn scaling_the_colours_scales_the_result(c in config(), k in 0.1f64..4.0) {
        // The notes' shaders have no light colour: GL's light x material
        // product is the material colour here, so scaling every colour
        // the equation reads is scaling the light.
        let (_, r) = lit(&c);
        let scaled = Config {
            kd: c.kd.map(|x| x * k),
            ka: c.ka.map(|x| x * k),
            ks: c.ks.map(|x| x * k),
            ..c.clone()
        };
        let (fx, r2) = lit(&scaled);
        prop_assume!(!flagged(&r) && !flagged(&r2));
        let alpha_one = fx.alpha == shadercheck::corpus::AlphaOut::One;
        for ch in 0..if alpha_one { 3 } else { 4 } {
            let (x, y) = (first(&r)[ch], first(&r2)[ch]);
            // Both colours are rounded to f32: half an ULP each, scaled.
            let rounding = 2.0 * 6e-8 * y.v.abs();
            prop_assert!((y.v - k * x.v).abs() <= k * x.e + y.e + rounding, "{c:?} ch {ch}: {k} x {x:?} vs {y:?}");
        }
    }
}
