//! The CPU reference: an f64 renderer that never reads the shader source.
//! It evaluates the lighting model the manifest declares for a program,
//! over the same mesh and the same f32 uniform values the GPU receives,
//! rasterized as lavapipe rasterizes ([`raster`]), and carries beside every
//! value a bound of the error an f32 device may make ([`num::Bounded`]).
//!
//! Work is done in bands of [`raster::BAND`] rows, so that a caller (the
//! comparison) can stream a frame of any size through a fixed amount of
//! memory, in parallel.

pub mod gl;
pub mod lanes;
pub mod num;
pub mod raster;
pub mod shade;
pub mod texture;

use glam::DVec3;

use crate::corpus::{LightingModel, Shading};
use crate::scene::effects::Effects;
use crate::scene::values::{SceneValues, Value};
use crate::scene::Mesh;
pub use num::{Arith, Bounded, Num, Profile};
use raster::{BandCandidates, Tri, Visible, WindowVertex, BAND};
pub use shade::Ctx;
pub use shade::{hard, Terms, Uniforms};
use shade::{Frame, ShadeFn, V3, V4};

/// The barycentrics of a pixel centre in one triangle, and the terms of
/// the device's plane-evaluation rounding (per vertex, and their sum); per
/// lane in [`lanes::F64s`].
#[derive(Debug, Clone, Copy)]
struct Barycentrics<F = f64> {
    b: [F; 3],
    g: [F; 3],
    gw: F,
}

impl<F: num::Real> Barycentrics<F> {
    /// A vertex value (with its bound) interpolated, and the bound of the
    /// device's interpolation of it.
    #[inline(always)]
    fn interpolate(&self, a: [(F, F); 3]) -> (F, F) {
        let (b, g) = (self.b, self.g);
        let k = F::splat(raster::PLANE_K * num::U);
        let v = b[0] * a[0].0 + b[1] * a[1].0 + b[2] * a[2].0;
        let e = b[0].abs() * a[0].1
            + b[1].abs() * a[1].1
            + b[2].abs() * a[2].1
            + k * (g[0] * a[0].0.abs()
                + g[1] * a[1].0.abs()
                + g[2] * a[2].0.abs()
                + v.abs() * self.gw);
        (v, e)
    }
}

impl<F: num::Real> Barycentrics<F> {
    /// A vertex value of the equations interpolated, its bound the
    /// vertices' carried through and the interpolation's own.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn at<A: Arith<F = F>>(&self, a: [A; 3]) -> A {
        let (v, e) = self.interpolate(shade::v3(|i| (a[i].value(), a[i].bound())));
        A::approx(v, e)
    }

    /// Vector `k` of the vertices' `vs`, interpolated component by component.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn vector<A: Arith<F = F>>(&self, vs: &[[V3<A>; 3]; 3], k: usize) -> V3<A> {
        shade::v3(|c| self.at([vs[0][k][c], vs[1][k][c], vs[2][k][c]]))
    }
}

impl Barycentrics<lanes::F64s> {
    fn gather(each: &[Barycentrics; lanes::LANES]) -> Self {
        let zero = lanes::F64s([0.0; lanes::LANES]);
        let mut g = Barycentrics {
            b: [zero; 3],
            g: [zero; 3],
            gw: zero,
        };
        for (i, x) in each.iter().enumerate() {
            for k in 0..3 {
                g.b[k].0[i] = x.b[k];
                g.g[k].0[i] = x.g[k];
            }
            g.gw.0[i] = x.gw;
        }
        g
    }
}

