//! The porting pass: legacy GLSL (1.10 to 4.20) to the Vulkan-flavoured
//! GLSL 450 that naga's GLSL front end accepts.
//!
//! It works on glsl-lang's syntax tree ([`scan`]) and splices edits into the
//! original text ([`edit`]), so every line of the result maps back to the line
//! the user wrote. What it rewrites, and why (see `naga-glsl.md`):
//!
//! - `#version` 1.10-4.20 to 450 (naga accepts only 440-460);
//! - `set = 0, binding = N` on every uniform block, the same N for a block
//!   name in both stages of a program;
//! - `location`s on every stage input and output, matched by name between the
//!   vertex outputs and the fragment inputs of a program (naga silently gives
//!   all of them location 0);
//! - I/O blocks flattened into separate located variables, because naga adds
//!   the members of an instance-named block to the global scope (`normal`
//!   then silently means `DataOut.normal`);
//! - loose uniforms of a stage gathered into one std140 block;
//! - uniform block members renamed where their name collides with another
//!   global (the same naga scoping bug);
//! - `attribute`, `varying`, `gl_FragColor`, `gl_FragData[i]`.

pub mod edit;
pub mod scan;

use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;

use serde::Serialize;

use crate::diag::{Diagnostic, Location};
use crate::source::{SourceFile, SourceMap};
use crate::types::GlslType;
use crate::Stage;
use edit::Editor;
pub use scan::{scan, Packing};
use scan::{Direction, Scanned, Use};

/// Switches of the port. Everything is on by default; turning a rewrite off
/// exists to show what naga does without it (regression tests).
#[derive(Debug, Clone, Copy)]
pub struct PortOptions {
    pub flatten_io_blocks: bool,
}

impl Default for PortOptions {
    fn default() -> Self {
        Self {
            flatten_io_blocks: true,
        }
    }
}

/// Bindings and varying locations shared by the stages of one program.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct LinkPlan {
    /// Uniform block name to binding (set 0).
    pub bindings: BTreeMap<String, u32>,
    /// Varying key (`Data.normal` for a block member, else the name) to location.
    pub locations: BTreeMap<String, u32>,
    /// Fragment input key to the vertex output key it reads (from the manifest).
    pub renames: BTreeMap<String, String>,
}

/// A uniform block of the ported shader: what the GL application fills.
#[derive(Debug, Clone, Serialize)]
pub struct PortedBlock {
    pub name: String,
    pub instance: Option<String>,
    pub binding: u32,
    /// True for the block the port made of a stage's loose uniforms.
    pub gathered: bool,
    pub packing: Packing,
    pub members: Vec<PortedMember>,
    pub location: Location,
}

#[derive(Debug, Clone, Serialize)]
pub struct PortedMember {
    /// Name as the user wrote it.
    pub name: String,
    /// Name in the ported GLSL (and so in naga's IR and the WGSL).
    pub internal: String,
    pub ty: GlslType,
    pub location: Location,
}

/// A stage input or output with its assigned location.
#[derive(Debug, Clone, Serialize)]
pub struct PortedVar {
    /// Matching key across stages: `Block.member` or the variable name.
    pub key: String,
    /// As written: `DataOut.normal` or `position`.
    pub name: String,
    /// Name in the ported GLSL.
    pub internal: String,
    pub ty: GlslType,
    pub location: u32,
    pub qualifiers: Vec<String>,
    pub source: Location,
}

/// One rewrite, for `translate --explain`.
#[derive(Debug, Clone, Serialize)]
pub struct Rewrite {
    pub line: usize,
    pub what: String,
}

#[derive(Debug, Clone)]
pub struct Ported {
    pub stage: Stage,
    pub source: SourceFile,
    /// The GLSL 450 handed to naga.
    pub text: String,
    pub map: SourceMap,
    pub rewrites: Vec<Rewrite>,
    pub blocks: Vec<PortedBlock>,
    pub inputs: Vec<PortedVar>,
    pub outputs: Vec<PortedVar>,
    pub warnings: Vec<Diagnostic>,
}

