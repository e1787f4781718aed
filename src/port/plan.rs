//! The link planner: bindings and varying locations shared by the two
//! stages of a program (naga would give every varying location 0).

use std::collections::{BTreeMap, BTreeSet};

use super::fixed::{self, FixedUse};
use super::model::{gathered_block_name, LinkPlan};
use super::scan::{Direction, Scanned};
use crate::types::GlslType;
use crate::Stage;

/// A varying of one stage in declaration order, before locations are known.
struct Varying {
    key: String,
    explicit: Option<u32>,
    pos: usize,
}

/// The varyings a stage shares with the other stage: vertex outputs or
/// fragment inputs, in declaration order.
fn varyings(s: &Scanned, stage: Stage, fixed: &FixedUse) -> Vec<Varying> {
    let dir = Direction::of_varyings(stage);
    let mut out: Vec<Varying> = s
        .io_vars
        .iter()
        .filter(|v| v.direction == dir)
        .flat_map(|v| split(v.name.clone(), &v.ty, v.location, v.range.start))
        .collect();
    for b in s.io_blocks.iter().filter(|b| b.direction == dir) {
        for m in &b.members {
            let key = format!("{}.{}", b.name, m.name);
            out.extend(split(key, &m.ty, None, m.decl_range.start));
        }
    }
    out.sort_by_key(|v| v.pos);
    // Built-in varyings after the declared ones.
    for (i, key) in fixed.varyings.iter().enumerate() {
        out.push(Varying {
            key: key.clone(),
            explicit: None,
            pos: usize::MAX - fixed.varyings.len() + i,
        });
    }
    out
}

/// A varying, or the pieces of one the port splits (a location each:
/// WGSL's stage interface holds only scalars and vectors).
fn split(key: String, ty: &GlslType, explicit: Option<u32>, pos: usize) -> Vec<Varying> {
    match varying_pieces(ty) {
        Some((n, _)) => (0..n)
            .map(|c| Varying {
                key: piece_key(&key, c),
                explicit: explicit.map(|l| l + c),
                pos,
            })
            .collect(),
        None => vec![Varying { key, explicit, pos }],
    }
}

/// How a varying of type `ty` splits into stage-interface variables: a
/// matrix into its columns, an array of scalars or vectors (`vec3 l[2]`,
/// sized) into its elements; the count and the piece's type.
pub fn varying_pieces(ty: &GlslType) -> Option<(u32, GlslType)> {
    match ty {
        GlslType::Matrix { columns, rows, .. } => Some((
            *columns,
            GlslType::vector(crate::types::Scalar::Float, *rows),
        )),
        GlslType::Array {
            element,
            len: Some(n),
        } if matches!(**element, GlslType::Scalar { .. } | GlslType::Vector { .. }) => {
            Some((*n, (**element).clone()))
        }
        _ => None,
    }
}

/// The link plan's key of piece `c` (a column or an element) of a split
/// varying `key`.
pub fn piece_key(key: &str, c: u32) -> String {
    format!("{key}[piece {c}]")
}

/// Hands out the lowest numbers (locations, bindings) not already taken.
pub(super) struct FreeNumbers {
    used: BTreeSet<u32>,
    next: u32,
}

impl FreeNumbers {
    pub(super) fn new(taken: impl IntoIterator<Item = u32>) -> Self {
        Self {
            used: taken.into_iter().collect(),
            next: 0,
        }
    }

    pub(super) fn take(&mut self) -> u32 {
        while self.used.contains(&self.next) {
            self.next += 1;
        }
        self.used.insert(self.next);
        self.next
    }
}

/// Assigns locations in declaration order, honouring explicit ones.
fn assign_locations(vars: &[Varying], fixed: &BTreeMap<String, u32>) -> BTreeMap<String, u32> {
    let mut free = FreeNumbers::new(
        vars.iter()
            .filter_map(|v| v.explicit)
            .chain(fixed.values().copied()),
    );
    vars.iter()
        .map(|v| {
            let loc = v
                .explicit
                .or_else(|| fixed.get(&v.key).copied())
                .unwrap_or_else(|| free.take());
            (v.key.clone(), loc)
        })
        .collect()
}

fn block_names(s: &Scanned, stage: Stage, fixed: &FixedUse) -> Vec<(String, Option<u32>)> {
    let mut names: Vec<(String, Option<u32>)> = s
        .uniform_blocks
        .iter()
        .map(|b| (b.name.clone(), b.binding))
        .collect();
    if !s.loose_uniforms.is_empty() {
        names.push((gathered_block_name(stage).to_string(), None));
    }
    names.extend(fixed.blocks.keys().map(|b| (b.clone(), None)));
    // After the blocks: a GL texture unit (`layout(binding)` on a sampler)
    // is not a uniform-buffer binding, so it is not honoured here.
    for sampler in &s.samplers {
        for e in sampler.elements() {
            names.push((texture_key(&e), None));
            names.push((sampler_key(&e), None));
        }
    }
    names
}

/// The link plan's key of a combined sampler's texture (`tex`, `tex[1]`).
pub fn texture_key(element: &str) -> String {
    format!("texture {element}")
}

/// The link plan's key of a combined sampler's sampler.
pub fn sampler_key(element: &str) -> String {
    format!("sampler {element}")
}

fn assign_bindings(
    names: impl IntoIterator<Item = (String, Option<u32>)>,
) -> BTreeMap<String, u32> {
    let names: Vec<_> = names.into_iter().collect();
    let mut free = FreeNumbers::new(names.iter().filter_map(|(_, b)| *b));
    let mut out = BTreeMap::new();
    for (name, explicit) in names {
        out.entry(name)
            .or_insert_with(|| explicit.unwrap_or_else(|| free.take()));
    }
    out
}

/// The plan for a shader on its own: its own blocks and varyings in order.
pub fn plan_standalone(s: &Scanned, stage: Stage) -> LinkPlan {
    let fixed = fixed::used(s, stage);
    LinkPlan {
        bindings: assign_bindings(block_names(s, stage, &fixed)),
        locations: assign_locations(&varyings(s, stage, &fixed), &BTreeMap::new()),
        renames: BTreeMap::new(),
        fixed,
    }
}

/// The plan for a vertex and fragment shader linked into one program.
/// `renames` maps a fragment input key to the vertex output key it reads
/// (the manifest's `varyings`). Unmatched fragment inputs get fresh locations;
/// the stage-interface check reports them.
pub fn plan_program(vs: &Scanned, fs: &Scanned, renames: &BTreeMap<String, String>) -> LinkPlan {
    let (vfixed, ffixed) = (
        fixed::used(vs, Stage::Vertex),
        fixed::used(fs, Stage::Fragment),
    );
    let fixed = vfixed.union(&ffixed);
    let bindings = assign_bindings(
        block_names(vs, Stage::Vertex, &fixed)
            .into_iter()
            .chain(block_names(fs, Stage::Fragment, &fixed)),
    );
    let mut locations = assign_locations(&varyings(vs, Stage::Vertex, &vfixed), &BTreeMap::new());
    let fs_vars = varyings(fs, Stage::Fragment, &ffixed);
    let matched: BTreeMap<String, u32> = fs_vars
        .iter()
        .filter_map(|v| {
            let key = renames.get(&v.key).unwrap_or(&v.key);
            locations.get(key).map(|l| (v.key.clone(), *l))
        })
        .collect();
    for (k, l) in assign_locations(&fs_vars, &matched) {
        locations.entry(k).or_insert(l);
    }
    LinkPlan {
        bindings,
        locations,
        renames: renames.clone(),
        fixed,
    }
}
