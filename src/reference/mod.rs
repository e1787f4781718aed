//! The CPU reference: an f64 renderer that never reads the shader source.
//! It evaluates the lighting model the manifest declares for a program,
//! over the same mesh and the same f32 uniform values the GPU receives,
//! rasterized as lavapipe rasterizes ([`raster`]), and carries beside every
//! value a bound of the error an f32 device may make ([`num::Bounded`]).
//!
//! Work is done in bands of [`raster::BAND`] rows, so that a caller (the
//! comparison) can stream a frame of any size through a fixed amount of
//! memory, in parallel.

#[cfg(target_arch = "x86_64")]
mod avx512;
mod bands;
pub mod gl;
pub mod inputs;
mod interpolation;
#[cfg(test)]
mod interpolation_tests;
pub mod lanes;
pub mod num;
mod point;
mod program;
pub mod raster;
pub mod shade;
pub mod texture;

use glam::DVec3;

use crate::model::{LightingModel, Shading};
use crate::scene::effects::Effects;
use crate::scene::values::{SceneValues, Value};
use crate::scene::Mesh;
use interpolation::{Barycentrics, Planes};
pub use num::{Arith, Bounded, Num, Profile};
pub use point::{evaluate_point, PointInputs, PointOutput, PointRef};
pub use program::{FragmentIn, FragmentShader, ProgramVertex, Shaded};
use raster::{BandCoverage, Tri, Visible, WindowVertex, BAND};
pub use shade::Ctx;
pub use shade::{hard, Terms, Uniforms};
use shade::{Frame, ShadeFn, V3, V4};

/// Half-ULPs of a plane's magnitude at the pixel that the device's
/// rounding of `a0` (two products, a sum, a difference) and of the
/// evaluation (two multiply-adds, unfused) may cost: `|dadx x0|` and
/// `|dady y0|` twice, `|a0|` twice, `|dadx x|` twice, `|dady y|` and the
/// value once, with the vertex `(x0, y0)` moved to the pixel in the
/// triangle-relative part.
const ORIGIN_K: f64 = 5.0;

/// The relative error of the interpolated `1/w` above which a pixel is
/// flagged [`shade::hard::SLIVER`].
const SLIVER: f64 = 1e-3;

/// The longest of a triangle's vertex normals (what a short interpolated
/// normal is measured against): a constant of the triangle, computed once
/// for the lane groups.
fn longest_normal<A: Arith>(vs: &[[V3<A>; 3]; 3]) -> A::F {
    use num::Real;
    (A::F::splat(0.0).max(length(&vs[0][0])))
        .max(length(&vs[1][0]))
        .max(length(&vs[2][0]))
}

/// A vector's length by its values.
#[cfg_attr(not(debug_assertions), inline(always))]
fn length<A: Arith>(v: &V3<A>) -> A::F {
    use num::Real;
    shade::length2(shade::values(*v)).sqrt()
}

