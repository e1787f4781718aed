//! Layout checks: std140 as the GL application writes it (our own rules,
//! [`crate::rules`]) against what the translated shader reads (naga's IR and
//! WGSL's natural layout, from [`crate::reflect`]): one block (`block.rs`),
//! the same block in the two stages of a program (`stages.rs`), across the
//! corpus (`corpus.rs`), and against glslang ([`glslang`], when installed).
//! A program's report also carries its stage interface ([`crate::interface`]).

mod block;
mod corpus;
pub mod emit;
pub mod glslang;
mod stages;

pub use crate::interface::InterfaceRow;
pub use block::block_table;
pub use corpus::check_corpus;
pub use glslang::compare_with_glslang;

use std::collections::BTreeMap;

use serde::Serialize;

use crate::diag::{Diagnostic, Location};
use crate::reflect::{IrPlacement, ShaderReflection};
use crate::rules::Placed;
use crate::Stage;

/// One member of a block, as each party lays it out.
#[derive(Debug, Clone, Serialize)]
pub struct MemberRow {
    pub name: String,
    /// Name in the IR/WGSL where the port renamed it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub internal: Option<String>,
    #[serde(rename = "type")]
    pub ty: String,
    pub line: usize,
    pub std140: Placed,
    pub naga: Option<IrPlacement>,
    pub wgsl: Option<IrPlacement>,
    /// glslang's offset, when glslang was run.
    pub glslang: Option<u32>,
    /// Whether every party that reported places the member at the same
    /// offset with the same strides.
    pub agrees: bool,
    /// The member's GLSL type (for code generation), not serialised.
    #[serde(skip)]
    pub glsl_type: crate::types::GlslType,
}

#[derive(Debug, Clone, Serialize)]
pub struct BlockTable {
    #[serde(flatten)]
    pub id: crate::port::BlockId,
    pub stages: Vec<Stage>,
    /// `file:line` of the declaration in each stage.
    pub declared: Vec<String>,
    /// End of the last member under std140: what a GL application allocates.
    pub std140_size: u32,
    /// The minimum binding size WGSL requires (the struct's size).
    pub wgsl_size: Option<u32>,
    pub naga_size: Option<u32>,
    pub glslang_size: Option<u32>,
    pub members: Vec<MemberRow>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ProgramLayout {
    pub name: String,
    /// The stages' files; one is empty for a shader checked alone.
    pub vertex: String,
    pub fragment: String,
    pub blocks: Vec<BlockTable>,
    /// Textures and samplers (split from combined samplers), beside the blocks.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub resources: Vec<ResourceRow>,
    pub interface: Vec<InterfaceRow>,
    /// Vertex outputs no fragment input reads.
    pub unused_outputs: Vec<String>,
    /// Whether glslang's reflection was compared (false: not installed, or it failed).
    pub glslang: bool,
    pub diagnostics: Vec<Diagnostic>,
}

/// A combined sampler's texture and sampler bindings, in the stages that
/// declare it, and what naga's IR holds there.
#[derive(Debug, Clone, Serialize)]
pub struct ResourceRow {
    pub name: String,
    pub combined: String,
    pub texture: String,
    pub texture_binding: u32,
    pub sampler: String,
    pub sampler_binding: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unit: Option<u32>,
    pub stages: Vec<Stage>,
    pub ir_texture: Option<String>,
    pub ir_sampler: Option<String>,
    pub agrees: bool,
}

/// The resource rows of a program's stages, one per name.
fn resources(shaders: &[(&ShaderReflection, Stage)]) -> (Vec<ResourceRow>, Vec<Diagnostic>) {
    let mut rows: Vec<ResourceRow> = Vec::new();
    let mut diags = Vec::new();
    for (shader, stage) in shaders {
        for t in &shader.textures {
            let p = &t.ported;
            if let Some(r) = rows.iter_mut().find(|r| r.name == p.name) {
                r.stages.push(*stage);
                continue;
            }
            if !t.agrees() {
                diags.push(Diagnostic::error(
                    crate::diag::Code::LayoutMismatch,
                    format!(
                        "naga's IR holds {} and {} at the bindings of `{} {}` (expected its \
                        texture and sampler)",
                        t.ir_texture.as_deref().unwrap_or("nothing"),
                        t.ir_sampler.as_deref().unwrap_or("nothing"),
                        p.combined,
                        p.name
                    ),
                    p.location.clone(),
                ));
            }
            rows.push(ResourceRow {
                name: p.name.clone(),
                combined: p.combined.clone(),
                texture: p.ty.clone(),
                texture_binding: p.texture_binding,
                sampler: if p.shadow {
                    "samplerShadow".into()
                } else {
                    "sampler".into()
                },
                sampler_binding: p.sampler_binding,
                unit: p.unit,
                stages: vec![*stage],
                ir_texture: t.ir_texture.clone(),
                ir_sampler: t.ir_sampler.clone(),
                agrees: t.agrees(),
            });
        }
    }
    (rows, diags)
}

/// Where the GLSL declares what the WGSL binds as `w`.
fn declared_at(shader: &ShaderReflection, w: &crate::reflect::WrittenBinding) -> Location {
    let block = shader
        .blocks
        .iter()
        .find(|b| w.holds == format!("uniform {}", b.id.name))
        .map(|b| b.location.clone());
    let texture = || {
        shader
            .textures
            .iter()
            .find(|t| t.ported.texture == w.name || t.ported.sampler == w.name)
            .map(|t| t.ported.location.clone())
    };
    block
        .or_else(texture)
        .unwrap_or_else(|| Location::file(shader.file.clone()))
}

/// Two different resources at one `@group @binding` of the emitted WGSL,
/// in one stage or across the stages of a program: a pipeline would bind
/// one buffer to both. The same block in both stages is one resource.
fn binding_collisions(shaders: &[&ShaderReflection]) -> Vec<Diagnostic> {
    let mut seen: Vec<(&crate::reflect::WrittenBinding, &ShaderReflection)> = Vec::new();
    let mut diags = Vec::new();
    for shader in shaders {
        for w in &shader.bindings {
            let clash = seen.iter().find(|(o, s)| {
                (o.group, o.binding) == (w.group, w.binding)
                    && (o.holds != w.holds || (std::ptr::eq(*s, *shader) && o.name != w.name))
            });
            match clash {
                Some((o, s)) => diags.push(
                    Diagnostic::error(
                        crate::diag::Code::LayoutBinding,
                        format!(
                            "the WGSL binds `{}` ({}) at @group({}) @binding({}), where `{}` \
                            ({}) is bound too",
                            w.name, w.holds, w.group, w.binding, o.name, o.holds
                        ),
                        declared_at(shader, w),
                    )
                    .with_related(declared_at(s, o), "bound there too"),
                ),
                None => seen.push((w, shader)),
            }
        }
    }
    diags
}

/// Everything `shadercheck layout` reports.
#[derive(Debug, Clone, Serialize)]
pub struct LayoutReport {
    pub programs: Vec<ProgramLayout>,
    /// Findings across the corpus (one block name, several layouts).
    pub corpus: Vec<Diagnostic>,
}

impl LayoutReport {
    pub fn diagnostics(&self) -> impl Iterator<Item = &Diagnostic> {
        self.programs
            .iter()
            .flat_map(|p| p.diagnostics.iter())
            .chain(&self.corpus)
    }