impl Ported {
    /// The original location of a byte range of the ported text.
    pub fn original_location(&self, range: Range<usize>) -> Location {
        Location::new(&self.source, self.map.range_to_original(range))
    }
}

/// Name of the block that gathers a stage's loose uniforms.
pub fn gathered_block_name(stage: Stage) -> &'static str {
    match stage {
        Stage::Vertex => "VertexUniforms",
        Stage::Fragment => "FragmentUniforms",
    }
}

/// Fixed-function built-ins removed from the core profile: there is nothing
/// to port them to, the application must supply them.
const LEGACY_BUILTINS: &[&str] = &[
    "gl_Vertex",
    "gl_Normal",
    "gl_Color",
    "gl_SecondaryColor",
    "gl_FogCoord",
    "gl_MultiTexCoord0",
    "gl_MultiTexCoord1",
    "gl_MultiTexCoord2",
    "gl_MultiTexCoord3",
    "gl_ModelViewMatrix",
    "gl_ProjectionMatrix",
    "gl_ModelViewProjectionMatrix",
    "gl_NormalMatrix",
    "gl_TextureMatrix",
    "gl_ModelViewMatrixInverse",
    "gl_ModelViewMatrixTranspose",
    "gl_ModelViewMatrixInverseTranspose",
    "gl_NormalScale",
    "gl_LightSource",
    "gl_LightModel",
    "gl_FrontMaterial",
    "gl_BackMaterial",
    "gl_FrontLightModelProduct",
    "gl_BackLightModelProduct",
    "gl_FrontLightProduct",
    "gl_BackLightProduct",
    "gl_TexCoord",
    "gl_FrontColor",
    "gl_BackColor",
    "gl_FrontSecondaryColor",
    "gl_BackSecondaryColor",
    "gl_FogFragCoord",
    "gl_ClipVertex",
    "gl_Fog",
    "ftransform",
];

/// A varying of one stage in declaration order, before locations are known.
struct Varying {
    key: String,
    explicit: Option<u32>,
    pos: usize,
}

/// The varyings a stage shares with the other stage: vertex outputs or
/// fragment inputs, in declaration order.
fn varyings(s: &Scanned, stage: Stage) -> Vec<Varying> {
    let dir = match stage {
        Stage::Vertex => Direction::Out,
        Stage::Fragment => Direction::In,
    };
    let mut out: Vec<Varying> = s
        .io_vars
        .iter()
        .filter(|v| v.direction == dir)
        .map(|v| Varying {
            key: v.name.clone(),
            explicit: v.location,
            pos: v.range.start,
        })
        .collect();
    for b in s.io_blocks.iter().filter(|b| b.direction == dir) {
        for m in &b.members {
            out.push(Varying {
                key: format!("{}.{}", b.name, m.name),
                explicit: None,
                pos: m.decl_range.start,
            });
        }
    }
    out.sort_by_key(|v| v.pos);
    out
}

/// Hands out the lowest numbers (locations, bindings) not already taken.
struct FreeNumbers {
    used: BTreeSet<u32>,
    next: u32,
}

impl FreeNumbers {
    fn new(taken: impl IntoIterator<Item = u32>) -> Self {
        Self {
            used: taken.into_iter().collect(),
            next: 0,
        }
    }

