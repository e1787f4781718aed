//! One batch of generated cases: a set of uniform values (packed as
//! `check` packs them, and the same values by key for OpenGL) and the
//! cases' inputs.

use std::collections::BTreeMap;

use super::generate::{self, Rng};
use super::Options;
use crate::gpu::UniformBuffer;
use crate::port::PortedVar;
use crate::reflect::ShaderReflection;
use crate::types::GlslType;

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
    let (mut uniforms, values) = match by_key(rng, reflection, module) {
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
    let mut out = Vec::with_capacity(inputs.len());
    for (v, c) in inputs.iter().zip(case) {
        match v.ty {
            // The port gives a matrix input a location per column.
            crate::types::GlslType::Matrix { rows, .. } => out.extend(
                c.chunks(rows as usize)
                    .enumerate()
                    .map(|(k, column)| (v.location + k as u32, column.to_vec())),
            ),
            _ => out.push((v.location, c.clone())),
        }
    }
    out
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

/// A struct, or an array of them: a member the packer cannot hold, whose
/// values are written at the IR's layout and given to OpenGL field by field.
fn structured(t: &GlslType) -> bool {
    match t {
        GlslType::Struct { .. } => true,
        GlslType::Array { element, .. } => structured(element),
        _ => false,
    }
}

/// How many values a `t` holds flat; `None` for what holds no numbers.
fn flat_len(t: &GlslType) -> Option<usize> {
    Some(match t {
        GlslType::Scalar { .. } => 1,
        GlslType::Vector { size, .. } => *size as usize,
        GlslType::Matrix { columns, rows, .. } => (*columns * *rows) as usize,
        GlslType::Array {
            element,
            len: Some(n),
        } => *n as usize * flat_len(element)?,
        GlslType::Struct { fields, .. } => fields
            .iter()
            .map(|(_, t)| flat_len(t))
            .sum::<Option<usize>>()?,
        _ => return None,
    })
}

/// A struct's flat values under the names OpenGL gives its leaves
/// (`Block.material.diffuse`, `Block.lights[2].position`; an array of
/// non-structs whole, as GL sets it from its first element's location).
fn expand(key: &str, t: &GlslType, flat: &[f64], out: &mut BTreeMap<String, Vec<f64>>) {
    match t {
        GlslType::Struct { fields, .. } => {
            let mut at = 0;
            for (name, ft) in fields {
                let n = flat_len(ft).unwrap_or(0);
                expand(&format!("{key}.{name}"), ft, &flat[at..at + n], out);
                at += n;
            }
        }
        GlslType::Array { element, .. } if structured(element) => {
            let n = flat_len(element).unwrap_or(0).max(1);
            for (i, chunk) in flat.chunks(n).enumerate() {
                expand(&format!("{key}[{i}]"), element, chunk, out);
            }
        }
        _ => {
            out.insert(key.to_string(), flat.to_vec());
        }
    }
}

/// The IR type and offset of a block member: the member of the block's
/// global at the offset the reflection gives it.
fn ir_member(module: &naga::Module, binding: u32, offset: u32) -> Option<naga::Handle<naga::Type>> {
    let (_, g) = module.global_variables.iter().find(|(_, g)| {
        g.space == naga::AddressSpace::Uniform
            && g.binding.as_ref().is_some_and(|b| b.binding == binding)
    })?;
    match &module.types[g.ty].inner {
        naga::TypeInner::Struct { members, .. } => {
            members.iter().find(|m| m.offset == offset).map(|m| m.ty)
        }
        _ => None,
    }
}

/// A value per block member by its key: each block packed as `check` packs
/// it, and the same values by key for OpenGL. A struct member is written
/// at the IR's layout and named for OpenGL leaf by leaf.
fn by_key(
    rng: &mut Rng,
    reflection: &ShaderReflection,
    module: &naga::Module,
) -> Result<Packed, String> {
    let mut sources = BTreeMap::new();
    for b in &reflection.blocks {
        for m in b.members.iter().filter(|m| !structured(&m.ty)) {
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
        let plain = crate::reflect::BlockReflection {
            members: b
                .members
                .iter()
                .filter(|m| !structured(&m.ty))
                .cloned()
                .collect(),
            ..b.clone()
        };
        let mut bytes = crate::pack::pack_block(&plain, &sources, None).map_err(said)?;
        values.extend(crate::pack::member_values(&plain, &sources, None).map_err(said)?);
        for m in b.members.iter().filter(|m| structured(&m.ty)) {
            let key = format!("{}.{}", b.id.name, m.name);
            let ty = m
                .naga
                .and_then(|p| ir_member(module, b.id.binding, p.offset).map(|t| (t, p.offset)));
            let Some((ty, offset)) = ty else {
                return Err(format!("the uniform `{key}` has no place in naga's IR"));
            };
            let flat = generate::ir_member(rng, module, ty, &mut bytes, offset as usize);
            if flat_len(&m.ty) != Some(flat.len()) {
                return Err(format!(
                    "the uniform `{key}` of type `{}` holds {} values in naga's IR, not the {} \
                     GLSL lists",
                    m.ty,
                    flat.len(),
                    flat_len(&m.ty).unwrap_or(0)
                ));
            }
            expand(&key, &m.ty, &flat, &mut values);
        }
        buffers.push(UniformBuffer {
            binding: b.id.binding,
            bytes,
        });
    }
    Ok((buffers, values))
}
