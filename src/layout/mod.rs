//! Layout checks: std140 as the GL application writes it (our own rules,
//! [`rules`]) against what the translated shader reads (naga's IR and WGSL's
//! natural layout, from [`crate::reflect`]), across the two stages of a
//! program, across the corpus, and against glslang ([`glslang`], when
//! installed). Also the stage interface: every fragment input must be written
//! by a vertex output.

pub mod emit;
pub mod glslang;
pub mod rules;

use std::collections::BTreeMap;

use serde::Serialize;

use crate::diag::{Diagnostic, Location};
use crate::reflect::{BlockReflection, IrPlacement, ShaderReflection};
use crate::Stage;
use rules::{block_layout, Placed, Rules};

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
    pub name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instance: Option<String>,
    pub binding: u32,
    pub gathered: bool,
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

/// A fragment input and the vertex output that feeds it.
#[derive(Debug, Clone, Serialize)]
pub struct InterfaceRow {
    pub input: String,
    #[serde(rename = "type")]
    pub ty: String,
    pub location: u32,
    /// The vertex output it reads (`None`: nothing writes it).
    pub output: Option<String>,
    pub output_location: Option<u32>,
    pub ok: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct ProgramLayout {
    pub name: String,
    pub vertex: String,
    pub fragment: String,
    pub blocks: Vec<BlockTable>,
    pub interface: Vec<InterfaceRow>,
    /// Vertex outputs no fragment input reads.
    pub unused_outputs: Vec<String>,
    /// Whether glslang's reflection was compared (false: not installed, or it failed).
    pub glslang: bool,
    pub diagnostics: Vec<Diagnostic>,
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

/// The std140 table of one block of one shader, with its diagnostics.
pub fn block_table(
    shader: &ShaderReflection,
    b: &BlockReflection,
) -> (BlockTable, Vec<Diagnostic>) {
    let std = block_layout(b.members.iter().map(|m| &m.ty), Rules::Std140);
    let mut diags = Vec::new();
    let members = b
        .members
        .iter()
        .zip(&std.members)
        .map(|(m, s)| {
            let mut agrees = true;
            for (who, ir) in [("naga's IR", m.naga), ("WGSL", m.wgsl)] {
                let Some(ir) = ir else { continue };
                if let Some(d) = compare_member(&b.name, m.name.as_str(), &m.location, s, &ir, who)
                {
                    agrees = false;
                    diags.push(d);
                }
            }
            MemberRow {
                name: m.name.clone(),
                internal: (m.internal != m.name).then(|| m.internal.clone()),
                ty: m.ty.to_string(),
                line: m.location.line,
                std140: *s,
                naga: m.naga,
                wgsl: m.wgsl,
                glslang: None,
                agrees,
                glsl_type: m.ty.clone(),
            }
        })
        .collect();
    if let Some(w) = b.wgsl_size {
        if w > std.size {
            diags.push(
                Diagnostic::warning(
                    crate::diag::Code::LayoutBindingSize,
                    format!(
                        "block `{}`: a GL application allocates {} bytes (std140), but WGSL requires a binding of at least {w} bytes",
                        b.name, std.size
                    ),
                    // The padding goes after the last member.
                    b.members.last().map_or(b.location.clone(), |m| m.location.clone()),
                )
                .with_note(format!(
                    "allocate and bind {w} bytes: {} bytes of tail padding after the last member (WGSL rounds a struct's size up to its alignment)",
                    w - std.size
                )),
            );
        }
    }
    let table = BlockTable {
        name: b.name.clone(),
        instance: b.instance.clone(),
        binding: b.binding,
        gathered: b.gathered,
        stages: vec![shader.stage],
        declared: vec![format!("{}:{}", shader.file, b.location.line)],
        std140_size: std.size,
        wgsl_size: b.wgsl_size,
        naga_size: b.naga_size,
        glslang_size: None,
        members,
    };
    (table, diags)
}

/// A difference between std140 and one IR view of a member, as an error
/// that says which bytes go where.
fn compare_member(
    block: &str,
    name: &str,
    loc: &Location,
    s: &Placed,
    ir: &IrPlacement,
    who: &str,
) -> Option<Diagnostic> {
    let problem = if s.offset != ir.offset {
        format!(
            "`{block}.{name}`: the application writes it at offset {} (std140), {who} reads it at offset {}",
            s.offset, ir.offset
        )
    } else if s.layout.array_stride.is_some() && s.layout.array_stride != ir.array_stride {
        format!(
            "`{block}.{name}`: std140 array stride {}, {who} uses {}: every element after the first is read from the wrong place",
            s.layout.array_stride.unwrap_or(0),
            ir.array_stride.map_or("none".into(), |x| x.to_string())
        )
    } else if s.layout.matrix_stride.is_some() && s.layout.matrix_stride != ir.matrix_stride {
        format!(
            "`{block}.{name}`: std140 matrix column stride {}, {who} uses {}",
            s.layout.matrix_stride.unwrap_or(0),
            ir.matrix_stride.map_or("none".into(), |x| x.to_string())
        )
    } else {
        return None;
    };
    Some(Diagnostic::error(crate::diag::Code::LayoutMismatch, problem, loc.clone()).with_note(
        "std140 rounds structs and array elements up to 16 bytes (GL 4.6, 7.6.2.2, rules 4 and 9); declare the member so that both agree, e.g. `vec4` elements",
    ))
}

/// The same block name in both stages of a program must be the same block.
fn compare_stages(
    vs: &BlockTable,
    fs: &BlockTable,
    vs_loc: &Location,
    fs_loc: &Location,
) -> Option<Diagnostic> {
    let sig = |t: &BlockTable| {
        t.members
            .iter()
            .map(|m| (m.name.clone(), m.ty.clone(), m.std140.offset))
            .collect::<Vec<_>>()
    };
    let (a, b) = (sig(vs), sig(fs));
    if a == b {
        return None;
    }
    let first = a
        .iter()
        .zip(&b)
        .position(|(x, y)| x != y)
        .unwrap_or(a.len().min(b.len()));
    let describe = |s: &[(String, String, u32)]| {
        s.get(first).map_or("nothing".to_string(), |(n, t, o)| {
            format!("`{t} {n}` at offset {o}")
        })
    };
    Some(
        Diagnostic::error(
            crate::diag::Code::LayoutStageMismatch,
            format!(
                "block `{}` differs between the stages: member {} is {} in the vertex shader but {} in the fragment shader",
                vs.name,
                first,
                describe(&a),
                describe(&b)
            ),
            fs_loc.clone(),
        )
        .with_related(vs_loc.clone(), "the vertex shader's declaration"),
    )
}

/// Checks one program: its blocks, both stages against each other, and the
/// stage interface (`renames`: fragment input key to vertex output key).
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
            match by_name.get(&b.name) {
                Some((i, vs_loc)) if stage == Stage::Fragment => {
                    match compare_stages(&blocks[*i], &table, vs_loc, &b.location) {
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
                    by_name.insert(b.name.clone(), (blocks.len(), b.location.clone()));
                    blocks.push(table);
                }
            }
        }
    }
    let (interface, unused, idiags) = check_interface(vs, fs, renames);
    diags.extend(idiags);
    ProgramLayout {
        name: name.to_string(),
        vertex: vs.file.clone(),
        fragment: fs.file.clone(),
        blocks,
        interface,
        unused_outputs: unused,
        glslang: false,
        diagnostics: diags,
    }
}

