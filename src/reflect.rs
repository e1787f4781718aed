//! Reflection: what a ported shader declares (from the port, with original
//! names, GLSL types and lines) joined with what naga's IR makes of it
//! (offsets, strides, sizes), for every uniform block and stage variable.
//!
//! Two IR views of each block member: naga's IR as the GLSL front end built
//! it (the offsets naga assigns), and WGSL's natural layout of the same
//! struct (naga's `Layouter`: what the emitted WGSL, which carries no
//! `@size`/`@align`, is read with).

use std::collections::BTreeMap;

use serde::Serialize;

use crate::diag::Location;
use crate::port::{BlockId, Ported, PortedTexture, PortedVar};
use crate::types::GlslType;
use crate::Stage;

/// A combined sampler as the port split it, and what naga's IR holds at
/// its two bindings (WGSL's spelling: `texture_2d<f32>`, `sampler`).
#[derive(Debug, Clone, Serialize)]
pub struct TextureReflection {
    #[serde(flatten)]
    pub ported: PortedTexture,
    pub ir_texture: Option<String>,
    pub ir_sampler: Option<String>,
}

impl TextureReflection {
    /// The IR holds a texture of the declared kind and a sampler of the
    /// declared comparison at the two bindings.
    pub fn agrees(&self) -> bool {
        let t = &self.ported.ty;
        let dims = t
            .trim_start_matches(['i', 'u'])
            .trim_start_matches("texture");
        let (dim, arrayed) = match dims.strip_suffix("Array") {
            Some(d) => (d, true),
            None => (dims, false),
        };
        let want = format!(
            "texture_{}{}{}",
            if self.ported.shadow { "depth_" } else { "" },
            dim.to_lowercase(),
            if arrayed { "_array" } else { "" }
        );
        let sampler = if self.ported.shadow {
            "sampler_comparison"
        } else {
            "sampler"
        };
        self.ir_texture
            .as_deref()
            .is_some_and(|ir| ir.split('<').next() == Some(want.as_str()))
            && self.ir_sampler.as_deref() == Some(sampler)
    }
}

/// WGSL's name of a texture or sampler type of naga's IR.
fn resource_type(inner: &naga::TypeInner) -> Option<String> {
    use naga::{ImageClass, ImageDimension as D, ScalarKind as K};
    match inner {
        naga::TypeInner::Sampler { comparison } => Some(
            if *comparison {
                "sampler_comparison"
            } else {
                "sampler"
            }
            .into(),
        ),
        naga::TypeInner::Image {
            dim,
            arrayed,
            class,
        } => {
            let dim = match dim {
                D::D1 => "1d",
                D::D2 => "2d",
                D::D3 => "3d",
                D::Cube => "cube",
            };
            let array = if *arrayed { "_array" } else { "" };
            Some(match class {
                ImageClass::Depth { .. } => format!("texture_depth_{dim}{array}"),
                ImageClass::Sampled { kind, .. } => {
                    let k = match kind {
                        K::Sint => "i32",
                        K::Uint => "u32",
                        _ => "f32",
                    };
                    format!("texture_{dim}{array}<{k}>")
                }
                _ => format!("storage_texture_{dim}{array}"),
            })
        }
        _ => None,
    }
}

fn resource_at(m: &naga::Module, binding: u32) -> Option<String> {
    let gv = m.global_variables.iter().map(|(_, g)| g).find(|g| {
        g.space == naga::AddressSpace::Handle
            && g.binding
                .as_ref()
                .is_some_and(|b| b.group == 0 && b.binding == binding)
    })?;
    resource_type(&m.types[gv.ty].inner)
}

/// A member as one IR view places it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct IrPlacement {
    pub offset: u32,
    pub size: u32,
    pub align: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub array_stride: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub matrix_stride: Option<u32>,
}

