//! OpenGL 2.1's lighting equation (the OpenGL 2.1 specification, section
//! 2.14.1), as the fixed-function era's shaders compute it from the
//! built-in state (`gl_LightSource[i]`, `gl_FrontLightProduct[i]`,
//! `gl_FrontLightModelProduct`):
//!
//! ```text
//! colour = sceneColor + sum over lights i of
//!          att_i * spot_i * (a_i + max(n.VP_i, 0) d_i + f_i max(n.h_i, 0)^s s_i)
//! alpha  = the material's diffuse alpha
//! ```
//!
//! with `VP_i` the unit vector to the light (its direction when `w = 0`),
//! `att_i = 1 / (k0 + k1 d + k2 d^2)` for a positional light (1 for a
//! directional one), `spot_i = max(-VP_i . s_i, 0)^exponent` inside the cone
//! (0 outside, 1 without a spot: cutoff 180), `h_i = normalize(VP_i + e)`
//! with `e = normalize(-p)` (a local viewer) or `(0, 0, 1)`, and `f_i = 1`
//! where `n.VP_i > 0`. The two comparisons are branches whose either side
//! is an alternative when they are within their bound.

use super::num::Num;
use super::shade::{add, dot, normalize, Ctx, Frame, Terms, V3, V4};
use super::{Profile, RefError};
use crate::scene::effects::Effects;
use crate::scene::values::{SceneValues, Value};

/// The lights the reference evaluates (branch ids: two per light, of eight).
pub const GL_LIGHTS: usize = 3;

/// One light's state as GL is given it (f32).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GlLightUniform {
    pub position: [f32; 4],
    pub spot_direction: [f32; 3],
    pub spot_exponent: f32,
    pub spot_cutoff: f32,
    pub spot_cos_cutoff: f32,
    pub attenuation: [f32; 3],
    pub ambient: [f32; 4],
    pub diffuse: [f32; 4],
    pub specular: [f32; 4],
}

/// GL's state as it is given (f32). The products a shader reads
/// (`gl_FrontLightProduct`, `gl_FrontLightModelProduct`) are not inputs:
/// a GL implementation computes them itself, in f32, so the reference
/// derives them with the bound of that arithmetic ([`GlFrame::new`]); the
/// port's host computes them in f64 and rounds once, within that bound.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GlUniforms {
    pub lights: [GlLightUniform; GL_LIGHTS],
    pub material: [[f32; 4]; 4],
    pub light_model_ambient: [f32; 4],
}

/// The material's colours in [`GlUniforms::material`].
const AMBIENT: usize = 0;
const DIFFUSE: usize = 1;
const SPECULAR: usize = 2;
const EMISSION: usize = 3;

fn flat(values: &SceneValues, name: &str) -> Result<Vec<f32>, RefError> {
    let q: crate::scene::quantity::Quantity = name.parse().map_err(RefError::Quantity)?;
    match values.quantity(&q).map_err(RefError::Quantity)? {
        Value::Vector(v) => Ok(v.iter().map(|x| *x as f32).collect()),
        Value::Scalar(x) => Ok(vec![x as f32]),
        Value::Matrix(_) => Err(RefError::Quantity(format!("`{name}` is a matrix"))),
    }
}

impl GlUniforms {
    /// The state by the same quantities the packer and the GL side read.
    pub fn of(values: &SceneValues) -> Result<GlUniforms, RefError> {
        let field = |f: &str| flat(values, &format!("gl.light_source.{f}"));
        let (pos, sd, exp, cut, cos) = (
            field("position")?,
            field("spot_direction")?,
            field("spot_exponent")?,
            field("spot_cutoff")?,
            field("spot_cos_cutoff")?,
        );
        let k = [
            field("constant_attenuation")?,
            field("linear_attenuation")?,
            field("quadratic_attenuation")?,
        ];
        let (a, d, s) = (field("ambient")?, field("diffuse")?, field("specular")?);
        let v4 = |v: &[f32], i: usize| -> [f32; 4] { std::array::from_fn(|c| v[4 * i + c]) };
        let m = |f: &str| flat(values, &format!("material.{f}")).map(|v| v4(&v, 0));
        Ok(GlUniforms {
            lights: std::array::from_fn(|i| GlLightUniform {
                position: v4(&pos, i),
                spot_direction: std::array::from_fn(|c| sd[3 * i + c]),
                spot_exponent: exp[i],
                spot_cutoff: cut[i],
                spot_cos_cutoff: cos[i],
                attenuation: [k[0][i], k[1][i], k[2][i]],
                ambient: v4(&a, i),
                diffuse: v4(&d, i),
                specular: v4(&s, i),
            }),
            material: [m("ambient")?, m("diffuse")?, m("specular")?, m("emissive")?],
            light_model_ambient: v4(&flat(values, "gl.light_model.ambient")?, 0),
        })
    }
}

/// One light in `N`, its products with the material formed.
#[derive(Debug, Clone, Copy)]
pub struct GlLight<N> {
    pub position: V4<N>,
    pub spot_direction: V3<N>,
    pub spot_exponent: N,
    pub spot_cos_cutoff: N,
    /// `spotCutoff != 180`: the light is a spot.
    pub spot: bool,
    pub attenuation: [N; 3],
    /// `gl_FrontLightProduct[i]`.
    pub ambient: V4<N>,
    pub diffuse: V4<N>,
    pub specular: V4<N>,
}