/// The unit vectors a per-pixel (Phong) point is lit from: the vertices'
/// `[n, e, l]` interpolated at `bary` and normalised (GL 2.1 keeps `e` and
/// `l` as they are), with their hard cases in `ctx`.
#[cfg_attr(not(debug_assertions), inline(always))]
fn phong_vectors<A: Arith>(
    fx: &Effects,
    vs: [[V3<A>; 3]; 3],
    bary: &Barycentrics<A::F>,
    ctx: &mut A::Ctx,
) -> [V3<A>; 3] {
    use num::{Real, Track};
    let (n, e, l) = (
        bary.vector(&vs, 0),
        bary.vector(&vs, 1),
        bary.vector(&vs, 2),
    );
    let len = |v: &V3<A>| shade::length2(shade::values(*v)).sqrt();
    let longest = (A::F::splat(0.0).max(len(&vs[0][0])))
        .max(len(&vs[1][0]))
        .max(len(&vs[2][0]));
    ctx.hard(
        len(&n).below(A::F::splat(1e-3) * longest),
        shade::hard::SHORT_NORMAL,
    );
    shade::flag_vectors(e, l, fx, ctx);
    let g = &fx.guards;
    if fx.gl.is_some() {
        [shade::unit(n, g, ctx), e, l]
    } else {
        [
            shade::unit(n, g, ctx),
            shade::unit(e, g, ctx),
            shade::unit(l, g, ctx),
        ]
    }
}

/// What a lane group is lit from: its vertices' `[n, e, l]` (per vertex)
/// and its barycentrics, with the frame's values.
struct LaneInputs<'a> {
    fx: &'a Effects,
    frame: &'a Frame<lanes::Lanes>,
    profile: &'a Profile,
    vs: [[V3<lanes::Lanes>; 3]; 3],
    bary: Barycentrics<lanes::F64s>,
}

/// A lane group's colours, what it met, and its terms.
struct LaneOutput {
    colour: V4<lanes::Lanes>,
    ctx: lanes::LaneCtx,
    terms: [Terms; lanes::LANES],
}

/// A lane group's per-pixel vectors and lighting: the equations every
/// scalar pixel runs, monomorphised for [`lanes::Lanes`] and one effect set
/// so that the whole group inlines into one function of moderate size (for
/// [`light_lanes_widest`]; debug builds keep the calls, and small stack
/// frames).
#[cfg_attr(not(debug_assertions), inline(always))]
fn light_lanes<const SPEC: bool, const SPOT: bool>(g: &LaneInputs) -> LaneOutput {
    let mut ctx = lanes::LaneCtx::default();
    let mut terms = [Terms::default(); lanes::LANES];
    let unit = phong_vectors::<lanes::Lanes>(g.fx, g.vs, &g.bary, &mut ctx);
    let colour = shade::light_point::<lanes::Lanes, SPEC, SPOT>(
        g.fx, g.frame, unit, g.profile, &mut ctx, &mut terms,
    );
    LaneOutput { colour, ctx, terms }
}

/// [`light_lanes`] built for CPUs with the given vector extensions.
macro_rules! light_lanes_with {
    ($name:ident, $features:literal) => {
        /// [`light_lanes`] built for CPUs with these vector extensions.
        ///
        /// # Safety
        /// The CPU must have them (checked at run time by the caller).
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        unsafe fn $name<const SPEC: bool, const SPOT: bool>(g: &LaneInputs) -> LaneOutput {
            light_lanes::<SPEC, SPOT>(g)
        }
    };
}

light_lanes_with!(light_lanes_avx512, "avx512f");
light_lanes_with!(light_lanes_avx2, "avx2");

/// [`light_lanes`] with the widest vectors this CPU has, chosen at run
/// time so that one binary runs everywhere. The same IEEE operations in
/// the same order whatever the width: the results do not depend on it.
fn light_lanes_widest(g: &LaneInputs) -> LaneOutput {
    macro_rules! variant {
        ($k:ident) => {
            match (g.fx.specular, g.fx.spot) {
                (true, true) => $k::<true, true>(g),
                (true, false) => $k::<true, false>(g),
                (false, true) => $k::<false, true>(g),
                (false, false) => $k::<false, false>(g),
            }
        };
    }
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F.
            return unsafe { variant!(light_lanes_avx512) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2.
            return unsafe { variant!(light_lanes_avx2) };
        }
    }
    variant!(light_lanes)
}