#[derive(Debug, Clone, Serialize)]
pub struct MemberReflection {
    pub name: String,
    /// Name in the IR and the WGSL (after the port's renames).
    pub internal: String,
    #[serde(serialize_with = "crate::reflect::ser_type")]
    pub ty: GlslType,
    pub location: Location,
    /// naga's IR, as its GLSL front end built it.
    pub naga: Option<IrPlacement>,
    /// WGSL's natural layout of the translated struct.
    pub wgsl: Option<IrPlacement>,
    /// A loose uniform's initializer: its value when no source is given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub default: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Serialize)]
pub struct BlockReflection {
    #[serde(flatten)]
    pub id: BlockId,
    pub location: Location,
    pub members: Vec<MemberReflection>,
    /// The IR struct's size (naga's span).
    pub naga_size: Option<u32>,
    /// WGSL's size of the struct: the minimum binding size.
    pub wgsl_size: Option<u32>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ShaderReflection {
    pub file: String,
    pub stage: Stage,
    pub blocks: Vec<BlockReflection>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub textures: Vec<TextureReflection>,
    pub inputs: Vec<PortedVar>,
    pub outputs: Vec<PortedVar>,
    /// Every resource binding the emitted WGSL declares (empty when the
    /// shader did not translate).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bindings: Vec<WrittenBinding>,
}

/// A resource as the emitted WGSL declares it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct WrittenBinding {
    pub group: u32,
    pub binding: u32,
    /// The global's name in the WGSL.
    pub name: String,
    /// What it holds: `uniform Matrices`, `texture_2d<f32>`, `sampler`.
    pub holds: String,
}

/// Reflects a translated shader: the port's declarations joined with the
/// IR's layouts, and the bindings and locations read from the emitted
/// WGSL itself (naga's WGSL front end on the text written), so that a
/// check of them checks the output, not the port's plan.
/// `module` is the IR translated, `written` the WGSL emitted as naga's
/// WGSL front end reads it back.
pub fn reflect_translated(
    p: &Ported,
    module: &naga::Module,
    written: &naga::Module,
) -> ShaderReflection {
    let mut r = reflect(p, Some(module));
    read_written(&mut r, p, written);
    r
}

/// The location of every entry-point input and output of `m` by name
/// (struct members flattened).
fn entry_locations(m: &naga::Module) -> (BTreeMap<String, u32>, BTreeMap<String, u32>) {
    let mut ins = BTreeMap::new();
    let mut outs = BTreeMap::new();
    let add = |to: &mut BTreeMap<String, u32>,
               name: Option<&String>,
               ty: naga::Handle<naga::Type>,
               binding: Option<&naga::Binding>| {
        if let Some(naga::Binding::Location { location, .. }) = binding {
            if let Some(n) = name {
                to.insert(n.clone(), *location);
            }
        } else if let naga::TypeInner::Struct { members, .. } = &m.types[ty].inner {
            for sm in members {
                if let (Some(n), Some(naga::Binding::Location { location, .. })) =
                    (&sm.name, &sm.binding)
                {
                    to.insert(n.clone(), *location);
                }
            }
        }
    };
    for ep in &m.entry_points {
        for a in &ep.function.arguments {
            add(&mut ins, a.name.as_ref(), a.ty, a.binding.as_ref());
        }
        if let Some(r) = &ep.function.result {
            add(&mut outs, None, r.ty, r.binding.as_ref());
        }
    }
    (ins, outs)
}

/// naga's WGSL writer keeps a GLSL name unless it must avoid a keyword or
/// another name, then it appends `_N`: the name written for `internal`.
fn written_name<'a>(names: &'a BTreeMap<String, u32>, internal: &str) -> Option<&'a u32> {
    names.get(internal).or_else(|| {
        let mut found = names.iter().filter(|(n, _)| {
            n.strip_prefix(internal)
                .and_then(|rest| rest.strip_prefix('_'))
                .is_some_and(|d| d.is_empty() || d.chars().all(|c| c.is_ascii_digit()))
        });
        match (found.next(), found.next()) {
            (Some((_, l)), None) => Some(l),
            _ => None,
        }
    })
}

fn read_written(r: &mut ShaderReflection, p: &Ported, m: &naga::Module) {
    let (ins, outs) = entry_locations(m);
    for (vars, written) in [(&mut r.inputs, &ins), (&mut r.outputs, &outs)] {
        for v in vars.iter_mut() {
            if let Some(l) = written_name(written, &v.internal) {
                v.location = *l;
            }
        }
    }
    r.bindings = m
        .global_variables
        .iter()
        .filter_map(|(_, g)| {
            let b = g.binding.as_ref()?;
            let holds = match g.space {
                naga::AddressSpace::Uniform => format!(
                    "uniform {}",
                    m.types[g.ty].name.as_deref().unwrap_or("struct")
                ),
                naga::AddressSpace::Storage { .. } => "storage".to_string(),
                _ => resource_type(&m.types[g.ty].inner).unwrap_or_else(|| "resource".into()),
            };
            Some(WrittenBinding {
                group: b.group,
                binding: b.binding,
                name: g.name.clone().unwrap_or_default(),
                holds,
            })
        })
        .collect();
    for b in &mut r.blocks {
        let holds = format!("uniform {}", b.id.name);
        if let Some(w) = r.bindings.iter().find(|w| w.holds == holds) {
            b.id.binding = w.binding;
        }
    }
    let by_name = |name: &str| {
        r.bindings
            .iter()
            .find(|w| w.name == name)
            .map(|w| w.binding)
    };
    for (t, pt) in r.textures.iter_mut().zip(&p.textures) {
        if let Some(b) = by_name(&pt.texture) {
            t.ported.texture_binding = b;
        }
        if let Some(b) = by_name(&pt.sampler) {
            t.ported.sampler_binding = b;
        }
    }
}

pub fn ser_type<S: serde::Serializer>(t: &GlslType, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&t.to_string())
}

