//! A frame of a program no lighting model describes: the vertex stage's
//! outputs (evaluated elsewhere, with their bounds) rasterized and
//! interpolated as the device does, each pixel's fragment stage evaluated
//! by a [`FragmentShader`] on the interpolated values. The rasterizer and
//! the interpolation bound are the lighting models' own.

use super::*;

/// One vertex as the vertex stage's evaluation left it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ProgramVertex {
    /// The clip-space position with its bound.
    pub clip: [Bounded; 4],
    /// The outputs at their locations, with their bounds.
    pub outputs: Vec<(u32, Vec<Bounded>)>,
    /// The evaluation met an open rule or an unsure branch here: what its
    /// triangles draw is not known.
    pub unstable: bool,
}

/// The inputs of one fragment: its interpolated inputs with their bounds,
/// its position (`gl_FragCoord`, depth and `1/w` with their bounds) and
/// whether its triangle faces the viewer.
#[derive(Debug, Clone)]
pub struct FragmentIn<'a> {
    pub inputs: &'a [(u32, Vec<Bounded>)],
    pub frag_coord: [Bounded; 4],
    pub front_facing: bool,
}

/// What a fragment stage's evaluation gave.
#[derive(Debug, Clone, PartialEq)]
pub enum Shaded {
    /// The colour at location 0 with its bound; `unsure`: a branch inside
    /// its bound was taken.
    Colour {
        value: [Bounded; 4],
        unsure: bool,
    },
    Discarded,
    /// An open rule, or a construct the evaluation does not know (which
    /// the shader records for its caller to report).
    Unstable,
}

/// A fragment stage evaluated per pixel.
pub trait FragmentShader: Send + Sync {
    fn shade(&self, f: &FragmentIn) -> Shaded;

    /// Whether the stage takes derivatives, so needs its fragment's 2x2
    /// quad ([`FragmentShader::shade_quad`]).
    fn needs_quad(&self) -> bool {
        false
    }

    /// The fragment `quad[lane]` evaluated with its quad (upper row left
    /// to right, then the lower), every fragment of one triangle.
    fn shade_quad(&self, quad: &[FragmentIn; 4], lane: usize) -> Shaded {
        self.shade(&quad[lane])
    }
}

impl<T: FragmentShader> FragmentShader for std::sync::Arc<T> {
    fn shade(&self, f: &FragmentIn) -> Shaded {
        (**self).shade(f)
    }

    fn needs_quad(&self) -> bool {
        (**self).needs_quad()
    }

    fn shade_quad(&self, quad: &[FragmentIn; 4], lane: usize) -> Shaded {
        (**self).shade_quad(quad, lane)
    }
}

pub(super) struct ProgramVaryings {
    vertices: Vec<ProgramVertex>,
    /// Locations the fragment stage reads flat (the provoking vertex's).
    flat: Vec<u32>,
    fragment: Box<dyn FragmentShader>,
}

impl ProgramVaryings {
    /// The fragment stage's value at `(x, y)` of triangle `t` into `alts`;
    /// returns the hard cases met ([`hard`]). `at` gives the triangle's
    /// barycentrics at another pixel centre (a helper of the pixel's 2x2
    /// quad, for a stage that takes derivatives).
    pub(super) fn lit(
        &self,
        t: &Tri,
        bary: &Barycentrics,
        at: &dyn Fn(f64, f64) -> Barycentrics,
        (x, y): (f64, f64),
        clear: [f32; 4],
        alts: &mut Vec<Alt>,
    ) -> u16 {
        let unknown = |alts: &mut Vec<Alt>, flag: u16| {
            alts.push(Alt {
                value: clear.map(f64::from),
                bound: [f64::INFINITY; 4],
                terms: Terms::default(),
            });
            flag
        };
        let vs = t.v.map(|v| &self.vertices[v as usize]);
        if vs.iter().any(|v| v.unstable) {
            return unknown(alts, hard::OPEN_RULE);
        }
        let shaded = if self.fragment.needs_quad() {
            // Quads sit at even window coordinates; `(x, y)` is a centre.
            let (px, py) = ((x - 0.5) as i64, (y - 0.5) as i64);
            let (qx, qy) = ((px & !1) as f64 + 0.5, (py & !1) as f64 + 0.5);
            let lane = ((py & 1) * 2 + (px & 1)) as usize;
            let centres = [
                (qx, qy),
                (qx + 1.0, qy),
                (qx, qy + 1.0),
                (qx + 1.0, qy + 1.0),
            ];
            let mut inputs = Vec::with_capacity(4);
            for (i, &(cx, cy)) in centres.iter().enumerate() {
                let b = if i == lane { *bary } else { at(cx, cy) };
                let Some(v) = self.inputs(&vs, &b) else {
                    return unknown(alts, hard::OPEN_RULE);
                };
                inputs.push(v);
            }
            let quad: [FragmentIn; 4] =
                std::array::from_fn(|i| self.fragment_in(t, &inputs[i], centres[i]));
            self.fragment.shade_quad(&quad, lane)
        } else {
            let Some(inputs) = self.inputs(&vs, bary) else {
                return unknown(alts, hard::OPEN_RULE);
            };
            self.fragment.shade(&self.fragment_in(t, &inputs, (x, y)))
        };
        match shaded {
            Shaded::Colour { value, unsure } => {
                alts.push(Alt {
                    value: value.map(|b| b.v),
                    bound: value.map(|b| b.e),
                    terms: Terms::default(),
                });
                if unsure {
                    hard::UNSURE_BRANCH
                } else {
                    0
                }
            }
            Shaded::Discarded => unknown(alts, hard::DISCARD),
            Shaded::Unstable => unknown(alts, hard::OPEN_RULE),
        }
    }