/// Why a scene cannot be evaluated.
#[derive(Debug, Clone, PartialEq)]
pub enum RefError {
    /// A triangle crosses the near or far plane (the device would clip it
    /// into new triangles; the reference refuses rather than guess).
    Clipped { triangle: usize },
    /// A quantity the model needs is missing from the scene.
    Quantity(String),
}

impl std::fmt::Display for RefError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RefError::Clipped { triangle } => write!(
                f,
                "triangle {triangle} crosses the near or far plane; the reference does not \
                    clip: move the camera or the planes so the mesh lies between them"
            ),
            RefError::Quantity(e) => write!(f, "{e}"),
        }
    }
}

/// Up to four values of a Gouraud vertex (the sides of unsure branches).
#[derive(Debug, Clone, Copy)]
struct VertexColours<N> {
    n: u8,
    c: [V4<N>; 4],
    terms: Terms,
    hard: u16,
}

enum Varyings<N> {
    /// Per-vertex colours, interpolated (Gouraud) or the provoking
    /// vertex's (flat).
    Colour {
        vertices: Vec<VertexColours<N>>,
        flat: bool,
    },
    /// Normal, eye, light per vertex.
    Vectors(Vec<[V3<N>; 3]>),
}

/// One way the device may compute a pixel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Alt {
    pub value: [f64; 4],
    pub bound: [f64; 4],
    pub terms: Terms,
}

/// The reference of one pixel.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RefPixel {
    /// Some triangle may cover it.
    pub covered: bool,
    /// The clear colour may show instead (a silhouette).
    pub background_ok: bool,
    /// No triangle covers it by the rules; one may by a sub-pixel margin.
    pub likely_background: bool,
    pub edge: bool,
    /// A branch (spot cutoff, `n.l > 0`, the depth test) within its bound.
    pub ambiguous: bool,
    /// Hard-case flags ([`hard`]).
    pub hard: u16,
    /// `alts[first..first + count]` of the band; the first is the most
    /// likely value (the strict winner, every branch as f64 decides it).
    pub first: u32,
    pub count: u16,
}

/// The reference of one band of rows.
#[derive(Default)]
pub struct Band {
    pub y0: u32,
    pub rows: u32,
    pub pixels: Vec<RefPixel>,
    pub alts: Vec<Alt>,
    /// Pixels the lane path lit (the rest: the scalar path).
    pub lane_lit: u32,
    cands: BandCandidates,
    visible: Visible,
    pending: Vec<Pending>,
}

/// A pixel waiting for its lane group: its single triangle, its centre.
#[derive(Debug, Clone, Copy)]
struct Pending {
    pixel: u32,
    tri: u32,
    x: f64,
    y: f64,
}

/// The lane path of a per-pixel model of the notes in [`Bounded`]:
/// pixels covered by a single triangle are lit [`lanes::LANES`] at a time,
/// from the frame's own vertex vectors.
struct LanePath {
    frame: Frame<lanes::Lanes>,
}

impl Band {
    pub fn alts_of(&self, p: &RefPixel) -> &[Alt] {
        &self.alts[p.first as usize..p.first as usize + p.count as usize]
    }
}

/// A frame set up for evaluation: vertices transformed, triangles set up
/// and binned into bands. `N` is the number type of the equations:
/// [`Bounded`] (values with their error bound: what `check` gates on), or
/// plain `f64` / `f32` (the accuracy-versus-time study).
pub struct Reference<N: Num = Bounded> {
    pub effects: Effects,
    pub profile: Profile,
    pub width: u32,
    pub height: u32,
    pub clear: [f32; 4],
    frame: Frame<N>,
    shade: ShadeFn<N>,
    window: Vec<WindowVertex>,
    varyings: Varyings<N>,
    tris: Vec<Tri>,
    bins: Vec<Vec<u32>>,
    /// The texture the model applies to the lit colour, if any.
    texture: Option<texture::RefTexture>,
    lanes: Option<LanePath>,
}