    fn take(&mut self) -> u32 {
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

fn block_names(s: &Scanned, stage: Stage) -> Vec<(String, Option<u32>)> {
    let mut names: Vec<(String, Option<u32>)> = s
        .uniform_blocks
        .iter()
        .map(|b| (b.name.clone(), b.binding))
        .collect();
    if !s.loose_uniforms.is_empty() {
        names.push((gathered_block_name(stage).to_string(), None));
    }
    names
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
    LinkPlan {
        bindings: assign_bindings(block_names(s, stage)),
        locations: assign_locations(&varyings(s, stage), &BTreeMap::new()),
        renames: BTreeMap::new(),
    }
}

/// The plan for a vertex and fragment shader linked into one program.
/// `renames` maps a fragment input key to the vertex output key it reads
/// (the manifest's `varyings`). Unmatched fragment inputs get fresh locations;
/// the stage-interface check reports them.
pub fn plan_program(vs: &Scanned, fs: &Scanned, renames: &BTreeMap<String, String>) -> LinkPlan {
    let bindings = assign_bindings(
        block_names(vs, Stage::Vertex)
            .into_iter()
            .chain(block_names(fs, Stage::Fragment)),
    );
    let mut locations = assign_locations(&varyings(vs, Stage::Vertex), &BTreeMap::new());
    let fs_vars = varyings(fs, Stage::Fragment);
    let fixed: BTreeMap<String, u32> = fs_vars
        .iter()
        .filter_map(|v| {
            let key = renames.get(&v.key).unwrap_or(&v.key);
            locations.get(key).map(|l| (v.key.clone(), *l))
        })
        .collect();
    for (k, l) in assign_locations(&fs_vars, &fixed) {
        locations.entry(k).or_insert(l);
    }
    LinkPlan {
        bindings,
        locations,
        renames: renames.clone(),
    }
}

/// Ports one scanned shader under a link plan.
pub fn port(
    src: &SourceFile,
    stage: Stage,
    s: &Scanned,
    plan: &LinkPlan,
    opts: PortOptions,
) -> Result<Ported, Vec<Diagnostic>> {
    let mut p = Porter {
        src,
        stage,
        s,
        plan,
        opts,
        ed: Editor::new(&src.text),
        rewrites: Vec::new(),
        errors: s.errors.clone(),
        blocks: Vec::new(),
        inputs: Vec::new(),
        outputs: Vec::new(),
        prelude: String::new(),
        taken: s.globals.clone(),
        widened: Vec::new(),
    };
    p.version();
    p.legacy_builtins();
    p.uniform_blocks();
    p.loose_uniforms();
    p.io_vars();
    p.io_blocks();
    p.frag_outputs();
    p.finish_widening();
    if !p.errors.is_empty() {
        return Err(p.errors);
    }
    if !p.prelude.is_empty() {
        let at = s.prelude_end;
        p.ed.insert(at, std::mem::take(&mut p.prelude), at);
    }
    let (text, map) = p.ed.apply().map_err(|at| {
        vec![Diagnostic::error(
            crate::diag::Code::PortInternal,
            "the port rewrote this text twice (a bug of shadercheck: please report it with this shader)",
            Location::new(src, at..at + 1),
        )]
    })?;
    let mut rewrites = p.rewrites;
    rewrites.sort_by_key(|r| r.line);
    let mut inputs = p.inputs;
    let mut outputs = p.outputs;
    inputs.sort_by_key(|v| v.location);
    outputs.sort_by_key(|v| v.location);
    Ok(Ported {
        stage,
        source: src.clone(),
        text,
        map,
        rewrites,
        blocks: p.blocks,
        inputs,
        outputs,
        warnings: s.warnings.clone(),
    })
}

/// Scans and ports a shader on its own.
pub fn port_standalone(
    src: &SourceFile,
    stage: Stage,
    opts: PortOptions,
) -> Result<Ported, Vec<Diagnostic>> {
    let s = scan(src, stage)?;
    let plan = plan_standalone(&s, stage);
    port(src, stage, &s, &plan, opts)
}

struct Porter<'a> {
    src: &'a SourceFile,
    stage: Stage,
    s: &'a Scanned,
    plan: &'a LinkPlan,
    opts: PortOptions,
    ed: Editor<'a>,
    rewrites: Vec<Rewrite>,
    errors: Vec<Diagnostic>,
    blocks: Vec<PortedBlock>,
    inputs: Vec<PortedVar>,
    outputs: Vec<PortedVar>,
    /// Declarations generated after `#version` (fragment outputs).
    prelude: String,
    /// Global names in use, so that generated names do not collide.
    taken: BTreeSet<String>,
    /// Fragment outputs widened from vec3 to vec4: (private name, output name).
    widened: Vec<(String, String)>,
}

impl Porter<'_> {
    fn loc(&self, range: Range<usize>) -> Location {
        Location::new(self.src, range)
    }

    fn log(&mut self, at: usize, what: impl Into<String>) {
        let (line, _) = self.src.line_col(at);
        self.rewrites.push(Rewrite {
            line,
            what: what.into(),
        });
    }

