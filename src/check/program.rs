//! A scene of a program no lighting model describes, judged by the
//! program's own stages evaluated on the CPU ([`crate::interp`]): the
//! vertex stage at every vertex, the reference's rasterizer and
//! interpolation bound, the fragment stage at every pixel. The evaluation
//! reads the bytes the device was given (vertex streams, uniform blocks),
//! so it judges the translation and the driver, not the host's values.

use std::sync::Arc;

use naga::ShaderStage;

use crate::gpu::{TextureShape, VertexStream};
use crate::interp::{self, SceneFragment};
use crate::reference::{Profile, Reference};
use crate::render::PreparedScene;
use crate::scene::texture::TexImage;

/// A program's frame as its evaluation gives it, with the fragment stage
/// it calls (which keeps what it could not evaluate).
pub struct Evaluated {
    pub reference: Reference,
    pub fragment: Arc<SceneFragment>,
}

/// The frame of `p`'s program evaluated; `Err`: why it cannot be (said in
/// the result, which stays `unchecked`).
pub fn evaluate(p: &PreparedScene, profile: Profile) -> Result<Evaluated, String> {
    let d = &p.draw;
    if d.topology != wgpu::PrimitiveTopology::TriangleList {
        return Err(format!(
            "the scene draws {:?}; the evaluation draws triangle lists",
            d.topology
        ));
    }
    let textures = textures(d)?;
    let uniforms: Vec<(u32, &[u8])> = d
        .uniforms
        .iter()
        .map(|u| (u.binding, u.bytes.as_slice()))
        .collect();
    let vertex = interp::Stage::new(&d.vertex, ShaderStage::Vertex, &uniforms, profile)
        .map_err(|e| format!("the vertex stage: {e}"))?
        .with_textures(textures.clone());
    let inputs = attributes(&d.streams, d.vertex_count)?;
    let vertices = interp::vertices(&vertex, &inputs)?;
    let stage = interp::Stage::owned(
        d.fragment.clone(),
        ShaderStage::Fragment,
        &uniforms,
        profile,
    )
    .map_err(|e| format!("the fragment stage: {e}"))?
    .with_textures(textures);
    let flat = interp::flat_locations(&d.fragment);
    let fragment = Arc::new(SceneFragment::new(stage));
    let indices = match &d.indices {
        Some(i) => i.clone(),
        None => (0..d.vertex_count).collect(),
    };
    let reference = Reference::of_program(
        vertices,
        flat,
        Box::new(Arc::clone(&fragment)),
        &indices,
        (p.scene.width(), p.scene.height()),
        p.scene.image.background,
        profile,
    )
    .map_err(|e| e.to_string())?;
    Ok(Evaluated {
        reference,
        fragment,
    })
}

/// The scene's textures by binding: 2D images (the scene format's), as
/// the device samples them.
fn textures(d: &crate::gpu::Draw) -> Result<Vec<(u32, TexImage)>, String> {
    d.textures
        .iter()
        .map(|t| match t.shape {
            TextureShape::D2 => Ok((t.texture_binding, t.image.clone())),
            other => Err(format!(
                "the texture `{}` is bound as {other:?}; the evaluation samples 2D textures",
                t.image.sampler
            )),
        })
        .collect()
}

/// One vertex's attributes: components by location.
type Attributes = Vec<(u32, Vec<f32>)>;

/// Each vertex's attributes by location, read back from the streams the
/// device draws.
fn attributes(streams: &[VertexStream], count: u32) -> Result<Vec<Attributes>, String> {
    let mut out = vec![Vec::with_capacity(streams.len()); count as usize];
    for s in streams {
        use wgpu::VertexFormat as F;
        let (n, read): (usize, fn([u8; 4]) -> f32) = match s.format {
            F::Float32 | F::Float32x2 | F::Float32x3 | F::Float32x4 => {
                (s.format.size() as usize / 4, f32::from_le_bytes)
            }
            F::Sint32 | F::Sint32x2 | F::Sint32x3 | F::Sint32x4 => {
                (s.format.size() as usize / 4, |b| {
                    i32::from_le_bytes(b) as f32
                })
            }
            F::Uint32 | F::Uint32x2 | F::Uint32x3 | F::Uint32x4 => {
                (s.format.size() as usize / 4, |b| {
                    u32::from_le_bytes(b) as f32
                })
            }
            other => return Err(format!("a vertex stream of format {other:?}")),
        };
        let words: Vec<f32> = s
            .data
            .chunks_exact(4)
            .map(|w| read([w[0], w[1], w[2], w[3]]))
            .collect();
        if words.len() < n * count as usize {
            return Err(format!(
                "the stream at location {} holds {} values for {count} vertices",
                s.location,
                words.len()
            ));
        }
        for (v, attrs) in out.iter_mut().enumerate() {
            attrs.push((s.location, words[v * n..(v + 1) * n].to_vec()));
        }
    }
    Ok(out)
}