fn f32s(v: &Value) -> Vec<f32> {
    match v {
        Value::Scalar(x) => vec![*x as f32],
        Value::Vector(v) => v.iter().map(|x| *x as f32).collect(),
        Value::Matrix(c) => c.iter().flatten().map(|x| *x as f32).collect(),
    }
}

impl Uniforms {
    /// The uniform values by the same quantity names the packer feeds
    /// (`SceneValues::quantity`), cast to f32 as they are packed.
    pub fn of(values: &SceneValues) -> Result<Uniforms, RefError> {
        let q = |name: &str| {
            let q: crate::scene::quantity::Quantity = name.parse().map_err(RefError::Quantity)?;
            values
                .quantity(&q)
                .map(|v| f32s(&v))
                .map_err(RefError::Quantity)
        };
        let m4 = |v: Vec<f32>| -> [[f32; 4]; 4] {
            std::array::from_fn(|c| std::array::from_fn(|r| v[c * 4 + r]))
        };
        let m3 = |v: Vec<f32>| -> [[f32; 3]; 3] {
            std::array::from_fn(|c| std::array::from_fn(|r| v[c * 3 + r]))
        };
        let v4 = |v: Vec<f32>| -> [f32; 4] { std::array::from_fn(|i| v[i]) };
        let v3 = |v: Vec<f32>| -> [f32; 3] { std::array::from_fn(|i| v[i]) };
        Ok(Uniforms {
            pvm: m4(q("pvm")?),
            view_model: m4(q("view_model")?),
            view: m4(q("view")?),
            normal: m3(q("normal_matrix")?),
            light_direction: v4(q("light.direction")?),
            light_position: v4(q("light.position")?),
            spot_direction: v3(q("light.spot_direction@camera")?),
            cutoff: q("light.cutoff")?[0],
            cos_cutoff: q("light.cos_cutoff")?[0],
            diffuse: v4(q("material.diffuse")?),
            ambient: v4(q("material.ambient")?),
            specular: v4(q("material.specular")?),
            emissive: v4(q("material.emissive")?),
            shininess: q("material.shininess")?[0],
            gl: gl::GlUniforms::of(values)?,
        })
    }
}

/// Every subset of the set bits of `mask`, the empty one excluded.
fn submasks(mask: u8) -> impl Iterator<Item = u8> {
    (1..=mask).filter(move |s| s & !mask == 0)
}

/// Evaluates a lighting function and every side of its unsure branches.
fn lit_all<N: Num>(
    shade: ShadeFn<N>,
    fx: &Effects,
    f: &Frame<N>,
    v: [V3<N>; 3],
    p: &Profile,
    mut sink: impl FnMut(V4<N>, Terms),
) -> Ctx {
    let mut ctx = Ctx::default();
    let mut terms = Terms::default();
    sink(shade(fx, f, v, p, &mut ctx, &mut terms), terms);
    for s in submasks(ctx.unsure) {
        let mut alt = Ctx::with_flips(s);
        let mut t = Terms::default();
        sink(shade(fx, f, v, p, &mut alt, &mut t), t);
        // Either side may be what the device runs: its open rules count.
        ctx.open |= alt.open;
    }
    ctx
}

/// The reference of one probed point: every way the device may compute
/// it (the sides of its unsure branches, the first the most likely) and
/// what the evaluation met (hard cases, open rules).
#[derive(Debug, Clone)]
pub struct PointRef {
    /// Per alternative, the stage's output components with their bounds.
    pub alts: Vec<Vec<Bounded>>,
    pub ctx: Ctx,
}

/// What a point's stage takes: a fragment stage's raw (interpolated)
/// camera-space vectors, or a vertex stage's attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointInputs {
    Vectors {
        normal: [f32; 3],
        eye: [f32; 3],
        light: [f32; 3],
    },
    Attributes {
        position: [f32; 3],
        normal: [f32; 3],
    },
}

