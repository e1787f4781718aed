//! The rewrite passes of the port, each a method of [`Porter`] that splices
//! edits into the original text and logs what it did at the original line.

mod fixed_state;
mod io;
mod nonuniform;
mod samplers;
mod uniforms;

use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;

use super::edit::{Editor, Piece};
use super::fixed;
use super::model::{
    gathered_block_name, BlockId, LinkPlan, PortFault, PortOptions, Ported, PortedBlock,
    PortedMember, PortedTexture, PortedVar, Rewrite,
};
use super::plan::{self, FreeNumbers};
use super::scan::{self, Direction, Packing, Scanned, Use};
use crate::diag::{Diagnostic, Location};
use crate::source::SourceFile;
use crate::types::{GlslType, Scalar};
use crate::Stage;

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
    "gl_MultiTexCoord4",
    "gl_MultiTexCoord5",
    "gl_MultiTexCoord6",
    "gl_MultiTexCoord7",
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

/// Generated text, each piece attributed to an original offset.
type Pieces = Vec<(String, usize)>;

/// GLSL 1.x texture functions by glsl-lang's (lowercased) name, their core
/// name, and whether the result was a `vec4` the core function returns as
/// a `float` (the shadow functions).
const LEGACY_TEXTURE_FUNCTIONS: &[(&str, &str, bool)] = &[
    ("texture1d", "texture", false),
    ("texture2d", "texture", false),
    ("texture3d", "texture", false),
    ("texturecube", "texture", false),
    ("texture1dproj", "textureProj", false),
    ("texture2dproj", "textureProj", false),
    ("texture3dproj", "textureProj", false),
    ("texture1dlod", "textureLod", false),
    ("texture2dlod", "textureLod", false),
    ("texture3dlod", "textureLod", false),
    ("texturecubelod", "textureLod", false),
    ("texture1dprojlod", "textureProjLod", false),
    ("texture2dprojlod", "textureProjLod", false),
    ("texture3dprojlod", "textureProjLod", false),
    ("shadow1d", "texture", true),
    ("shadow2d", "texture", true),
    ("shadow1dproj", "textureProj", true),
    ("shadow2dproj", "textureProj", true),
    ("shadow1dlod", "textureLod", true),
    ("shadow2dlod", "textureLod", true),
];

/// Ports one scanned shader under a link plan: every rewrite pass in turn.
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
        warnings: s.warnings.clone(),
        blocks: Vec::new(),
        textures: Vec::new(),
        inputs: Vec::new(),
        outputs: Vec::new(),
        prelude: String::new(),
        taken: s.globals.clone(),
        epilogue: Vec::new(),
        helpers: BTreeMap::new(),
        prologue: Vec::new(),
    };
    p.version();
    p.legacy_builtins();
    p.builtin_constants();
    p.vertex_indices();
    p.point_size();
    p.uniform_blocks();
    p.loose_uniforms();
    p.struct_bools();
    p.samplers();
    p.legacy_texture_functions();
    p.nonuniform_samples();
    p.float_class_tests();
    p.io_vars();
    p.fixed_function();
    p.io_blocks();
    p.frag_outputs();
    p.finish_widening();
    p.block_sizes();
    p.injected_fault();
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
            "the port rewrote this text twice (a bug of shadercheck: please report it with \
                this shader)",
            Location::new(src, at..at + 1),
        )]
    })?;
    let mut rewrites = p.rewrites;
    rewrites.sort_by(|a, b| (&a.file, a.line).cmp(&(&b.file, b.line)));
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
        textures: p.textures,
        inputs,
        outputs,
        warnings: p.warnings,
    })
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
    warnings: Vec<Diagnostic>,
    blocks: Vec<PortedBlock>,
    textures: Vec<PortedTexture>,
    inputs: Vec<PortedVar>,
    outputs: Vec<PortedVar>,
    /// Declarations generated after `#version` (fragment outputs).
    prelude: String,
    /// Global names in use, so that generated names do not collide.
    taken: BTreeSet<String>,
    /// Statements `main` runs after the user's (widened outputs, split
    /// varyings written a piece an output).
    epilogue: Vec<String>,
    /// Generated helper functions by what they do, with their names.
    helpers: BTreeMap<String, String>,
    /// Statements `main` runs before the user's (matrix inputs and split
    /// fragment inputs rebuilt).
    prologue: Vec<String>,
}

