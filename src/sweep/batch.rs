//! One batch of generated cases: a set of uniform values (packed as
//! `check` packs them, and the same values by key for OpenGL) and the
//! cases' inputs.

use std::collections::BTreeMap;

use super::generate::{self, Rng};
use super::Options;
use crate::gpu::UniformBuffer;
use crate::port::PortedVar;
use crate::reflect::ShaderReflection;

pub(super) struct Batch {
    pub uniforms: Vec<UniformBuffer>,
    /// The uniform values by key for OpenGL; `Err`: why GL cannot be fed
    /// them (the device and the evaluation still read the same bytes).
    pub values: Result<BTreeMap<String, Vec<f64>>, String>,
    /// A value per stage input, case by case.
    pub cases: Vec<Vec<Vec<f32>>>,
}

impl Batch {
    /// The uniform bytes by binding, as the evaluation reads them.
    pub fn bytes(&self) -> Vec<(u32, &[u8])> {
        self.uniforms
            .iter()
            .map(|u| (u.binding, u.bytes.as_slice()))
            .collect()
    }
}

/// `n` cases and one set of uniforms for the stage of `reflection`.
pub(super) fn batch(
    rng: &mut Rng,
    reflection: &ShaderReflection,
    module: &naga::Module,
    opts: &Options,
    n: usize,
) -> Batch {
    let (mut uniforms, values) = match by_key(rng, reflection) {
        Ok((u, v)) => (u, Ok(v)),
        Err(why) => (ir_uniforms(rng, module), Err(why)),
    };
    if let Some((member, by)) = &opts.misplace {
        crate::render::misplace_member(reflection.blocks.iter(), &mut uniforms, member, *by);
    }
    let cases = (0..n)
        .map(|_| generate::case(rng, &reflection.inputs))
        .collect();
    Batch {
        uniforms,
        values,
        cases,
    }
}

/// A case's inputs by location, as the evaluation takes them.
pub(super) fn located(inputs: &[PortedVar], case: &[Vec<f32>]) -> Vec<(u32, Vec<f32>)> {
    inputs
        .iter()
        .zip(case)
        .map(|(v, c)| (v.location, c.clone()))
        .collect()
}

/// Every uniform global's bytes, generated at the IR's layout.
fn ir_uniforms(rng: &mut Rng, module: &naga::Module) -> Vec<UniformBuffer> {
    module
        .global_variables
        .iter()
        .filter(|(_, g)| g.space == naga::AddressSpace::Uniform)
        .filter_map(|(_, g)| {
            let b = g.binding.as_ref()?;
            Some(UniformBuffer {
                binding: b.binding,
                bytes: generate::ir_uniform(rng, module, g.ty),
            })
        })
        .collect()
}

type Packed = (Vec<UniformBuffer>, BTreeMap<String, Vec<f64>>);

/// A value per block member by its key: each block packed as `check` packs
/// it, and the same values by key for OpenGL.
fn by_key(rng: &mut Rng, reflection: &ShaderReflection) -> Result<Packed, String> {
    let mut sources = BTreeMap::new();
    for b in &reflection.blocks {
        for m in &b.members {
            let key = format!("{}.{}", b.id.name, m.name);
            let s = generate::source(rng, &m.ty).ok_or_else(|| {
                format!(
                    "the uniform `{key}` of type `{}`: the probe generates no value for it",
                    m.ty
                )
            })?;
            sources.insert(key, s);
        }
    }
    let said = |d: Vec<crate::diag::Diagnostic>| {
        d.first()
            .map_or("a uniform could not be packed".to_string(), |d| {
                d.message.clone()
            })
    };
    let mut buffers = Vec::new();
    let mut values = BTreeMap::new();
    for b in &reflection.blocks {
        let bytes = crate::pack::pack_block(b, &sources, None).map_err(said)?;
        buffers.push(UniformBuffer {
            binding: b.id.binding,
            bytes,
        });
        values.extend(crate::pack::member_values(b, &sources, None).map_err(said)?);
    }
    Ok((buffers, values))
}