/// What a point's stage outputs: the lit colour, or (a Phong vertex
/// stage) the camera-space normal, eye and light vectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointOutput {
    Colour,
    Vectors,
}

/// Evaluates one point as a probe runs it: the same equations the frame
/// reference evaluates, on exact stage inputs.
pub fn evaluate_point(
    u: &Uniforms,
    fx: &Effects,
    profile: &Profile,
    inputs: PointInputs,
    output: PointOutput,
) -> PointRef {
    let input = |v: [f32; 3]| v.map(Bounded::input);
    let mut ctx = Ctx::default();
    let raw = match inputs {
        PointInputs::Vectors { normal, eye, light } => [input(normal), input(eye), input(light)],
        PointInputs::Attributes { position, normal } => {
            shade::vertex_vectors::<Bounded>(u, fx, position, normal, &mut ctx)
        }
    };
    if output == PointOutput::Vectors {
        return PointRef {
            alts: vec![raw.iter().flatten().copied().collect()],
            ctx,
        };
    }
    let g = &fx.guards;
    let n = match inputs {
        // The vertex stage has normalised its normal already.
        PointInputs::Attributes { .. } => raw[0],
        PointInputs::Vectors { .. } => shade::unit(raw[0], g, &mut ctx),
    };
    shade::flag_vectors(raw[1], raw[2], fx, &mut ctx);
    let unit = [
        n,
        shade::unit(raw[1], g, &mut ctx),
        shade::unit(raw[2], g, &mut ctx),
    ];
    let frame = Frame::<Bounded>::new(u, fx);
    let mut alts = Vec::new();
    let lit = lit_all(shade::shader(fx), fx, &frame, unit, profile, |c, _| {
        alts.push(c.to_vec())
    });
    ctx.hard |= lit.hard;
    ctx.open |= lit.open;
    ctx.unsure |= lit.unsure;
    PointRef { alts, ctx }
}

impl Reference<Bounded> {
    /// The reference `check` gates on: every value with its error bound.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: &LightingModel,
        effects: Effects,
        values: &SceneValues,
        mesh: &Mesh,
        size: (u32, u32),
        clear: [f64; 4],
        profile: Profile,
    ) -> Result<Reference, RefError> {
        Self::build(model, effects, values, mesh, size, clear, profile)
    }
}