    /// A global name not used by the shader, based on `base`.
    fn fresh(&mut self, base: &str) -> String {
        let mut name = base.to_string();
        let mut n = 1;
        while self.taken.contains(&name) {
            name = format!("{base}{n}");
            n += 1;
        }
        self.taken.insert(name.clone());
        name
    }

    fn version(&mut self) {
        match &self.s.version {
            Some((440 | 450 | 460, _)) => {}
            Some((v, range)) => {
                self.ed.replace(range.clone(), "#version 450");
                self.log(
                    range.start,
                    format!("`#version {v}` -> `#version 450` (naga accepts 440-460 only)"),
                );
            }
            None => {
                self.ed.insert(0, "#version 450\n", 0);
                self.log(0, "added `#version 450` (the file declares no version)");
            }
        }
    }

    fn legacy_builtins(&mut self) {
        for u in &self.s.uses {
            if let Use::Var { name, range } = u {
                if LEGACY_BUILTINS.contains(&name.as_str()) {
                    self.errors.push(
                        Diagnostic::error(
                            crate::diag::Code::PortLegacyBuiltin,
                            format!("`{name}` is fixed-function state with no core-profile equivalent"),
                            self.loc(range.clone()),
                        )
                        .with_note("declare it yourself (a uniform block member or a vertex input) and have the application supply it"),
                    );
                }
            }
        }
    }

    fn binding(&self, block: &str) -> u32 {
        self.plan.bindings.get(block).copied().unwrap_or(0)
    }

    fn uniform_blocks(&mut self) {
        // Member names that naga would put in the global scope next to ours.
        let mut others: BTreeMap<&str, usize> = BTreeMap::new();
        for b in &self.s.uniform_blocks {
            for m in &b.members {
                *others.entry(m.name.as_str()).or_default() += 1;
            }
        }
        for b in &self.s.uniform_blocks {
            let binding = self.binding(&b.name);
            let qualifier = format!("layout(std140, set = 0, binding = {binding}) uniform");
            self.ed.replace(b.qualifier_range.clone(), qualifier);
            self.log(
                b.range.start,
                format!("uniform block `{}`: set = 0, binding = {binding}", b.name),
            );
            let mut members = Vec::new();
            for m in &b.members {
                let collides = b.instance.is_some()
                    && (self.s.globals.contains(&m.name) || others.get(m.name.as_str()) > Some(&1));
                let internal = if collides {
                    let new = self.fresh(&format!("{}_{}", b.name, m.name));
                    self.ed.replace(m.name_range.clone(), new.clone());
                    self.log(m.name_range.start, format!(
                        "member `{}.{}` renamed `{new}`: naga puts block members in the global scope, where `{}` would shadow or be shadowed by another global",
                        b.name, m.name, m.name
                    ));
                    self.rename_member_uses(
                        b.instance.as_deref().unwrap_or_default(),
                        &m.name,
                        &new,
                    );
                    new
                } else {
                    m.name.clone()
                };
                members.push(PortedMember {
                    name: m.name.clone(),
                    internal,
                    ty: m.ty.clone(),
                    location: self.loc(m.decl_range.clone()),
                });
            }
            self.blocks.push(PortedBlock {
                name: b.name.clone(),
                instance: b.instance.clone(),
                binding,
                gathered: false,
                packing: b.packing,
                members,
                location: self.loc(b.range.clone()),
            });
        }
    }

    fn rename_member_uses(&mut self, instance: &str, member: &str, new: &str) {
        for u in &self.s.uses {
            if let Use::Member {
                base,
                member: m,
                member_range,
                ..
            } = u
            {
                if base == instance && m == member {
                    self.ed.replace(member_range.clone(), new.to_string());
                }
            }
        }
    }