/// Reflects a ported shader against naga's IR of it (`module` may be `None`
/// when naga could not parse it; the GLSL side is still reported).
pub fn reflect(p: &Ported, module: Option<&naga::Module>) -> ShaderReflection {
    let mut layouter = naga::proc::Layouter::default();
    let module = module.filter(|m| layouter.update(m.to_ctx()).is_ok());
    let blocks = p
        .blocks
        .iter()
        .map(|b| {
            let ir = module.and_then(|m| uniform_struct(m, b.id.binding));
            let (members, naga_size, wgsl_size) = match (ir, module) {
                (Some((members, span)), Some(m)) => {
                    let natural = natural_offsets(&layouter, members);
                    let refl = b
                        .members
                        .iter()
                        .map(|pm| {
                            let i = members
                                .iter()
                                .position(|sm| sm.name.as_deref() == Some(pm.internal.as_str()));
                            MemberReflection {
                                name: pm.name.clone(),
                                internal: pm.internal.clone(),
                                ty: pm.ty.clone(),
                                location: pm.location.clone(),
                                naga: i.map(|i| {
                                    placement(m, &layouter, members[i].ty, members[i].offset)
                                }),
                                wgsl: i.map(|i| {
                                    let mut pl = placement(m, &layouter, members[i].ty, natural[i]);
                                    natural_strides(m, &layouter, members[i].ty, &mut pl);
                                    pl
                                }),
                                default: pm.default.clone(),
                            }
                        })
                        .collect();
                    let wgsl_size = struct_natural_size(&layouter, members, &natural);
                    (refl, Some(span), Some(wgsl_size))
                }
                _ => (
                    b.members
                        .iter()
                        .map(|pm| MemberReflection {
                            name: pm.name.clone(),
                            internal: pm.internal.clone(),
                            ty: pm.ty.clone(),
                            location: pm.location.clone(),
                            naga: None,
                            wgsl: None,
                            default: pm.default.clone(),
                        })
                        .collect(),
                    None,
                    None,
                ),
            };
            BlockReflection {
                id: b.id.clone(),
                location: b.location.clone(),
                members,
                naga_size,
                wgsl_size,
            }
        })
        .collect();
    let textures = p
        .textures
        .iter()
        .map(|t| TextureReflection {
            ported: t.clone(),
            ir_texture: module.and_then(|m| resource_at(m, t.texture_binding)),
            ir_sampler: module.and_then(|m| resource_at(m, t.sampler_binding)),
        })
        .collect();
    ShaderReflection {
        file: p.source.name(),
        stage: p.stage,
        blocks,
        textures,
        inputs: p.inputs.clone(),
        outputs: p.outputs.clone(),
        bindings: Vec::new(),
    }
}

/// The struct members and span of the uniform buffer at `binding` (set 0).
fn uniform_struct(m: &naga::Module, binding: u32) -> Option<(&[naga::StructMember], u32)> {
    let gv = m.global_variables.iter().map(|(_, g)| g).find(|g| {
        g.space == naga::AddressSpace::Uniform
            && g.binding
                .as_ref()
                .is_some_and(|b| b.group == 0 && b.binding == binding)
    })?;
    match &m.types[gv.ty].inner {
        naga::TypeInner::Struct { members, span } => Some((members.as_slice(), *span)),
        _ => None,
    }
}

fn placement(
    m: &naga::Module,
    l: &naga::proc::Layouter,
    ty: naga::Handle<naga::Type>,
    offset: u32,
) -> IrPlacement {
    let tl = l[ty];
    let (array_stride, matrix_stride) = strides(m, ty);
    IrPlacement {
        offset,
        size: tl.size,
        align: tl.alignment * 1,
        array_stride,
        matrix_stride,
    }
}

/// The strides the IR type itself carries (arrays) or implies (matrix columns).
fn strides(m: &naga::Module, ty: naga::Handle<naga::Type>) -> (Option<u32>, Option<u32>) {
    match &m.types[ty].inner {
        naga::TypeInner::Array { base, stride, .. } => (Some(*stride), strides(m, *base).1),
        naga::TypeInner::Matrix { rows, scalar, .. } => {
            let col = naga::proc::Alignment::from(*rows) * u32::from(scalar.width);
            (None, Some(col))
        }
        _ => (None, None),
    }
}

/// WGSL without layout attributes: each member at its type's natural
/// alignment after the previous one, arrays at their natural stride.
fn natural_offsets(l: &naga::proc::Layouter, members: &[naga::StructMember]) -> Vec<u32> {
    let mut offset = 0;
    members
        .iter()
        .map(|sm| {
            let tl = l[sm.ty];
            let at = tl.alignment.round_up(offset);
            offset = at + tl.size;
            at
        })
        .collect()
}

fn natural_strides(
    m: &naga::Module,
    l: &naga::proc::Layouter,
    ty: naga::Handle<naga::Type>,
    pl: &mut IrPlacement,
) {
    if let naga::TypeInner::Array { base, size, .. } = &m.types[ty].inner {
        let stride = l[*base].to_stride();
        pl.array_stride = Some(stride);
        if let naga::ArraySize::Constant(n) = size {
            pl.size = stride * n.get();
        }
    }
}

/// The struct's size from its members' natural offsets, rounded up to its alignment.
fn struct_natural_size(
    l: &naga::proc::Layouter,
    members: &[naga::StructMember],
    offsets: &[u32],
) -> u32 {
    let (end, align) = members
        .iter()
        .zip(offsets)
        .fold((0, 1), |(_, a), (sm, off)| {
            let tl = l[sm.ty];
            (off + tl.size, a.max(tl.alignment * 1))
        });
    end.div_ceil(align) * align
}