/// Every fragment input must be written by a vertex output of the same name
/// (or the one the manifest maps it to) and type.
fn check_interface(
    vs: &ShaderReflection,
    fs: &ShaderReflection,
    renames: &BTreeMap<String, String>,
) -> (Vec<InterfaceRow>, Vec<String>, Vec<Diagnostic>) {
    let mut rows = Vec::new();
    let mut diags = Vec::new();
    let mut read = Vec::new();
    let written: Vec<String> = vs.outputs.iter().map(|o| o.name.clone()).collect();
    for input in &fs.inputs {
        let key = renames.get(&input.key).unwrap_or(&input.key);
        let output = vs.outputs.iter().find(|o| &o.key == key);
        let ok = match output {
            None => {
                let mut d = Diagnostic::error(
                    crate::diag::Code::InterfaceUnmatched,
                    format!(
                        "fragment input `{}` is not written by the vertex shader",
                        input.name
                    ),
                    input.source.clone(),
                )
                .with_related(
                    Location::file(vs.file.clone()),
                    format!(
                        "writes {}",
                        if written.is_empty() {
                            "no outputs".into()
                        } else {
                            written.join(", ")
                        }
                    ),
                );
                if let Some(guess) = guess_output(&input.key, vs) {
                    d = d.with_note(format!(
                        "if it reads `{}`, map it in the program's manifest entry: varyings = {{ {} = \"{}\" }}",
                        guess.name, input.key, guess.key
                    ));
                }
                diags.push(d);
                false
            }
            Some(o) => {
                read.push(o.key.clone());
                let mut ok = true;
                if o.ty != input.ty {
                    diags.push(
                        Diagnostic::error(
                            crate::diag::Code::InterfaceType,
                            format!("fragment input `{}` is `{}`, but the vertex output `{}` that feeds it is `{}`", input.name, input.ty, o.name, o.ty),
                            input.source.clone(),
                        )
                        .with_related(o.source.clone(), "the vertex output"),
                    );
                    ok = false;
                }
                if o.location != input.location {
                    diags.push(
                        Diagnostic::error(
                            crate::diag::Code::InterfaceLocation,
                            format!("fragment input `{}` is at location {}, the vertex output `{}` at {}", input.name, input.location, o.name, o.location),
                            input.source.clone(),
                        )
                        .with_related(o.source.clone(), "the vertex output"),
                    );
                    ok = false;
                }
                let interp = |q: &[String]| {
                    q.iter()
                        .find(|w| ["flat", "noperspective", "smooth"].contains(&w.as_str()))
                        .cloned()
                        .unwrap_or_else(|| "smooth".into())
                };
                if interp(&o.qualifiers) != interp(&input.qualifiers) {
                    diags.push(
                        Diagnostic::error(
                            crate::diag::Code::InterfaceInterpolation,
                            format!(
                                "fragment input `{}` is `{}`, the vertex output `{}` is `{}`",
                                input.name,
                                interp(&input.qualifiers),
                                o.name,
                                interp(&o.qualifiers)
                            ),
                            input.source.clone(),
                        )
                        .with_related(o.source.clone(), "the vertex output"),
                    );
                    ok = false;
                }
                ok
            }
        };
        rows.push(InterfaceRow {
            input: input.name.clone(),
            ty: input.ty.to_string(),
            location: input.location,
            output: output.map(|o| o.name.clone()),
            output_location: output.map(|o| o.location),
            ok,
        });
    }
    let mut unused = Vec::new();
    for o in &vs.outputs {
        if !read.contains(&o.key) {
            unused.push(o.name.clone());
            diags.push(Diagnostic::warning(
                crate::diag::Code::InterfaceUnused,
                format!(
                    "vertex output `{}` is not read by the fragment shader",
                    o.name
                ),
                o.source.clone(),
            ));
        }
    }
    (rows, unused, diags)
}