    fn loose_uniforms(&mut self) {
        let us = &self.s.loose_uniforms;
        let Some(first) = us.first() else { return };
        let name = gathered_block_name(self.stage);
        let binding = self.binding(name);
        let mut pieces = vec![(
            format!("layout(std140, set = 0, binding = {binding}) uniform {name} {{"),
            first.range.start,
        )];
        let mut members = Vec::new();
        for u in us {
            let m = scan::Member {
                name: u.name.clone(),
                ty: u.ty.clone(),
                name_range: u.name_range.clone(),
                decl_range: u.range.clone(),
                qualifiers: Vec::new(),
            };
            self.errors.extend(scan::std140_member_errors(self.src, &m));
            pieces.push((format!(" {} {};", u.ty, u.name), u.name_range.start));
            if u.has_initializer {
                self.errors.push(
                    Diagnostic::error(
                        crate::diag::Code::PortUnsupported,
                        format!("loose uniform `{}` has an initializer, which a uniform block cannot hold", u.name),
                        self.loc(u.range.clone()),
                    )
                    .with_note("remove it and have the application write the value"),
                );
            }
            members.push(PortedMember {
                name: u.name.clone(),
                internal: u.name.clone(),
                ty: u.ty.clone(),
                location: self.loc(u.range.clone()),
            });
        }
        pieces.push((" };".to_string(), first.range.start));
        self.ed.replace_pieces(first.range.clone(), pieces);
        let mut done = vec![first.range.clone()];
        for u in &us[1..] {
            if !done.contains(&u.range) {
                self.ed.replace(u.range.clone(), "");
                done.push(u.range.clone());
            }
        }
        for u in us {
            self.log(
                u.range.start,
                format!(
                    "loose uniform `{}` gathered into std140 block `{name}` (binding {binding})",
                    u.name
                ),
            );
        }
        self.blocks.push(PortedBlock {
            name: name.to_string(),
            instance: None,
            binding,
            gathered: true,
            packing: Packing::Std140,
            members,
            location: self.loc(first.range.clone()),
        });
    }

    fn is_varying(&self, dir: Direction) -> bool {
        matches!(
            (self.stage, dir),
            (Stage::Vertex, Direction::Out) | (Stage::Fragment, Direction::In)
        )
    }

    fn io_vars(&mut self) {
        // Non-varying I/O (vertex inputs, fragment outputs): declaration order.
        let mut own = FreeNumbers::new(
            self.s
                .io_vars
                .iter()
                .filter(|v| !self.is_varying(v.direction))
                .filter_map(|v| v.location),
        );
        let mut groups: BTreeMap<usize, Vec<&scan::IoVar>> = BTreeMap::new();
        for v in &self.s.io_vars {
            groups.entry(v.range.start).or_default().push(v);
        }
        for vars in groups.values() {
            let mut decls = Vec::new();
            for v in vars {
                let varying = self.is_varying(v.direction);
                let location = match (v.location, varying) {
                    (Some(l), _) => l,
                    (None, true) => self.plan.locations.get(&v.name).copied().unwrap_or(0),
                    (None, false) => own.take(),
                };
                let dir = if v.direction == Direction::In {
                    "in"
                } else {
                    "out"
                };
                let var = PortedVar {
                    key: v.name.clone(),
                    name: v.name.clone(),
                    internal: v.name.clone(),
                    ty: v.ty.clone(),
                    location,
                    qualifiers: v.qualifiers.clone(),
                    source: self.loc(v.range.clone()),
                };
                match v.direction {
                    Direction::In => self.inputs.push(var),
                    Direction::Out => self.outputs.push(var),
                }
                let why = match v.keyword.as_str() {
                    "attribute" | "varying" => format!("`{}` -> `{dir}`, ", v.keyword),
                    _ => String::new(),
                };
                if v.location.is_none() {
                    self.log(
                        v.range.start,
                        format!("{why}`{}`: location = {location}", v.name),
                    );
                } else if !why.is_empty() {
                    self.log(v.range.start, why.trim_end_matches(", ").to_string());
                }
                decls.push((v, location, dir));
            }
            let (v0, loc0, dir0) = decls[0];
            if decls.len() == 1 && self.widens(v0) {
                self.widen_output(v0, loc0);
            } else if decls.len() == 1 {
                let text = match v0.location {
                    Some(_) => dir0.to_string(),
                    None => format!("layout(location = {loc0}) {dir0}"),
                };
                self.ed.replace(v0.keyword_range.clone(), text);
            } else {
                // `in vec3 a, b;` needs one declaration per location.
                let pieces = decls
                    .iter()
                    .map(|(v, l, d)| {
                        let q = qualifier_prefix(&v.qualifiers);
                        (
                            format!("layout(location = {l}) {q}{d} {} {};", v.ty, v.name),
                            v.range.start,
                        )
                    })
                    .collect::<Vec<_>>()
                    .join_pieces(" ");
                self.ed.replace_pieces(v0.range.clone(), pieces);
            }
        }
    }