/// The unit vectors a per-pixel (Phong) point is lit from: the vertices'
/// `[n, e, l]` interpolated at `bary` and normalised (GL 2.1 keeps `e` and
/// `l` as they are), with their hard cases in `ctx`; `longest` is
/// [`longest_normal`] of `vs`.
#[cfg_attr(not(debug_assertions), inline(always))]
fn phong_vectors<A: Arith>(
    fx: &Effects,
    vs: &[[V3<A>; 3]; 3],
    longest: A::F,
    bary: &Barycentrics<A::F>,
    ctx: &mut A::Ctx,
) -> [V3<A>; 3] {
    use num::{Real, Track};
    let (n, e, l) = (bary.vector(vs, 0), bary.vector(vs, 1), bary.vector(vs, 2));
    ctx.hard(
        length(&n).below(A::F::splat(1e-3) * longest),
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
struct LaneInputs<'a, L: lanes::Wide> {
    fx: &'a Effects,
    frame: &'a Frame<L>,
    profile: &'a Profile,
    vs: &'a [[V3<L>; 3]; 3],
    longest: L::F,
    bary: Barycentrics<L::F>,
}

/// A lane group's colours, what it met, and its terms.
struct LaneOutput<L: lanes::Wide> {
    colour: V4<L>,
    ctx: L::Ctx,
    terms: [Terms; lanes::LANES],
}

/// A lane group's per-pixel vectors and lighting: the equations every
/// scalar pixel runs, monomorphised for a lane type and one effect set so
/// that the whole group inlines into one function of moderate size (each
/// `flush_with!` build; debug builds keep the calls, and small stack
/// frames).
#[cfg_attr(not(debug_assertions), inline(always))]
fn light_lanes<L: lanes::Wide, const SPEC: bool, const SPOT: bool>(
    g: &LaneInputs<L>,
) -> LaneOutput<L> {
    let mut ctx = L::Ctx::default();
    let mut terms = [Terms::default(); lanes::LANES];
    let unit = phong_vectors::<L>(g.fx, g.vs, g.longest, &g.bary, &mut ctx);
    let colour =
        shade::light_point::<L, SPEC, SPOT>(g.fx, g.frame, unit, g.profile, &mut ctx, &mut terms);
    LaneOutput { colour, ctx, terms }
}

/// A lane group's set-up, kernel and write-back ([`Reference::flush_in`])
/// built for CPUs with the given vector extensions, in lane type `$lanes`.
macro_rules! flush_with {
    ($name:ident, $lanes:ty, $features:literal) => {
        /// [`Reference::flush_in`] built for CPUs with these vector
        /// extensions.
        ///
        /// # Safety
        /// The CPU must have them (checked at run time by the caller).
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        unsafe fn $name<N: Num, const SPEC: bool, const SPOT: bool>(
            r: &Reference<N>,
            frame: &Frame<$lanes>,
            group: Group<'_, N>,
        ) {
            // (A closure: it has this function's vector extensions, where
            // the function item's `Fn` shim would not.)
            r.flush_in(frame, |g| light_lanes::<$lanes, SPEC, SPOT>(g), group)
        }
    };
}

/// [`Reference::band`] built for CPUs with AVX2 (the same IEEE operations:
/// Rust never fuses a multiply and an add).
///
/// # Safety
/// The CPU must have AVX2 (checked at run time by the caller).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn band_avx2<N: Num>(r: &Reference<N>, b: usize, out: &mut Band) {
    r.band_in(b, out)
}

flush_with!(flush_avx512, avx512::Lanes, "avx512f");
flush_with!(flush_avx2, lanes::Lanes, "avx2");

/// A pending lane group and where it goes.
struct Group<'a, N> {
    vectors: &'a [[V3<N>; 3]],
    pending: &'a mut Vec<Pending>,
    out: &'a mut Band,
}

/// Why a scene cannot be evaluated.
#[derive(Debug, Clone, PartialEq)]
pub enum RefError {
    /// A triangle crosses the near or far plane (the device would clip it
    /// into new triangles; the reference refuses rather than guess).
    Clipped { triangle: usize },
    /// A triangle reaches beyond [`raster::MAX_WINDOW`] pixels from the
    /// image (its fixed-point edge functions would overflow; the device
    /// clips it at the sides, which the reference does not).
    Far { triangle: usize },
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
            RefError::Far { triangle } => write!(
                f,
                "triangle {triangle} reaches more than {} pixels beyond the image (or is \
                    not finite there); the reference does not clip at the sides: scale the \
                    model or move the camera so the mesh lies nearer the view",
                raster::MAX_WINDOW
            ),
            RefError::Quantity(e) => write!(f, "{e}"),
        }
    }
}

/// `x` clamped to [0, 1], as exactly as a device clamps (negation and
/// `max` round nothing). An input beyond any bound (an f32 overflow) still
/// gives a value somewhere in the range.
fn unit_range<N: Num>(x: N) -> N {
    (-(-x.max(N::constant(0.0))).max(N::constant(-1.0))).inside(0.0, 1.0)
}

/// Up to four values of a Gouraud vertex (the sides of unsure branches).
#[derive(Debug, Clone, Copy)]
struct VertexColours<N> {
    n: u8,
    c: [V4<N>; 4],
    terms: Terms,
    hard: u16,
}