    /// A fragment of triangle `t` at the pixel centre `(x, y)`.
    fn fragment_in<'i>(
        &self,
        t: &Tri,
        inputs: &'i [(u32, Vec<Bounded>)],
        (x, y): (f64, f64),
    ) -> FragmentIn<'i> {
        let plane = |p: &raster::Plane| {
            Bounded::new(p.at(x, y), raster::PLANE_K * num::U * p.magnitude(x, y))
        };
        let (z, ze) = t.depth(x, y);
        FragmentIn {
            inputs,
            frag_coord: [
                Bounded::new(x, 0.0),
                Bounded::new(y, 0.0),
                Bounded::new(z, ze),
                plane(&t.w),
            ],
            // Set-up turns a triangle that is counter-clockwise in
            // normalized device coordinates (front-facing, wgpu's default
            // and GL's): y runs down the window.
            front_facing: t.flipped,
        }
    }

    /// The vertices' outputs interpolated at `bary` (flat ones the
    /// provoking vertex's, which set-up keeps first); `None` where the
    /// vertices disagree on what they output.
    fn inputs(
        &self,
        vs: &[&ProgramVertex; 3],
        bary: &Barycentrics,
    ) -> Option<Vec<(u32, Vec<Bounded>)>> {
        let mut out = Vec::with_capacity(vs[0].outputs.len());
        for (k, (location, first)) in vs[0].outputs.iter().enumerate() {
            if self.flat.contains(location) {
                out.push((*location, first.clone()));
                continue;
            }
            let mut value = Vec::with_capacity(first.len());
            for c in 0..first.len() {
                let mut a = [(0.0, 0.0); 3];
                for (i, v) in vs.iter().enumerate() {
                    let (l, comps) = v.outputs.get(k)?;
                    let b = comps.get(c).filter(|_| l == location)?;
                    a[i] = (b.v, b.e);
                }
                let (v, e) = bary.interpolate(a);
                value.push(Bounded::new(v, e));
            }
            out.push((*location, value));
        }
        Some(out)
    }
}

impl Reference<Bounded> {
    /// The frame of a program: `vertices` as its vertex stage left them,
    /// drawn as the triangles `indices`, each pixel evaluated by
    /// `fragment`; the locations in `flat` not interpolated.
    #[allow(clippy::too_many_arguments)]
    pub fn of_program(
        vertices: Vec<ProgramVertex>,
        flat: Vec<u32>,
        fragment: Box<dyn FragmentShader>,
        indices: &[u32],
        (width, height): (u32, u32),
        clear: [f64; 4],
        profile: Profile,
    ) -> Result<Reference, RefError> {
        if let Some(i) = indices.iter().find(|&&i| i as usize >= vertices.len()) {
            return Err(RefError::Quantity(format!(
                "index {i} past the {} vertices",
                vertices.len()
            )));
        }
        let window = vertices
            .iter()
            .map(|v| {
                let clip = v.clip.map(|c| c.v as f32);
                // The device's position within the evaluation's bound of
                // the value, which `clip` rounds by half an ULP.
                let d = v.clip.map(|c| c.e + num::U * c.v.abs());
                raster::WindowVertex {
                    err: raster::window_error_of(clip, d, width, height),
                    snap: profile.window_snap,
                    ..raster::window(clip, width, height)
                }
            })
            .collect();
        let varyings = Varyings::Program(Box::new(ProgramVaryings {
            vertices,
            flat,
            fragment,
        }));
        Self::assemble(
            Effects::none(),
            profile,
            window,
            varyings,
            indices,
            (width, height),
            clear,
        )
    }
}
