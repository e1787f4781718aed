//! Images as the probe binds them: a white 1x1 texture with a nearest
//! sampler for every texture the shader declares, 2D, a 2D array of one
//! layer, 3D of one slice, a cube of six faces or a cube array of one
//! cube. Every texel is exactly 1.0, so a sample,
//! a load or a gather is (1, 1, 1, 1) with no error, whatever the
//! coordinates, layer or face; a size query is 1x1 with one level and one
//! layer. A 2D depth texture holds [`DEPTH`] and is sampled through a
//! `LessEqual` comparison: 1 where the reference is at most it.

use naga::{Expression as E, ImageClass, ImageDimension, ImageQuery, Module, TypeInner};

use super::value::{Sc, Value};
use super::Stop;
use crate::reference::num::Bounded;

pub use crate::scene::texture::PROBE_DEPTH as DEPTH;

/// A depth comparison, as the probe's samplers make it (`LessEqual`, one
/// texel: nearest): 1 where the reference is at most the texel's depth,
/// else 0; a reference within its bound of it may go either way.
pub(super) fn compare_depth(r: Bounded, flags: &mut super::Flags) -> Value {
    if r.e > 0.0 && (r.v - DEPTH).abs() <= r.e {
        flags.ambiguous(format!(
            "a depth comparison of {} with the texel's {DEPTH} within its bound {:e}",
            r.v, r.e
        ));
    }
    let passed = f64::from(u8::from(r.v <= DEPTH));
    Value::Scalar(Sc::F(Bounded::new(passed, 0.0)))
}

fn white() -> Value {
    Value::Vector(vec![Sc::F(Bounded::new(1.0, 0.0)); 4])
}

pub(super) fn evaluate(
    module: &Module,
    arena: &naga::Arena<naga::Expression>,
    h: naga::Handle<naga::Expression>,
) -> Result<Value, Stop> {
    match &arena[h] {
        E::ImageSample { .. } | E::ImageLoad { .. } => Ok(white()),
        E::ImageQuery { query, image } => Ok(match query {
            ImageQuery::Size { .. } => {
                let deep = matches!(
                    &arena[*image],
                    E::GlobalVariable(g) if matches!(
                        module.types[module.global_variables[*g].ty].inner,
                        TypeInner::Image { dim: ImageDimension::D3, .. }
                    )
                );
                Value::Vector(vec![Sc::U(1); if deep { 3 } else { 2 }])
            }
            ImageQuery::NumLevels | ImageQuery::NumLayers | ImageQuery::NumSamples => {
                Value::Scalar(Sc::U(1))
            }
        }),
        _ => Err(Stop::Unsupported("an image expression".into())),
    }
}

/// Why the probe cannot bind an image of this type, if it cannot: it
/// binds white 2D, 2D array and cube sampled textures, and 2D depth
/// textures of depth 1, compared `LessEqual`.
pub(super) fn unsupported(module: &Module) -> Option<String> {
    module
        .global_variables
        .iter()
        .find_map(|(_, g)| match module.types[g.ty].inner {
            TypeInner::Image {
                dim: ImageDimension::D2,
                class: ImageClass::Sampled { .. },
                ..
            }
            | TypeInner::Image {
                dim: ImageDimension::Cube | ImageDimension::D3,
                class: ImageClass::Sampled { .. },
                ..
            }
            | TypeInner::Image {
                dim: ImageDimension::D2,
                arrayed: false,
                class: ImageClass::Depth { multi: false },
            } => None,
            TypeInner::Image {
                dim,
                arrayed,
                class,
            } => Some(format!(
                "the texture `{}` ({dim:?}{}, {class:?}): the probe binds 2D, 2D array, 3D, cube and cube array colour textures and 2D depth textures only",
                g.name.as_deref().unwrap_or("?"),
                if arrayed { " array" } else { "" }
            )),
            _ => None,
        })
}

impl super::eval::Machine<'_> {
    /// A sample or a size query of a frame's texture, as the reference
    /// samples (one level: nearest exactly, with both texels where the
    /// coordinate's bound reaches a border; linear with the filtering
    /// bound).
    pub(super) fn scene_image(
        &mut self,
        e: &naga::Expression,
        arena: &naga::Arena<naga::Expression>,
    ) -> Result<Value, Stop> {
        let (E::ImageSample { image, .. } | E::ImageQuery { image, .. }) = e else {
            return Err(Stop::Unsupported("an image expression".into()));
        };
        let tex = texture(
            self.module,
            self.textures.unwrap_or_default(),
            &arena[*image],
        )?;
        match e {
            E::ImageQuery {
                query: ImageQuery::Size { .. },
                ..
            } => Ok(Value::Vector(vec![
                Sc::U(tex.image.width),
                Sc::U(tex.image.height),
            ])),
            E::ImageQuery { .. } => Ok(Value::Scalar(Sc::U(1))),
            E::ImageSample {
                coordinate,
                gather: None,
                array_index: None,
                offset: None,
                depth_ref: None,
                ..
            } => {
                let at = self.expr(*coordinate)?.components()?;
                let [u, v] = [0, 1].map(|i| at.get(i).copied().map(Sc::float));
                let (Some(u), Some(v)) = (u, v) else {
                    return Err(Stop::Unsupported("a sample without a 2D coordinate".into()));
                };
                let (u, v) = (u?, v?);
                let mut texels = Vec::with_capacity(4);
                tex.sample((u.v, u.e), (v.v, v.e), &mut texels);
                if texels.len() > 1 {
                    self.flags.ambiguous(format!(
                        "a nearest sample at ({}, {}) within its bound of a texel border",
                        u.v, v.v
                    ));
                }
                let t = texels
                    .first()
                    .ok_or_else(|| Stop::Unstable("a sample with no texel".into()))?;
                Ok(Value::Vector(
                    (0..4)
                        .map(|c| Sc::F(Bounded::new(t.value[c], t.bound[c])))
                        .collect(),
                ))
            }
            _ => Err(Stop::Unsupported(
                "a gather, offset, array or comparison sample of a scene's texture".into(),
            )),
        }
    }
}

/// The frame's texture an image expression names.
fn texture<'t>(
    module: &Module,
    textures: &'t [(u32, crate::reference::texture::RefTexture)],
    image: &naga::Expression,
) -> Result<&'t crate::reference::texture::RefTexture, Stop> {
    let E::GlobalVariable(g) = image else {
        return Err(Stop::Unsupported("an image that is not a global".into()));
    };
    let gv = &module.global_variables[*g];
    let binding = gv.binding.as_ref().map(|b| (b.group, b.binding));
    textures
        .iter()
        .find(|(b, _)| Some((0, *b)) == binding)
        .map(|(_, t)| t)
        .ok_or_else(|| {
            Stop::Unsupported(format!(
                "the texture `{}`: the scene binds no image there",
                gv.name.as_deref().unwrap_or("?")
            ))
        })
}