enum Varyings<N: Num> {
    /// Per-vertex colours, interpolated (Gouraud) or the provoking
    /// vertex's (flat).
    Colour {
        vertices: Vec<VertexColours<N>>,
        flat: bool,
    },
    /// Normal, eye, light per vertex, lit per pixel in `frame` by
    /// `shade`.
    Vectors {
        vectors: Vec<[V3<N>; 3]>,
        frame: Frame<N>,
        shade: ShadeFn<N>,
    },
    /// A program's own vertex outputs, its fragment stage evaluated per
    /// pixel (no lighting model).
    Program(Box<program::ProgramVaryings>),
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
    coverage: BandCoverage,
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
    /// The lane type groups are lit in: the widest this CPU has, unless
    /// forced narrower ([`Reference::with_lane_kind`]).
    kind: LaneKind,
    frame: Frame<lanes::Lanes>,
    /// The same frame in AVX-512 lanes, where the CPU has them.
    #[cfg(target_arch = "x86_64")]
    frame512: Option<Frame<avx512::Lanes>>,
}

impl LanePath {
    fn new(frame: Frame<Bounded>) -> Self {
        LanePath {
            kind: *LaneKind::available()
                .last()
                .expect("portable lanes run anywhere"),
            frame: frame.map(lanes::Lanes::splat),
            #[cfg(target_arch = "x86_64")]
            frame512: std::arch::is_x86_feature_detected!("avx512f")
                .then(|| frame.map(<avx512::Lanes as lanes::Wide>::splat)),
        }
    }
}

/// The lane types a group of pixels can be lit in. Each computes the same
/// IEEE operations in the same order, so the choice changes the time, not
/// a bit of the result (what the frame tests assert, for every type the
/// CPU can run).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LaneKind {
    /// Lane by lane in plain Rust, built for the baseline CPU.
    Portable,
    /// The same code built for AVX2.
    Avx2,
    /// One AVX-512F instruction per step over the eight lanes.
    Avx512,
}