/// A vertex output whose member name is a prefix of the input's name
/// (`normalV` and `Data.normal`): the likely intended mapping.
fn guess_output<'a>(
    input_key: &str,
    vs: &'a ShaderReflection,
) -> Option<&'a crate::port::PortedVar> {
    vs.outputs.iter().find(|o| {
        let leaf = o.key.rsplit('.').next().unwrap_or(&o.key);
        input_key != o.key && input_key.starts_with(leaf)
    })
}

/// One block declaration of one shader, reduced to what a buffer must match.
#[derive(Debug, Clone, PartialEq)]
struct Declaration {
    file: String,
    location: Location,
    members: Vec<(String, String, u32, Location)>,
}

/// The same block name declared differently in different shaders of the
/// corpus. Where one declaration disagrees with all the others, it is named
/// as the outlier with the member where it starts to differ: that is the
/// porting hint a user needs.
pub fn check_corpus(shaders: &[&ShaderReflection]) -> Vec<Diagnostic> {
    let mut decls: BTreeMap<&str, Vec<Declaration>> = BTreeMap::new();
    for s in shaders {
        for b in &s.blocks {
            let std = block_layout(b.members.iter().map(|m| &m.ty), Rules::Std140);
            decls.entry(&b.name).or_default().push(Declaration {
                file: s.file.clone(),
                location: b.location.clone(),
                members: b
                    .members
                    .iter()
                    .zip(&std.members)
                    .map(|(m, p)| {
                        (
                            m.name.clone(),
                            m.ty.to_string(),
                            p.offset,
                            m.location.clone(),
                        )
                    })
                    .collect(),
            });
        }
    }
    let mut out = Vec::new();
    for (block, ds) in decls {
        out.extend(member_conflicts(block, &ds));
    }
    out
}

/// Declarations that agree on a member's (type, offset), with the member's place in each.
type Group<'a> = ((String, u32), Vec<(&'a Declaration, &'a Location)>);