    fn io_blocks(&mut self) {
        for b in &self.s.io_blocks {
            let dir = if b.direction == Direction::In {
                "in"
            } else {
                "out"
            };
            if !self.opts.flatten_io_blocks {
                let first = b
                    .members
                    .first()
                    .and_then(|m| self.plan.locations.get(&format!("{}.{}", b.name, m.name)))
                    .copied()
                    .unwrap_or(0);
                self.ed.replace(
                    b.qualifier_range.clone(),
                    format!("layout(location = {first}) {dir}"),
                );
                self.log(
                    b.range.start,
                    format!(
                        "I/O block `{}` kept as a block (flattening off): location = {first}",
                        b.name
                    ),
                );
                continue;
            }
            let mut pieces = Vec::new();
            for m in &b.members {
                let key = format!("{}.{}", b.name, m.name);
                let location = self.plan.locations.get(&key).copied().unwrap_or(0);
                let internal = match &b.instance {
                    Some(_) => self.fresh(&format!("{}_{}", b.name, m.name)),
                    None => m.name.clone(),
                };
                let mut quals = b.qualifiers.clone();
                quals.extend(m.qualifiers.iter().cloned());
                let q = qualifier_prefix(&quals);
                pieces.push((
                    format!(
                        "layout(location = {location}) {q}{dir} {} {internal};",
                        m.ty
                    ),
                    m.decl_range.start,
                ));
                let shown = match &b.instance {
                    Some(i) => format!("{i}.{}", m.name),
                    None => m.name.clone(),
                };
                self.log(m.decl_range.start, format!(
                    "I/O block member `{shown}` flattened to `{dir} {internal}` at location {location} (naga mis-scopes block members)"
                ));
                if let Some(inst) = &b.instance {
                    for u in &self.s.uses {
                        if let Use::Member {
                            base,
                            member,
                            range,
                            ..
                        } = u
                        {
                            if base == inst && *member == m.name {
                                self.ed.replace(range.clone(), internal.clone());
                            }
                        }
                    }
                }
                let var = PortedVar {
                    key,
                    name: shown,
                    internal,
                    ty: m.ty.clone(),
                    location,
                    qualifiers: quals,
                    source: self.loc(m.decl_range.clone()),
                };
                match b.direction {
                    Direction::In => self.inputs.push(var),
                    Direction::Out => self.outputs.push(var),
                }
            }
            self.ed
                .replace_pieces(b.range.clone(), pieces.join_pieces("\n"));
        }
    }

    /// A `vec3` fragment output cannot feed an RGBA target in WebGPU (an
    /// output needs every component of its target's format, and wgpu may
    /// silently write nothing). The output becomes a private variable, and a
    /// new `main` (see [`Self::finish_widening`]) calls the user's and writes
    /// `vec4(value, 1.0)`: GL leaves alpha undefined here, 1.0 is what an RGB
    /// framebuffer shows.
    fn widens(&self, v: &scan::IoVar) -> bool {
        self.stage == Stage::Fragment
            && v.direction == Direction::Out
            && v.ty == GlslType::vector(crate::types::Scalar::Float, 3)
            && self.s.main_name.is_some()
    }

    fn widen_output(&mut self, v: &scan::IoVar, location: u32) {
        let wide = self.fresh(&format!("{}_rgba", v.name));
        self.ed
            .replace(v.range.clone(), format!("vec3 {};", v.name));
        self.prelude
            .push_str(&format!("\nlayout(location = {location}) out vec4 {wide};"));
        self.log(v.range.start, format!(
            "`out vec3 {}` widened to `out vec4 {wide}` (alpha 1.0) at location {location}: WebGPU needs every component of an RGBA target",
            v.name
        ));
        if let Some(o) = self.outputs.iter_mut().find(|o| o.name == v.name) {
            o.internal = wide.clone();
            o.ty = GlslType::vector(crate::types::Scalar::Float, 4);
        }
        self.widened.push((v.name.clone(), wide));
    }