impl LaneKind {
    /// The lane types this CPU can run, narrowest first.
    pub fn available() -> Vec<LaneKind> {
        let mut kinds = vec![LaneKind::Portable];
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                kinds.push(LaneKind::Avx2);
            }
            if std::arch::is_x86_feature_detected!("avx512f") {
                kinds.push(LaneKind::Avx512);
            }
        }
        kinds
    }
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
    window: Vec<WindowVertex>,
    varyings: Varyings<N>,
    tris: Vec<Tri>,
    bins: Vec<Vec<u32>>,
    /// Per triangle, [`longest_normal`] of its vertices (per-pixel models).
    longest: Vec<f64>,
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
        // (Per vertex and per triangle in parallel: set-up is part of every
        // frame's cost.)
        use rayon::prelude::*;
        let window: Vec<WindowVertex> = mesh
            .positions
            .par_iter()
            .map(|p| {
                let p = f32v(*p);
                let v = [p[0], p[1], p[2], 1.0];
                let clip = shade::mat4_mul::<f32>(&u.pvm, v);
                let magnitude = std::array::from_fn(|r| {
                    (0..4)
                        .map(|i| (f64::from(u.pvm[i][r]) * f64::from(v[i])).abs())
                        .sum()
                });
                raster::WindowVertex {
                    err: raster::window_error(clip, magnitude, width, height),
                    snap: profile.window_snap,
                    ..raster::window(clip, width, height)
                }
            })
            .collect();
        let shade = shade::shader::<N>(&effects);
        let frame = Frame::<N>::new(&u, &effects);
        let vectors: Vec<[V3<N>; 3]> = mesh
            .positions
            .par_iter()
            .zip(&mesh.normals)
            .map(|(p, n)| {
                let mut ctx = Ctx::default();
                shade::vertex_vectors::<N>(&u, &effects, f32v(*p), f32v(*n), &mut ctx)
            })
            .collect();
        let lanes = (N::BOUNDED && model.shading == Shading::Phong && effects.gl.is_none())
            .then(|| LanePath::new(Frame::<Bounded>::new(&u, &effects)));
        let varyings = match model.shading {
            Shading::Phong => Varyings::Vectors {
                vectors,
                frame,
                shade,
            },
            Shading::Gouraud | Shading::Flat => Varyings::Colour {
                flat: model.shading == Shading::Flat,
                vertices: vectors
                    .par_iter()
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
                        // GL clamps the colours its lighting (or a
                        // shader's `gl_FrontColor`) gives a vertex to
                        // [0, 1] before they are interpolated (GL 2.1
                        // section 2.14.6).
                        let clamped = effects.gl.is_some();
                        let ctx = lit_all(shade, &effects, &frame, unit, &profile, |c, t| {
                            if out.n == 0 {
                                out.terms = t;
                            }
                            if (out.n as usize) < 4 {
                                out.c[out.n as usize] = if clamped { c.map(unit_range) } else { c };
                                out.n += 1;
                            }
                        });
                        out.hard = ctx.hard | vctx.hard;
                        out
                    })
                    .collect(),
            },
        };
        let mut r = Self::assemble(
            effects,
            profile,
            window,
            varyings,
            &mesh.indices,
            (width, height),
            clear,
        )?;
        r.lanes = lanes;
        if r.lanes.is_some() {
            if let Varyings::Vectors { vectors, .. } = &r.varyings {
                // (By the vertices' values alone: `N` is `Bounded` wherever
                // there are lanes, and no copy of them is needed.)
                r.longest = r
                    .tris
                    .par_iter()
                    .map(|t| longest_normal::<N>(&t.v.map(|v| vectors[v as usize])))
                    .collect();
            }
        }
        Ok(r)
    }

    /// The frame of `window`'s vertices, their triangles `indices` set up
    /// and binned, with no lane path: what any frame's evaluation shares.
    #[allow(clippy::too_many_arguments)]
    fn assemble(
        effects: Effects,
        profile: Profile,
        window: Vec<WindowVertex>,
        varyings: Varyings<N>,
        indices: &[u32],
        (width, height): (u32, u32),
        clear: [f64; 4],
    ) -> Result<Reference<N>, RefError> {
        use rayon::prelude::*;
        let outside = |v: &u32| {
            let w = &window[*v as usize];
            !(0.0..=1.0).contains(&w.z) || w.inv_w <= 0.0
        };
        // A triangle partly outside, or wholly outside but not wholly in
        // front of the eye, would be clipped: the first one is reported.
        let clipped = |t: &[u32]| match t.iter().filter(|v| outside(v)).count() {
            0 => false,
            3 => t.iter().any(|&v| window[v as usize].inv_w <= 0.0),
            _ => true,
        };
        if let Some(triangle) = indices.par_chunks_exact(3).position_first(clipped) {
            return Err(RefError::Clipped { triangle });
        }
        let far = |t: &[u32]| t.iter().any(|&v| !raster::near_enough(&window[v as usize]));
        if let Some(triangle) = indices.par_chunks_exact(3).position_first(far) {
            return Err(RefError::Far { triangle });
        }
        let mut tris: Vec<Tri> = indices
            .par_chunks_exact(3)
            .filter(|t| !t.iter().any(outside))
            .filter_map(|t| raster::setup([t[0], t[1], t[2]], &window, width, height))
            .collect();
        raster::link_edges(&mut tris, &window);
        raster::defer_far_side(&mut tris, &window);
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
            window,
            varyings,
            tris,
            bins,
            longest: Vec::new(),
            texture: None,
            lanes: None,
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

    /// The lane type groups are lit in, where they are.
    pub fn lane_kind(&self) -> Option<LaneKind> {
        self.lanes.as_ref().map(|l| l.kind)
    }

    /// The same reference lighting its lane groups in `kind`, and
    /// rasterizing for the baseline CPU where `kind` is
    /// [`LaneKind::Portable`]; `None` where this CPU cannot run `kind`.
    /// A reference without a lane path is returned as it is.
    pub fn with_lane_kind(mut self, kind: LaneKind) -> Option<Self> {
        if !LaneKind::available().contains(&kind) {
            return None;
        }
        if let Some(l) = &mut self.lanes {
            l.kind = kind;
        }
        Some(self)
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
        #[cfg(target_arch = "x86_64")]
        if self.lane_kind() != Some(LaneKind::Portable)
            && std::arch::is_x86_feature_detected!("avx2")
        {
            // SAFETY: the CPU has AVX2.
            return unsafe { band_avx2(self, b, out) };
        }
        self.band_in(b, out)
    }
}