    pub fn has_errors(&self) -> bool {
        self.diagnostics().any(Diagnostic::is_error)
    }
}

/// Checks one program: its blocks, both stages against each other, and the
/// stage interface (`renames`: fragment input key to vertex output key).
/// One shader alone: its blocks (std140 against naga and WGSL), no
/// interface (there is no other stage to match), as glslang reflects a
/// single shader.
pub fn check_shader(name: &str, shader: &ShaderReflection, stage: Stage) -> ProgramLayout {
    let mut diags = Vec::new();
    let mut blocks = Vec::new();
    for b in &shader.blocks {
        let (table, d) = block_table(shader, b);
        diags.extend(d);
        blocks.push(table);
    }
    let (vertex, fragment) = match stage {
        Stage::Vertex => (shader.file.clone(), String::new()),
        Stage::Fragment => (String::new(), shader.file.clone()),
    };
    let (resources, d) = resources(&[(shader, stage)]);
    diags.extend(d);
    diags.extend(binding_collisions(&[shader]));
    ProgramLayout {
        name: name.to_string(),
        vertex,
        fragment,
        blocks,
        resources,
        interface: Vec::new(),
        unused_outputs: Vec::new(),
        glslang: false,
        diagnostics: diags,
    }
}

pub fn check_program(
    name: &str,
    vs: &ShaderReflection,
    fs: &ShaderReflection,
    renames: &BTreeMap<String, String>,
) -> ProgramLayout {
    let mut diags = Vec::new();
    let mut blocks: Vec<BlockTable> = Vec::new();
    let mut by_name: BTreeMap<String, (usize, Location)> = BTreeMap::new();
    for (shader, stage) in [(vs, Stage::Vertex), (fs, Stage::Fragment)] {
        for b in &shader.blocks {
            let (table, d) = block_table(shader, b);
            diags.extend(d);
            match by_name.get(&b.id.name) {
                Some((i, vs_loc)) if stage == Stage::Fragment => {
                    match stages::compare_stages(&blocks[*i], &table, vs_loc, &b.location) {
                        Some(d) => {
                            diags.push(d);
                            blocks.push(table);
                        }
                        None => {
                            let t = &mut blocks[*i];
                            t.stages.push(Stage::Fragment);
                            t.declared.extend(table.declared);
                        }
                    }
                }
                _ => {
                    by_name.insert(b.id.name.clone(), (blocks.len(), b.location.clone()));
                    blocks.push(table);
                }
            }
        }
    }
    let (interface, unused, idiags) = crate::interface::check_interface(vs, fs, renames);
    diags.extend(idiags);
    diags.extend(binding_collisions(&[vs, fs]));
    let (resources, d) = resources(&[(vs, Stage::Vertex), (fs, Stage::Fragment)]);
    diags.extend(d);
    ProgramLayout {
        name: name.to_string(),
        vertex: vs.file.clone(),
        fragment: fs.file.clone(),
        blocks,
        resources,
        interface,
        unused_outputs: unused,
        glslang: false,
        diagnostics: diags,
    }
}