/// For each member name declared by several shaders: do they agree on its
/// type and offset?
fn member_conflicts(block: &str, ds: &[Declaration]) -> Vec<Diagnostic> {
    let mut names: Vec<&str> = Vec::new();
    for d in ds {
        for (n, ..) in &d.members {
            if !names.contains(&n.as_str()) {
                names.push(n);
            }
        }
    }
    let mut out = Vec::new();
    // Members after the first conflict usually move as a consequence: report
    // the cause, list the consequences in a note.
    let mut consequences: Vec<String> = Vec::new();
    let mut cause: Option<Diagnostic> = None;
    for name in names {
        // (type, offset) -> declarations
        let mut groups: Vec<Group> = Vec::new();
        for d in ds {
            if let Some((_, t, o, loc)) = d.members.iter().find(|(n, ..)| n == name) {
                let key = (t.clone(), *o);
                match groups.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, g)) => g.push((d, loc)),
                    None => groups.push((key, vec![(d, loc)])),
                }
            }
        }
        if groups.len() < 2 {
            continue;
        }
        groups.sort_by_key(|(_, g)| std::cmp::Reverse(g.len()));
        let ((mt, mo), majority) = &groups[0];
        let describe = |t: &str, o: u32, g: &[(&Declaration, &Location)]| {
            let files: Vec<&str> = g.iter().map(|(d, _)| d.file.as_str()).collect();
            format!("`{t}` at offset {o} in {}", files.join(", "))
        };
        if cause.is_some() {
            let brief = |o: u32, g: &[(&Declaration, &Location)]| match g {
                [(d, _)] => format!("{o} in {}", d.file),
                _ => format!("{o} in {} shaders", g.len()),
            };
            let others: Vec<String> = groups[1..].iter().map(|((_, o), g)| brief(*o, g)).collect();
            consequences.push(format!(
                "`{name}` at offset {}, {}",
                brief(*mo, majority),
                others.join(", ")
            ));
            continue;
        }
        let ((ot, oo), minority) = &groups[groups.len() - 1];
        let (outlier, oloc) = minority[0];
        let lone = groups.len() == 2 && minority.len() == 1 && majority.len() >= 2;
        let message = if lone {
            format!(
                "`{block}.{name}` in {} disagrees with all {} other shaders that declare it: `{ot}` at offset {oo} there, `{mt}` at offset {mo} elsewhere",
                outlier.file,
                majority.len()
            )
        } else {
            let all: Vec<String> = groups
                .iter()
                .map(|((t, o), g)| describe(t, *o, g))
                .collect();
            format!(
                "`{block}.{name}` is laid out differently across the corpus: {}",
                all.join("; ")
            )
        };
        let mut d = Diagnostic::warning(crate::diag::Code::LayoutCorpus, message, oloc.clone())
            .with_related(majority[0].1.clone(), "the majority's declaration");
        if ds.iter().any(|d| {
            d.members.len() != ds[0].members.len()
                || d.members
                    .iter()
                    .zip(&ds[0].members)
                    .any(|(a, b)| a.0 != b.0)
        }) {
            let variants: Vec<String> = ds
                .iter()
                .map(|d| {
                    format!(
                        "{} {{ {} }}",
                        d.file,
                        d.members
                            .iter()
                            .map(|m| m.0.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })
                .collect();
            d = d.with_note(format!(
                "`{block}` has different members in different shaders: {}",
                variants.join("; ")
            ));
        }
        d = d.with_note("an application that fills one buffer for all of these shaders writes this member where some of them do not read it");
        cause = Some(d);
    }
    if let Some(mut d) = cause {
        if !consequences.is_empty() {
            d = d.with_note(format!(
                "members that move with it: {}",
                consequences.join("; ")
            ));
        }
        out.push(d);
    }
    out
}

/// Compares a program's tables with glslang's reflection: any difference in
/// a member offset or a block size is an error (one of us is wrong).
pub fn compare_with_glslang(p: &mut ProgramLayout, g: &glslang::GlslangReflection) {
    p.glslang = true;
    for b in &mut p.blocks {
        let name = if b.gathered {
            glslang::DEFAULT_BLOCK
        } else {
            b.name.as_str()
        };
        let Some(gb) = g.get(name) else {
            p.diagnostics.push(Diagnostic::error(
                crate::diag::Code::LayoutGlslang,
                format!("glslang does not reflect block `{}`", b.name),
                Location::file(p.vertex.clone()),
            ));
            continue;
        };
        b.glslang_size = Some(gb.size);
        if gb.size != b.std140_size {
            p.diagnostics.push(Diagnostic::error(
                crate::diag::Code::LayoutGlslang,
                format!(
                    "block `{}`: std140 size {} here, {} by glslang",
                    b.name, b.std140_size, gb.size
                ),
                Location::file(b.declared.join(", ")),
            ));
        }
        for m in &mut b.members {
            m.glslang = gb.members.get(&m.name).copied();
            if m.glslang != Some(m.std140.offset) {
                m.agrees = false;
                p.diagnostics.push(Diagnostic::error(
                    crate::diag::Code::LayoutGlslang,
                    format!(
                        "`{}.{}`: std140 offset {} here, {} by glslang",
                        b.name,
                        m.name,
                        m.std140.offset,
                        m.glslang.map_or("none".into(), |o| o.to_string())
                    ),
                    Location::file(b.declared.join(", ")),
                ));
            }
        }
    }
}
