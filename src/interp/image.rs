//! Images as the probe binds them: a white 1x1 texture with a nearest
//! sampler for every texture the shader declares, 2D, a 2D array of one
//! layer or a cube of six faces. Every texel is exactly 1.0, so a sample,
//! a load or a gather is (1, 1, 1, 1) with no error, whatever the
//! coordinates, layer or face; a size query is 1x1 with one level and one
//! layer.

use naga::{Expression as E, ImageClass, ImageDimension, ImageQuery, Module, TypeInner};

use super::value::{Sc, Value};
use super::Stop;
use crate::reference::num::Bounded;

fn white() -> Value {
    Value::Vector(vec![Sc::F(Bounded::new(1.0, 0.0)); 4])
}

pub(super) fn evaluate(e: &naga::Expression) -> Result<Value, Stop> {
    match e {
        E::ImageSample {
            depth_ref: Some(_), ..
        } => Err(Stop::Unsupported(
            "a depth-comparison sample (a shadow sampler)".into(),
        )),
        E::ImageSample { .. } | E::ImageLoad { .. } => Ok(white()),
        E::ImageQuery { query, .. } => Ok(match query {
            ImageQuery::Size { .. } => Value::Vector(vec![Sc::U(1); 2]),
            ImageQuery::NumLevels | ImageQuery::NumLayers | ImageQuery::NumSamples => {
                Value::Scalar(Sc::U(1))
            }
        }),
        _ => Err(Stop::Unsupported("an image expression".into())),
    }
}

/// Why the probe cannot bind an image of this type, if it cannot: it
/// binds white 2D, 2D array and cube sampled textures only.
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
                dim: ImageDimension::Cube,
                arrayed: false,
                class: ImageClass::Sampled { .. },
            } => None,
            TypeInner::Image {
                dim,
                arrayed,
                class,
            } => Some(format!(
                "the texture `{}` ({dim:?}{}, {class:?}): the probe binds 2D, 2D array and cube colour textures only",
                g.name.as_deref().unwrap_or("?"),
                if arrayed { " array" } else { "" }
            )),
            TypeInner::Sampler { comparison: true } => Some(format!(
                "the comparison sampler `{}`: the probe binds 2D, 2D array and cube colour textures only",
                g.name.as_deref().unwrap_or("?")
            )),
            _ => None,
        })
}