#[derive(Debug, Clone, Copy)]
pub struct GlFrame<N> {
    pub lights: [GlLight<N>; GL_LIGHTS],
    /// `gl_FrontLightModelProduct.sceneColor`.
    pub scene_color: V4<N>,
}

impl<N: Copy> GlFrame<N> {
    /// The same lights in another number type.
    pub fn map<M: Copy>(&self, f: impl Fn(N) -> M + Copy) -> GlFrame<M> {
        let v4 = |v: V4<N>| v.map(f);
        GlFrame {
            lights: self.lights.map(|l| GlLight {
                position: v4(l.position),
                spot_direction: l.spot_direction.map(f),
                spot_exponent: f(l.spot_exponent),
                spot_cos_cutoff: f(l.spot_cos_cutoff),
                spot: l.spot,
                attenuation: l.attenuation.map(f),
                ambient: v4(l.ambient),
                diffuse: v4(l.diffuse),
                specular: v4(l.specular),
            }),
            scene_color: v4(self.scene_color),
        }
    }
}

impl<N: Num> GlFrame<N> {
    /// The state, with the products GL forms from it (the GLSL 1.20
    /// specification, section 7.5): `acm * acli` and its kin per light,
    /// and `ecm + acm * acs`, each operation rounded as an f32 one.
    pub fn new(u: &GlUniforms) -> Self {
        let v4 = |a: [f32; 4]| a.map(N::input);
        let m = u.material.map(v4);
        let times = |a: V4<N>, b: V4<N>| -> V4<N> { std::array::from_fn(|c| a[c] * b[c]) };
        let lma = v4(u.light_model_ambient);
        Self {
            lights: u.lights.map(|l| GlLight {
                position: v4(l.position),
                spot_direction: l.spot_direction.map(N::input),
                spot_exponent: N::input(l.spot_exponent),
                spot_cos_cutoff: N::input(l.spot_cos_cutoff),
                spot: l.spot_cutoff != 180.0,
                attenuation: l.attenuation.map(N::input),
                ambient: times(m[AMBIENT], v4(l.ambient)),
                diffuse: times(m[DIFFUSE], v4(l.diffuse)),
                specular: times(m[SPECULAR], v4(l.specular)),
            }),
            scene_color: std::array::from_fn(|c| m[EMISSION][c] + m[AMBIENT][c] * lma[c]),
        }
    }
}

/// The colour of one point from the unit normal `n` and the vector to the
/// eye `e = -p` (not normalised: camera space, as the shader interpolates
/// or computes it).
pub fn gl_point<N: Num>(
    fx: &Effects,
    f: &Frame<N>,
    [n, e, _]: [V3<N>; 3],
    p: &Profile,
    ctx: &mut Ctx,
    t: &mut Terms,
) -> V4<N> {
    // (Chosen for GL models only; a model without `gl` sums no light.)
    let gl = fx.gl.unwrap_or(crate::scene::effects::GlEffects {
        lights: 0,
        local_viewer: false,
        specular: false,
    });
    let zero = N::constant(0.0);
    let one = N::constant(1.0);
    let pos = e.map(|c| -c);
    let viewer = if gl.local_viewer {
        normalize(e)
    } else {
        [zero, zero, one]
    };
    let mut colour = f.gl.scene_color;
    for (i, l) in f.gl.lights.iter().take(gl.lights).enumerate() {
        let id = 2 * i as u8;
        let xyz = [l.position[0], l.position[1], l.position[2]];
        let (vp, att) = if l.position[3].value() == 0.0 {
            (normalize(xyz), one)
        } else {
            let d = [xyz[0] - pos[0], xyz[1] - pos[1], xyz[2] - pos[2]];
            let dist = dot(d, d).sqrt();
            let k = l.attenuation;
            (
                normalize(d),
                one / (k[0] + k[1] * dist + k[2] * dist * dist),
            )
        };
        let spot = if l.spot {
            let s = normalize(l.spot_direction);
            let sd = -dot(vp, s);
            // `sd >= cos` is `!(cos > sd)`.
            let inside = !ctx.branch(id, l.spot_cos_cutoff.gt(sd));
            if i == 0 {
                t.spot_dot = sd.value();
                t.inside_cone = inside;
            }
            if inside {
                sd.max(zero).pow(l.spot_exponent, p)
            } else {
                zero
            }
        } else {
            one
        };
        let nl = dot(n, vp);
        let diffuse = nl.max(zero);
        if i == 0 {
            t.n_dot_l = nl.value();
        }
        // Only where the scene has a specular colour (else its product
        // with the light is 0, and so is the term).
        let spec = if gl.specular {
            let lit = ctx.branch(id + 1, nl.gt(zero));
            let h = normalize(add(vp, viewer));
            if i == 0 {
                t.n_dot_h = dot(n, h).value();
            }
            Some(if lit {
                dot(n, h).max(zero).pow(f.shininess, p)
            } else {
                zero
            })
        } else {
            None
        };
        let w = att * spot;
        for (c, out) in colour.iter_mut().enumerate() {
            let lit = l.ambient[c] + diffuse * l.diffuse[c];
            let term = match spec {
                Some(s) => lit + s * l.specular[c],
                None => lit,
            };
            *out = *out + w * term;
        }
    }
    t.ambient_used = true;
    colour[3] = f.kd[3];
    colour
}