impl<N: Num> Reference<N> {
    /// The reference in number type `N` (`Reference::<f64>::build`).
    pub fn build(
        model: &LightingModel,
        effects: Effects,
        values: &SceneValues,
        mesh: &Mesh,
        (width, height): (u32, u32),
        clear: [f64; 4],
        profile: Profile,
    ) -> Result<Reference<N>, RefError> {
        if let Some(g) = effects
            .gl
            .filter(|g| g.lights == 0 || g.lights > gl::GL_LIGHTS)
        {
            return Err(RefError::Quantity(format!(
                "the model sums {} GL lights; the reference evaluates 1 to {}",
                g.lights,
                gl::GL_LIGHTS
            )));
        }
        let u = Uniforms::of(values)?;
        let f32v = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32];
        let window: Vec<WindowVertex> = mesh
            .positions
            .iter()
            .map(|p| {
                let p = f32v(*p);
                let clip = shade::mat4_mul::<f32>(&u.pvm, [p[0], p[1], p[2], 1.0]);
                raster::window(clip, width, height)
            })
            .collect();
        let shade = shade::shader::<N>(&effects);
        let frame = Frame::<N>::new(&u, &effects);
        let vectors: Vec<[V3<N>; 3]> = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(p, n)| {
                let mut ctx = Ctx::default();
                shade::vertex_vectors::<N>(&u, &effects, f32v(*p), f32v(*n), &mut ctx)
            })
            .collect();
        let lanes =
            (N::BOUNDED && model.shading == Shading::Phong && effects.gl.is_none()).then(|| {
                LanePath {
                    frame: Frame::<Bounded>::new(&u, &effects).map(lanes::Lanes::splat),
                }
            });
        let varyings = match model.shading {
            Shading::Phong => Varyings::Vectors(vectors),
            Shading::Gouraud | Shading::Flat => Varyings::Colour {
                flat: model.shading == Shading::Flat,
                vertices: vectors
                    .iter()
                    .map(|&[n, e, l]| {
                        let mut vctx = Ctx::default();
                        let g = &effects.guards;
                        // GL 2.1's equation takes the vector to the eye as
                        // it is (it needs the position).
                        let unit = if effects.gl.is_some() {
                            [n, e, l]
                        } else {
                            [
                                n,
                                shade::unit(e, g, &mut vctx),
                                shade::unit(l, g, &mut vctx),
                            ]
                        };
                        let mut out = VertexColours {
                            n: 0,
                            c: [[N::constant(0.0); 4]; 4],
                            terms: Terms::default(),
                            hard: 0,
                        };
                        shade::flag_vectors(e, l, &effects, &mut vctx);
                        let ctx = lit_all(shade, &effects, &frame, unit, &profile, |c, t| {
                            if out.n == 0 {
                                out.terms = t;
                            }
                            if (out.n as usize) < 4 {
                                out.c[out.n as usize] = c;
                                out.n += 1;
                            }
                        });
                        out.hard = ctx.hard | vctx.hard;
                        out
                    })
                    .collect(),
            },
        };
        let mut tris = Vec::with_capacity(mesh.indices.len() / 3);
        for (i, t) in mesh.indices.chunks_exact(3).enumerate() {
            let idx = [t[0], t[1], t[2]];
            let outside = |w: &WindowVertex| !(0.0..=1.0).contains(&w.z) || w.inv_w <= 0.0;
            let n_out = idx
                .iter()
                .filter(|&&v| outside(&window[v as usize]))
                .count();
            match n_out {
                0 => {}
                3 if idx.iter().all(|&v| window[v as usize].inv_w > 0.0) => continue,
                _ => return Err(RefError::Clipped { triangle: i }),
            }
            if let Some(tri) = raster::setup(idx, &window, width, height) {
                tris.push(tri);
            }
        }
        raster::link_edges(&mut tris, &window);
        let bands = height.div_ceil(BAND) as usize;
        let mut bins = vec![Vec::new(); bands];
        for (i, t) in tris.iter().enumerate() {
            for bin in &mut bins[(t.y0 / BAND) as usize..=(t.y1 / BAND) as usize] {
                bin.push(i as u32);
            }
        }
        Ok(Reference {
            effects,
            profile,
            width,
            height,
            clear: clear.map(|c| c as f32),
            frame,
            shade,
            window,
            varyings,
            tris,
            bins,
            texture: None,
            lanes,
        })
    }

    /// Applies a texture to every lit value (the model's `texture`),
    /// sampled at the mesh's texture coordinates cast to f32.
    pub fn with_texture(
        mut self,
        image: crate::scene::texture::TexImage,
        texcoords: &[DVec3],
    ) -> Self {
        let uv = texcoords.iter().map(|t| [t.x as f32, t.y as f32]).collect();
        self.texture = Some(texture::RefTexture { image, uv });
        // (Textured values are the scalar path's.)
        self.lanes = None;
        self
    }

    /// The same reference with every pixel lit by the scalar path (what the
    /// lane path must reproduce bit for bit; what it saves, in benches).
    pub fn scalar_only(mut self) -> Self {
        self.lanes = None;
        self
    }

    /// Whether pixels covered by a single triangle are lit in lane groups.
    pub fn lanes(&self) -> bool {
        self.lanes.is_some()
    }

    /// Evaluates every band (in parallel) and returns the number of covered
    /// pixels: the reference alone, for benchmarks.
    pub fn evaluate(&self) -> usize {
        use rayon::prelude::*;
        (0..self.bands())
            .into_par_iter()
            .map_init(Band::default, |band, b| {
                self.band(b, band);
                band.pixels.iter().filter(|p| p.covered).count()
            })
            .sum()
    }

    pub fn bands(&self) -> usize {
        self.bins.len()
    }

    pub fn triangles(&self) -> usize {
        self.tris.len()
    }

    /// Evaluates band `b` into `out` (reusing its buffers).
    pub fn band(&self, b: usize, out: &mut Band) {
        out.y0 = b as u32 * BAND;
        out.rows = BAND.min(self.height - out.y0);
        out.pixels.clear();
        out.alts.clear();
        out.lane_lit = 0;
        let mut cands = std::mem::take(&mut out.cands);
        raster::band_candidates(
            &self.tris,
            &self.bins[b],
            self.width,
            out.y0,
            out.rows,
            &mut cands,
        );
        let mut visible = std::mem::take(&mut out.visible);
        let mut pending = std::mem::take(&mut out.pending);
        let lanes = match (&self.lanes, &self.varyings) {
            (Some(lp), Varyings::Vectors(vv)) => Some((lp, vv.as_slice())),
            _ => None,
        };
        for row in 0..out.rows {
            for px in 0..self.width {
                let pixel = (row * self.width + px) as usize;
                raster::resolve(cands.iter(pixel), &mut visible);
                let (x, y) = (f64::from(px) + 0.5, f64::from(out.y0 + row) + 0.5);
                match (lanes, visible.accepted.as_slice()) {
                    (Some(lanes), &[tri]) => {
                        // Lit later with its lane group, into this slot.
                        let mut p = Self::coverage(&visible, out.alts.len());
                        p.count = 1;
                        out.alts.push(Alt::default());
                        pending.push(Pending {
                            pixel: out.pixels.len() as u32,
                            tri,
                            x,
                            y,
                        });
                        out.pixels.push(p);
                        if pending.len() == lanes::LANES {
                            self.flush(lanes, &mut pending, out);
                        }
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
        out.cands = cands;
        out.pending = pending;
    }

    /// A pixel's coverage flags, its alternatives to start at `first`.
    fn coverage(vis: &Visible, first: usize) -> RefPixel {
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

    fn pixel(&self, x: f64, y: f64, vis: &Visible, alts: &mut Vec<Alt>) -> RefPixel {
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
    /// fill it) into their slots; a lane the group cannot decide (a hard
    /// case, an open rule, an unsure branch) is lit by the scalar path, its alternatives appended to the band's list.
    fn flush(
        &self,
        (lp, vectors): (&LanePath, &[[V3<N>; 3]]),
        pending: &mut Vec<Pending>,
        out: &mut Band,
    ) {
        use lanes::{Lanes, LANES};
        let Some(last) = pending.len().checked_sub(1) else {
            return;
        };
        let at = |i: usize| pending[i.min(last)];
        let tris: [&Tri; LANES] = std::array::from_fn(|i| &self.tris[at(i).tri as usize]);
        let one = tris.iter().all(|t| t.v == tris[0].v);
        let bary = if one {
            // The usual group: pixels of one triangle's span.
            let centres = |f: fn(&Pending) -> f64| lanes::F64s(std::array::from_fn(|i| f(&at(i))));
            self.barycentrics(tris[0], centres(|q| q.x), centres(|q| q.y))
        } else {
            let each: [Barycentrics; LANES] =
                std::array::from_fn(|i| self.barycentrics(tris[i], at(i).x, at(i).y));
            Barycentrics::gather(&each)
        };
        // The vertices' vectors, the same in every lane when the group has
        // one triangle (`N` is `Bounded` here: its value and bound are its
        // own).
        let mut vs = [[[Lanes::splat(Bounded::default()); 3]; 3]; 3];
        for (i, t) in tris.iter().enumerate().take(if one { 1 } else { LANES }) {
            for (k, vs) in vs.iter_mut().enumerate() {
                for (j, vs) in vs.iter_mut().enumerate() {
                    for (c, x) in vs.iter_mut().enumerate() {
                        let b = vectors[t.v[k] as usize][j][c];
                        let b = Bounded::new(b.value(), b.bound());
                        if one {
                            *x = Lanes::splat(b);
                        } else {
                            (x.v.0[i], x.e.0[i]) = (b.v, b.e);
                        }
                    }
                }
            }
        }
        let gw = bary.gw;
        let LaneOutput {
            colour: c,
            ctx,
            terms,
        } = light_lanes_widest(&LaneInputs {
            fx: &self.effects,
            frame: &lp.frame,
            profile: &self.profile,
            vs,
            bary,
        });
        for (i, q) in pending.drain(..).enumerate() {
            let sliver = raster::PLANE_K * num::U * gw.0[i] > 1e-3;
            let p = &mut out.pixels[q.pixel as usize];
            if ctx.slow.0[i] || sliver {
                p.first = out.alts.len() as u32;
                let t = &self.tris[q.tri as usize];
                let (unsure, hard) = self.shade_at(t, q.x, q.y, &mut out.alts);
                p.ambiguous |= unsure;
                p.hard |= hard;
                p.count = (out.alts.len() - p.first as usize) as u16;
            } else {
                out.lane_lit += 1;
                out.alts[p.first as usize] = Alt {
                    value: shade::v4(|k| c[k].v.0[i]),
                    bound: shade::v4(|k| c[k].e.0[i]),
                    terms: terms[i],
                };
            }
        }
    }

    /// The values of one triangle at a pixel centre, textured where the
    /// model says so; returns whether a branch was unsure and the hard
    /// cases met.
    fn shade_at(&self, t: &Tri, x: f64, y: f64, alts: &mut Vec<Alt>) -> (bool, u16) {
        let start = alts.len();
        let bary = self.barycentrics(t, x, y);
        let (unsure, hard) = self.lit_at(t, &bary, alts);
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
    /// At one pixel centre, or at a lane group's.
    #[cfg_attr(not(debug_assertions), inline(always))]
    fn barycentrics<F: num::Real>(&self, t: &Tri, x: F, y: F) -> Barycentrics<F> {
        let c = F::splat;
        let inv_w = shade::v3(|i| c(f64::from(self.window[t.v[i] as usize].inv_w)));
        let at = |l: &raster::Plane| c(l.a0) + c(l.dx) * x + c(l.dy) * y;
        let q = shade::v3(|i| at(&t.lambda[i]) * inv_w[i]);
        let rw = c(1.0) / (q[0] + q[1] + q[2]);
        // Rounding of the device's plane evaluation, per unit of |a_i|
        // (triangle inequality over the barycentric planes), over 1/w.
        let magnitude =
            |l: &raster::Plane| c(l.a0.abs()) + (c(l.dx) * x).abs() + (c(l.dy) * y).abs();
        let g = shade::v3(|i| inv_w[i] * magnitude(&t.lambda[i]) * rw.abs());
        Barycentrics {
            b: shade::v3(|i| q[i] * rw),
            g,
            gw: g[0] + g[1] + g[2],
        }
    }

    /// The lit values of one triangle at a pixel centre.
    fn lit_at(&self, t: &Tri, bary: &Barycentrics, alts: &mut Vec<Alt>) -> (bool, u16) {
        let (b, gw) = (bary.b, bary.gw);
        let sliver = if raster::PLANE_K * num::U * gw > 1e-3 {
            shade::hard::SLIVER
        } else {
            0
        };
        match &self.varyings {
            Varyings::Vectors(vv) => {
                let vs = t.v.map(|v| vv[v as usize]);
                let mut ctx = Ctx::default();
                let unit = phong_vectors::<N>(&self.effects, vs, bary, &mut ctx);
                let c = lit_all(
                    self.shade,
                    &self.effects,
                    &self.frame,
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