    /// Renames the user's `main` and appends a `main` that calls it, then
    /// writes the widened outputs.
    fn finish_widening(&mut self) {
        let Some(main) = self.s.main_name.clone() else {
            return;
        };
        if self.widened.is_empty() {
            return;
        }
        let user_main = self.fresh("main_ported");
        self.ed.replace(main.clone(), user_main.clone());
        let mut epilogue = format!("\nvoid main() {{\n    {user_main}();\n");
        for (name, wide) in &self.widened {
            epilogue.push_str(&format!("    {wide} = vec4({name}, 1.0);\n"));
        }
        epilogue.push_str("}\n");
        self.ed.insert(self.s.end, epilogue, main.start);
    }

    /// `gl_FragColor` and `gl_FragData[i]` become declared outputs.
    fn frag_outputs(&mut self) {
        let mut declared: BTreeMap<u32, String> = BTreeMap::new();
        let mut covered: Vec<Range<usize>> = Vec::new();
        for u in &self.s.uses {
            let (index, range) = match u {
                Use::Var { name, range } if name == "gl_FragColor" => (0, range),
                Use::Indexed { name, index, range } if name == "gl_FragData" => {
                    covered.push(range.clone());
                    match index {
                        Some(i) => (*i, range),
                        None => {
                            self.errors.push(Diagnostic::error(
                                crate::diag::Code::PortUnsupported,
                                "`gl_FragData` indexed by a non-constant expression cannot be ported",
                                self.loc(range.clone()),
                            ));
                            continue;
                        }
                    }
                }
                _ => continue,
            };
            if self.stage != Stage::Fragment {
                continue;
            }
            let name = match declared.get(&index) {
                Some(n) => n.clone(),
                None => {
                    let n = self.fresh(if index == 0 { "fragColor" } else { "fragData" });
                    let n = if index == 0 { n } else { format!("{n}{index}") };
                    self.prelude
                        .push_str(&format!("\nlayout(location = {index}) out vec4 {n};"));
                    self.outputs.push(PortedVar {
                        key: n.clone(),
                        name: if index == 0 {
                            "gl_FragColor".into()
                        } else {
                            format!("gl_FragData[{index}]")
                        },
                        internal: n.clone(),
                        ty: GlslType::vector(crate::types::Scalar::Float, 4),
                        location: index,
                        qualifiers: Vec::new(),
                        source: self.loc(range.clone()),
                    });
                    self.log(
                        range.start,
                        format!(
                            "built-in output replaced by `layout(location = {index}) out vec4 {n}`"
                        ),
                    );
                    declared.insert(index, n.clone());
                    n
                }
            };
            self.ed.replace(range.clone(), name);
        }
        for u in &self.s.uses {
            if let Use::Var { name, range } = u {
                if name == "gl_FragData"
                    && !covered
                        .iter()
                        .any(|c| c.start <= range.start && range.end <= c.end)
                {
                    self.errors.push(Diagnostic::error(
                        crate::diag::Code::PortUnsupported,
                        "`gl_FragData` used without a constant index cannot be ported",
                        self.loc(range.clone()),
                    ));
                }
            }
        }
    }
}

fn qualifier_prefix(q: &[String]) -> String {
    q.iter().map(|w| format!("{w} ")).collect()
}

/// Joins generated pieces with a separator attributed to the following piece.
trait JoinPieces {
    fn join_pieces(self, sep: &str) -> Vec<(String, usize)>;
}

impl JoinPieces for Vec<(String, usize)> {
    fn join_pieces(self, sep: &str) -> Vec<(String, usize)> {
        let mut out = Vec::with_capacity(self.len());
        for (i, (text, origin)) in self.into_iter().enumerate() {
            let text = if i == 0 { text } else { format!("{sep}{text}") };
            out.push((text, origin));
        }
        out
    }
}