impl Porter<'_> {
    /// A uniform block must fit one WebGPU uniform binding.
    fn block_sizes(&mut self) {
        use crate::rules::{block_layout, Rules, MAX_UNIFORM_BLOCK};
        for b in &self.blocks {
            let size = block_layout(b.members.iter().map(|m| &m.ty), Rules::Std140).size;
            if size > MAX_UNIFORM_BLOCK {
                let bytes = if size == u32::MAX {
                    "more than 4 GiB".to_string()
                } else {
                    format!("{size} bytes")
                };
                self.errors.push(
                    Diagnostic::error(
                        crate::diag::Code::PortLayout,
                        format!(
                            "uniform block `{}` needs {bytes} (std140), more than the \
                            {MAX_UNIFORM_BLOCK} a WebGPU uniform buffer binding holds",
                            b.id.name
                        ),
                        b.location.clone(),
                    )
                    .with_note("WebGPU's maxUniformBufferBindingSize; split the block or use a storage buffer"),
                );
            }
        }
    }

    fn loc(&self, range: Range<usize>) -> Location {
        Location::new(self.src, range)
    }

    fn log(&mut self, at: usize, what: impl Into<String>) {
        // The line the user wrote (in an included file, that file's).
        let loc = self.loc(at..at + 1);
        let file = (loc.file != self.src.name()).then_some(loc.file);
        self.rewrites.push(Rewrite {
            line: loc.line.max(1),
            file,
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
                if fixed::supports(name, self.stage) {
                    continue;
                }
                if LEGACY_BUILTINS.contains(&name.as_str()) {
                    self.errors.push(
                        Diagnostic::error(
                            crate::diag::Code::PortLegacyBuiltin,
                            format!(
                                "`{name}` is fixed-function state with no core-profile \
                                equivalent, which the port does not rewrite"
                            ),
                            self.loc(range.clone()),
                        )
                        .with_note(
                            "the port rewrites the matrices (model-view, projection, their \
                            product, the normal matrix), the lights, the material and the \
                            light model, gl_Vertex, gl_Normal, gl_Color, gl_MultiTexCoord0-7, \
                            gl_FrontColor, gl_TexCoord[i] and ftransform(); declare this one \
                            yourself (a uniform block member or a vertex input) and have the \
                            application supply it",
                        ),
                    );
                }
            }
        }
    }

    /// GL's implementation limits (GLSL 1.20 section 7.4), which naga does
    /// not declare, as the values the port itself gives: 8 lights and
    /// texture coordinate sets (its arrays of them), 8 draw buffers and 16
    /// vertex attributes (WebGPU's limits, and Mesa's). Any other limit
    /// is an error naming it, not naga's "unknown variable".
    fn builtin_constants(&mut self) {
        const KNOWN: &[(&str, u32)] = &[
            ("gl_MaxLights", fixed::MAX_LIGHTS),
            ("gl_MaxTextureCoords", fixed::MAX_TEXCOORD + 1),
            ("gl_MaxDrawBuffers", 8),
            ("gl_MaxVertexAttribs", 16),
        ];
        for u in &self.s.uses {
            let Use::Var { name, range } = u else {
                continue;
            };
            if !name.starts_with("gl_Max") {
                continue;
            }
            match KNOWN.iter().find(|(n, _)| n == name) {
                Some((_, v)) => {
                    self.ed.replace(range.clone(), v.to_string());
                    self.log(range.start, format!("`{name}` -> `{v}`"));
                }
                None => self.errors.push(
                    Diagnostic::error(
                        crate::diag::Code::PortUnsupported,
                        format!(
                            "`{name}` is an implementation limit of OpenGL, which a WebGPU \
                            device does not define"
                        ),
                        self.loc(range.clone()),
                    )
                    .with_note(
                        "the port defines gl_MaxLights, gl_MaxTextureCoords, \
                        gl_MaxDrawBuffers and gl_MaxVertexAttribs; write the value the \
                        shader needs as a constant",
                    ),
                ),
            }
        }
    }

    /// `gl_PointSize = ...;` has no WGSL equivalent (WebGPU draws points a
    /// pixel wide): the assignment is dropped, with a warning at its line.
    /// A test's deliberate fault that is not part of another pass.
    fn injected_fault(&mut self) {
        if self.opts.fault != Some(PortFault::NegateCross) {
            return;
        }
        let first = self.s.uses.iter().find_map(|u| match u {
            Use::Call { name, range, .. } if name == "cross" => Some(range.start),
            _ => None,
        });
        if let Some(at) = first {
            self.ed.insert(at, "-", at);
        }
    }

    fn point_size(&mut self) {
        for u in &self.s.uses {
            let Use::Var { name, range } = u else {
                continue;
            };
            if name != "gl_PointSize" {
                continue;
            }
            let text = &self.src.text;
            let rest = &text[range.end..];
            let assigned =
                rest.trim_start().starts_with('=') && !rest.trim_start().starts_with("==");
            let end = rest.find(';').map(|i| range.end + i + 1);
            match (assigned, end) {
                (true, Some(end)) => {
                    self.ed.replace(
                        range.start..end,
                        "/* gl_PointSize: WebGPU draws points 1 pixel wide */",
                    );
                    let d = Diagnostic::warning(
                        crate::diag::Code::PortUnsupported,
                        "`gl_PointSize` has no WGSL equivalent: the assignment is dropped \
                        (WebGPU draws points 1 pixel wide)",
                        self.loc(range.clone()),
                    );
                    self.warnings.push(d);
                    self.log(
                        range.start,
                        "`gl_PointSize = ...;` dropped (no WGSL equivalent)",
                    );
                }
                _ => self.errors.push(Diagnostic::error(
                    crate::diag::Code::PortUnsupported,
                    "`gl_PointSize` read: WGSL has no point size",
                    self.loc(range.clone()),
                )),
            }
        }
    }

    /// `gl_VertexID` and `gl_InstanceID` are Vulkan GLSL's `gl_VertexIndex`
    /// and `gl_InstanceIndex` (which add the base vertex and instance; the
    /// draws here have none).
    fn vertex_indices(&mut self) {
        let mut logged = BTreeSet::new();
        for u in &self.s.uses {
            let Use::Var { name, range } = u else {
                continue;
            };
            let vulkan = match name.as_str() {
                "gl_VertexID" => "gl_VertexIndex",
                "gl_InstanceID" => "gl_InstanceIndex",
                _ => continue,
            };
            if self.stage != Stage::Vertex {
                continue;
            }
            self.ed.replace(range.clone(), vulkan);
            if logged.insert(name.clone()) {
                self.log(range.start, format!("`{name}` -> `{vulkan}` (Vulkan GLSL)"));
            }
        }
    }

    fn binding(&mut self, block: &str, at: usize) -> u32 {
        let found = self.plan.bindings.get(block).copied();
        self.planned("binding", block, found, at)
    }

    fn location(&mut self, key: &str, at: usize) -> u32 {
        let found = self.plan.locations.get(key).copied();
        self.planned("location", key, found, at)
    }

    /// A binding or location the link plan assigned. One it did not is a
    /// bug of the planner, an internal error: never location 0 for
    /// everything, the very naga bug the port exists to avoid.
    fn planned(&mut self, what: &str, key: &str, found: Option<u32>, at: usize) -> u32 {
        found.unwrap_or_else(|| {
            self.errors.push(Diagnostic::error(
                crate::diag::Code::PortInternal,
                format!(
                    "the link plan assigned no {what} to `{key}` (a bug of shadercheck: \
                    please report it with this shader)"
                ),
                self.loc(at..at + 1),
            ));
            0
        })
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

/// The 4-byte padding members to put before each member of a block so
/// that naga places a struct member where std140 does. naga's GLSL front
/// end rounds neither a struct's alignment nor its size up to 16 (std140's
/// rule 9 rounds both), so a struct of floats after a `vec3` would land
/// early; padding floats before it move naga's offset onto std140's.
fn struct_pads(types: impl Iterator<Item = GlslType>) -> Vec<u32> {
    use crate::rules::{layout_of, Rules};
    let round = |x: u32, a: u32| x.div_ceil(a.max(1)) * a.max(1);
    let (mut std_end, mut naga_end) = (0u32, 0u32);
    let mut after_struct = false;
    types
        .map(|t| {
            let l = layout_of(&t, Rules::Std140);
            let (naga_align, naga_size) = naga_layout(&t);
            let at = round(std_end, l.align);
            // (Right after a struct a padding float would itself break
            // WGSL's rule that the next member starts 16-aligned past it:
            // there the translation fails at its line, as naga reports.)
            let pad = if round(naga_end, naga_align) < at && !after_struct {
                (at - naga_end) / 4
            } else {
                0
            };
            std_end = at + l.size;
            naga_end = at + naga_size;
            after_struct = matches!(t, GlslType::Struct { .. });
            pad
        })
        .collect()
}

/// Alignment and size naga's GLSL front end gives a type in a std140
/// block: std140's, except that a struct keeps its members' largest
/// alignment and its unrounded size (arrays keep std140's 16-byte stride).
fn naga_layout(t: &GlslType) -> (u32, u32) {
    use crate::rules::{layout_of, Rules};
    match t {
        GlslType::Struct { fields, .. } => {
            let mut end = 0u32;
            let mut align = 1u32;
            for (_, f) in fields {
                let (a, s) = naga_layout(f);
                end = end.div_ceil(a) * a + s;
                align = align.max(a);
            }
            (align, end.div_ceil(align) * align)
        }
        t => {
            let l = layout_of(t, Rules::Std140);
            (l.align, l.size)
        }
    }
}

/// How a boolean uniform member is stored: `bool` as `uint`, `bvecN` as
/// `uvecN` (with N), the same 4 bytes per component std140 gives a bool.
fn uint_for_bool(t: &GlslType) -> Option<(String, Option<u32>)> {
    match t {
        GlslType::Scalar {
            scalar: Scalar::Bool,
        } => Some(("uint".into(), None)),
        GlslType::Vector {
            scalar: Scalar::Bool,
            size,
        } => Some((format!("uvec{size}"), Some(*size))),
        _ => None,
    }
}

/// An initializer's flat values for a type: as many as its components
/// (one value fills a vector, `vec3(1.0)`), else none.
fn default_value(values: &[f64], t: &GlslType) -> Option<Vec<f64>> {
    let n = match t {
        GlslType::Scalar { .. } | GlslType::Vector { .. } => t.components(),
        GlslType::Array {
            element,
            len: Some(len),
        } if matches!(**element, GlslType::Scalar { .. } | GlslType::Vector { .. }) => {
            element.components() * *len as usize
        }
        _ => return None,
    };
    match values.len() {
        l if l == n => Some(values.to_vec()),
        1 if matches!(t, GlslType::Vector { .. }) => Some(vec![values[0]; n]),
        _ => None,
    }
}

/// A varying to split into pieces (a matrix's columns, an array's
/// elements): a loose one or a flattened I/O block member.
struct SplitVarying {
    /// The link plan's key (`tbn`, `VS_OUT.TBN`).
    key: String,
    /// As the user reads it (`vs_out.TBN`).
    shown: String,
    /// The private global that holds the whole matrix or array.
    internal: String,
    ty: GlslType,
    dir: Direction,
    qualifiers: Vec<String>,
    at: usize,
}

/// The first use of identifier `name` in `text` outside `allowed` ranges
/// and comments.
fn other_use(text: &str, name: &str, allowed: &[Range<usize>]) -> Option<usize> {
    crate::preprocess::identifier_positions(text, name)
        .into_iter()
        .find(|at| !allowed.iter().any(|r| r.contains(at)))
}

/// The struct types a type names, at any depth of arrays.
fn struct_names(t: &GlslType) -> Vec<String> {
    match t {
        GlslType::Struct { name, .. } => vec![name.clone()],
        GlslType::Array { element, .. } => struct_names(element),
        _ => Vec::new(),
    }
}

/// The column count of a matrix type.
fn columns_of(t: &GlslType) -> Option<u32> {
    match t {
        GlslType::Matrix { columns, .. } => Some(*columns),
        _ => None,
    }
}

/// The column count of a `mat2` / `matCx2` of floats (2-row columns).
fn two_row_columns(t: &GlslType) -> Option<u32> {
    match t {
        GlslType::Matrix {
            scalar: Scalar::Float,
            columns,
            rows: 2,
        } => Some(*columns),
        _ => None,
    }
}
