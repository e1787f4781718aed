//! The rewrite passes of the port, each a method of [`Porter`] that splices
//! edits into the original text and logs what it did at the original line.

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

    fn uniform_blocks(&mut self) {
        // Member names that naga would put in the global scope next to ours.
        let mut others: BTreeMap<&str, usize> = BTreeMap::new();
        for b in &self.s.uniform_blocks {
            for m in &b.members {
                *others.entry(m.name.as_str()).or_default() += 1;
            }
        }
        for b in &self.s.uniform_blocks {
            let binding = self.binding(&b.name, b.qualifier_range.start);
            let qualifier = format!("layout(std140, set = 0, binding = {binding}) uniform");
            self.ed.replace(b.qualifier_range.clone(), qualifier);
            self.log(
                b.range.start,
                format!("uniform block `{}`: set = 0, binding = {binding}", b.name),
            );
            let mut members = Vec::new();
            let mut retyped: Vec<Range<usize>> = Vec::new();
            let pads = struct_pads(b.members.iter().map(|m| m.ty.clone()));
            for (m, pad) in b.members.iter().zip(pads) {
                if pad > 0 {
                    let names: Vec<String> = (0..pad)
                        .map(|k| self.fresh(&format!("shadercheck_pad{k}_")))
                        .collect();
                    let text: String = names.iter().map(|n| format!("float {n}; ")).collect();
                    self.ed.insert(m.decl_range.start, text, m.decl_range.start);
                    self.log(
                        m.decl_range.start,
                        format!(
                            "member `{}.{}`: {pad} padding float(s) before it, so naga places \
                            it where std140 does (naga does not round a struct's alignment \
                            to 16)",
                            b.name, m.name
                        ),
                    );
                }
                let boolean = uint_for_bool(&m.ty);
                let columns = two_row_columns(&m.ty);
                if let Some((uint, _)) = &boolean {
                    if !retyped.contains(&m.ty_range) {
                        self.ed.replace(m.ty_range.clone(), uint.clone());
                        retyped.push(m.ty_range.clone());
                    }
                    self.log(
                        m.decl_range.start,
                        format!(
                            "member `{}.{}`: `{}` stored as `{uint}` (std140 gives a bool 4 \
                            bytes; WGSL has no bool in a uniform buffer), each read compared \
                            with 0",
                            b.name, m.name, m.ty
                        ),
                    );
                }
                let collides = b.instance.is_some()
                    && (self.s.globals.contains(&m.name) || others.get(m.name.as_str()) > Some(&1));
                let internal = if collides {
                    let new = self.fresh(&format!("{}_{}", b.name, m.name));
                    self.ed.replace(m.name_range.clone(), new.clone());
                    self.log(
                        m.name_range.start,
                        format!(
                        "member `{}.{}` renamed `{new}`: naga puts block members in the global \
                            scope, where `{}` would shadow or be shadowed by another global",
                        b.name, m.name, m.name
                    ),
                    );
                    if boolean.is_none() && columns.is_none() {
                        self.rewrite_member_uses(
                            b.instance.as_deref().unwrap_or_default(),
                            &m.name,
                            &new,
                            false,
                        );
                    }
                    new
                } else {
                    m.name.clone()
                };
                if let Some((_, size)) = boolean {
                    self.rewrite_bool_reads(b.instance.as_deref(), &m.name, &internal, size);
                }
                if let Some(c) = columns {
                    let shared = b
                        .members
                        .iter()
                        .filter(|o| o.ty_range == m.ty_range)
                        .count();
                    self.columns_as_array(b, m, &internal, c, shared > 1);
                }
                if let GlslType::Array { element, .. } = &m.ty {
                    if let Some((padded, swizzle)) = scan::padded_element(element) {
                        let shared = b
                            .members
                            .iter()
                            .filter(|o| o.ty_range == m.ty_range)
                            .count();
                        self.pad_array(b, m, padded, swizzle, shared > 1);
                    }
                }
                members.push(PortedMember {
                    name: m.name.clone(),
                    internal,
                    ty: m.ty.clone(),
                    location: self.loc(m.decl_range.clone()),
                    default: None,
                });
            }
            self.blocks.push(PortedBlock {
                id: BlockId {
                    name: b.name.clone(),
                    instance: b.instance.clone(),
                    binding,
                    gathered: false,
                },
                packing: b.packing,
                members,
                location: self.loc(b.range.clone()),
            });
        }
    }

    /// A `float[N]` (`int`, `uint`, `vec2`...) member becomes `vec4[N]`, the
    /// bytes std140 gives it (16 per element), each element read through
    /// `.x` / `.xy`; a use of the whole array cannot be rewritten.
    fn pad_array(
        &mut self,
        b: &scan::UniformBlock,
        m: &scan::Member,
        padded: &str,
        swizzle: &str,
        shared: bool,
    ) {
        if shared {
            self.errors.push(Diagnostic::error(
                crate::diag::Code::PortUnsupported,
                format!(
                    "array member `{}` shares its type with another member: declare it on \
                    its own so it can be stored as `{padded}` elements",
                    m.name
                ),
                self.loc(m.decl_range.clone()),
            ));
            return;
        }
        // The type's base keyword (`float` of `float` or `float[4]`).
        let ty_text = &self.src.text[m.ty_range.clone()];
        let word = ty_text
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(ty_text.len());
        self.ed.replace(
            m.ty_range.start..m.ty_range.start + word,
            padded.to_string(),
        );
        self.log(
            m.decl_range.start,
            format!(
                "member `{}.{}`: `{}` stored as `{padded}` elements (std140's 16-byte \
                stride), each element read as `{swizzle}`",
                b.name, m.name, m.ty
            ),
        );
        self.pad_array_reads(b.instance.as_deref(), &m.name, padded, swizzle);
    }

    /// A `mat2` / `matCx2` member becomes `vec4 m[C]` (std140 pads each
    /// 2-row column to 16 bytes, which WGSL's `matCx2` cannot express), and
    /// every read rebuilds the matrix: `matCx2(m[0].xy, ...)`.
    fn columns_as_array(
        &mut self,
        b: &scan::UniformBlock,
        m: &scan::Member,
        internal: &str,
        columns: u32,
        shared: bool,
    ) {
        if shared {
            self.errors.push(Diagnostic::error(
                crate::diag::Code::PortUnsupported,
                format!(
                    "matrix member `{}` shares its type with another member: declare it on \
                    its own so its columns can be stored as `vec4`",
                    m.name
                ),
                self.loc(m.decl_range.clone()),
            ));
            return;
        }
        self.ed.replace(m.ty_range.clone(), "vec4");
        self.ed
            .insert(m.name_range.end, format!("[{columns}]"), m.name_range.end);
        self.log(
            m.decl_range.start,
            format!(
                "member `{}.{}`: `{}` stored as `vec4 {}[{columns}]` (std140's 16-byte \
                columns), each read rebuilt as `{}(...)`",
                b.name, m.name, m.ty, m.name, m.ty
            ),
        );
        self.rebuild_matrix_reads(
            b.instance.as_deref(),
            &m.name,
            internal,
            &m.ty.to_string(),
            columns,
        );
    }

    fn rebuild_matrix_reads(
        &mut self,
        instance: Option<&str>,
        name: &str,
        internal: &str,
        ty: &str,
        columns: u32,
    ) {
        let whole = |e: &str| {
            let cols: Vec<String> = (0..columns).map(|c| format!("{e}[{c}].xy")).collect();
            format!("{ty}({})", cols.join(", "))
        };
        let read = match instance {
            Some(i) => whole(&format!("{i}.{internal}")),
            None => whole(internal),
        };
        for range in self.member_reads(instance, name) {
            self.ed.replace(range, read.clone());
        }
    }

    /// Every element read of a padded array gets its swizzle; a use of the
    /// whole array is an error at its line.
    fn pad_array_reads(&mut self, instance: Option<&str>, name: &str, padded: &str, swizzle: &str) {
        let mut inserts = Vec::new();
        let mut indexed_starts = Vec::new();
        for u in &self.s.uses {
            match (u, instance) {
                (
                    Use::IndexedMember {
                        base,
                        member,
                        range,
                    },
                    Some(i),
                ) if base == i && member == name => {
                    inserts.push(range.end);
                    indexed_starts.push(range.start);
                }
                (Use::Indexed { name: n, range, .. }, None) if n == name => {
                    inserts.push(range.end);
                    indexed_starts.push(range.start);
                }
                _ => {}
            }
        }
        let whole: Vec<Range<usize>> = self
            .member_reads(instance, name)
            .into_iter()
            .filter(|r| !indexed_starts.contains(&r.start))
            .collect();
        for r in whole {
            self.errors.push(
                Diagnostic::error(
                    crate::diag::Code::PortUnsupported,
                    format!(
                        "`{name}` is used as a whole array; it is stored as `{padded}` elements, \
                        so only its elements can be read"
                    ),
                    self.loc(r),
                )
                .with_note("index it (`a[i]`) where it is read"),
            );
        }
        // A boolean element is the boolean again: `(b[i].x != 0u)`,
        // `notEqual(b[i].xy, uvec2(0u))`.
        let width = swizzle.len() - 1;
        let boolean = padded == "uvec4" && self.is_bool_array(instance, name);
        for (at, start) in inserts.into_iter().zip(indexed_starts) {
            if !boolean {
                self.ed.insert(at, swizzle.to_string(), at);
            } else if width == 1 {
                self.ed.insert(start, "(", start);
                self.ed.insert(at, format!("{swizzle} != 0u)"), at);
            } else {
                self.ed.insert(start, "notEqual(", start);
                self.ed
                    .insert(at, format!("{swizzle}, uvec{width}(0u))"), at);
            }
        }
    }

    /// Whether a uniform (a block member, or a loose uniform) is an array
    /// of `bool`/`bvecN`.
    fn is_bool_array(&self, instance: Option<&str>, name: &str) -> bool {
        let bool_array = |t: &GlslType| matches!(t, GlslType::Array { element, .. } if uint_for_bool(element).is_some());
        let in_block = self.s.uniform_blocks.iter().any(|b| {
            b.instance.as_deref() == instance
                && b.members
                    .iter()
                    .any(|m| m.name == name && bool_array(&m.ty))
        });
        let loose = instance.is_none()
            && self
                .s
                .loose_uniforms
                .iter()
                .any(|u| u.name == name && bool_array(&u.ty));
        in_block || loose
    }

    /// Every read of a boolean stored as `uint`: `instance.member` (or the
    /// bare name of an instance-less block's member) becomes the boolean
    /// again, `(x != 0u)` or `notEqual(x, uvecN(0u))`.
    fn rewrite_bool_reads(
        &mut self,
        instance: Option<&str>,
        member: &str,
        internal: &str,
        size: Option<u32>,
    ) {
        let read = |e: String| match size {
            None => format!("({e} != 0u)"),
            Some(n) => format!("notEqual({e}, uvec{n}(0u))"),
        };
        let text = match instance {
            Some(i) => read(format!("{i}.{internal}")),
            None => read(internal.to_string()),
        };
        for range in self.member_reads(instance, member) {
            self.ed.replace(range, text.clone());
        }
    }

    /// The ranges of every read of a uniform block member: `instance.member`,
    /// or the bare name of an instance-less block's member.
    fn member_reads(&self, instance: Option<&str>, member: &str) -> Vec<Range<usize>> {
        self.s
            .uses
            .iter()
            .filter_map(|u| match (u, instance) {
                (
                    Use::Member {
                        base,
                        member: m,
                        range,
                        ..
                    },
                    Some(i),
                ) if base == i && m == member => Some(range.clone()),
                (Use::Var { name, range }, None) if name == member => Some(range.clone()),
                _ => None,
            })
            .collect()
    }

    /// Rewrites every use `instance.member`: the member's name alone
    /// (`whole == false`: a renamed block member) or the whole expression
    /// (a flattened I/O block member, now a variable of its own).
    fn rewrite_member_uses(&mut self, instance: &str, member: &str, with: &str, whole: bool) {
        for u in &self.s.uses {
            if let Use::Member {
                base,
                member: m,
                range,
                member_range,
            } = u
            {
                if base == instance && m == member {
                    let at = if whole { range } else { member_range };
                    self.ed.replace(at.clone(), with.to_string());
                }
            }
        }
    }

    fn loose_uniforms(&mut self) {
        // A struct uniform of samplers only has nothing left to gather.
        let (us, emptied): (Vec<&scan::LooseUniform>, Vec<&scan::LooseUniform>) =
            self.s.loose_uniforms.iter().partition(|u| {
                !matches!(scan::without_samplers(&u.ty), GlslType::Struct { fields, .. } if fields.is_empty())
            });
        for u in &emptied {
            if !us.iter().any(|o| o.range == u.range) {
                self.ed.replace(u.range.clone(), "");
            }
        }
        let Some(first) = us.first().copied() else {
            return;
        };
        let name = gathered_block_name(self.stage);
        let binding = self.binding(name, first.range.start);
        let mut pieces = vec![(
            format!("layout(std140, set = 0, binding = {binding}) uniform {name} {{"),
            first.range.start,
        )];
        let mut members = Vec::new();
        let pads = struct_pads(us.iter().map(|u| scan::without_samplers(&u.ty)));
        for (u, pad) in us.iter().zip(pads) {
            // (A struct's samplers are textures of their own.)
            let held = scan::without_samplers(&u.ty);
            let m = scan::Member {
                name: u.name.clone(),
                ty: held.clone(),
                name_range: u.name_range.clone(),
                decl_range: u.range.clone(),
                ty_range: u.range.clone(),
                qualifiers: Vec::new(),
            };
            self.errors.extend(scan::std140_member_errors(self.src, &m));
            let padded = match &u.ty {
                GlslType::Array { element, len } => {
                    scan::padded_element(element).map(|(p, sw)| (p, sw, *len))
                }
                _ => None,
            };
            let stored = match (uint_for_bool(&u.ty), padded) {
                _ if two_row_columns(&u.ty).is_some() => {
                    let c = two_row_columns(&u.ty).unwrap_or(2);
                    self.rebuild_matrix_reads(None, &u.name, &u.name, &u.ty.to_string(), c);
                    format!("vec4 {}[{c}]", u.name)
                }
                (Some((uint, size)), _) => {
                    self.rewrite_bool_reads(None, &u.name, &u.name, size);
                    format!("{uint} {}", u.name)
                }
                (None, Some((p, swizzle, len))) => {
                    self.pad_array_reads(None, &u.name, p, swizzle);
                    let n = len.map_or(String::new(), |n| n.to_string());
                    format!("{p} {}[{n}]", u.name)
                }
                (None, None) => format!("{} {}", u.ty, u.name),
            };
            for k in 0..pad {
                let name = self.fresh(&format!("shadercheck_pad{k}_"));
                pieces.push((format!(" float {name};"), u.name_range.start));
            }
            pieces.push((format!(" {stored};"), u.name_range.start));
            let default = u.default.as_ref().and_then(|d| default_value(d, &held));
            if let Some(d) = &default {
                self.log(
                    u.range.start,
                    format!(
                        "loose uniform `{}`: its initializer ({} value(s)) is the value the \
                        block holds until the application writes one",
                        u.name,
                        d.len()
                    ),
                );
            }
            if u.has_initializer && default.is_none() {
                self.errors.push(
                    Diagnostic::error(
                        crate::diag::Code::PortUnsupported,
                        format!(
                            "loose uniform `{}` has an initializer, which a uniform block \
                            cannot hold",
                            u.name
                        ),
                        self.loc(u.range.clone()),
                    )
                    .with_note(
                        "only a constant initializer (literals and constructors of them) \
                        is kept as the uniform's value; remove it and have the application \
                        write the value",
                    ),
                );
            }
            members.push(PortedMember {
                name: u.name.clone(),
                internal: u.name.clone(),
                ty: held,
                location: self.loc(u.range.clone()),
                default,
            });
        }
        pieces.push((" };".to_string(), first.range.start));
        let at = self.gathered_block_position(&us);
        let mut done = vec![];
        if at == first.range.start {
            self.ed.replace_pieces(first.range.clone(), pieces);
            done.push(first.range.clone());
        } else {
            // (Each member keeps its own line in the source map.)
            let mut pieces = pieces;
            pieces.insert(0, ("\n".to_string(), first.range.start));
            self.ed.replace_pieces(at..at, pieces);
        }
        for u in &us {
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
            id: BlockId {
                name: name.to_string(),
                instance: None,
                binding,
                gathered: true,
            },
            packing: Packing::Std140,
            members,
            location: self.loc(first.range.clone()),
        });
    }

    /// Where the gathered block goes: at the first loose uniform, unless a
    /// member's struct type is declared after it (GLSL lets a struct follow
    /// the first uniform; a block member needs its type declared first),
    /// then right after the last such struct. A read of a gathered uniform
    /// before that point could not see the block: an error at the read.
    fn gathered_block_position(&mut self, us: &[&scan::LooseUniform]) -> usize {
        let first = us[0].range.start;
        let at = us
            .iter()
            .flat_map(|u| struct_names(&u.ty))
            .filter_map(|n| self.s.struct_fields.get(&n).map(|(decl, _)| decl.end))
            .fold(first, usize::max);
        if at == first {
            return at;
        }
        let names: BTreeSet<&str> = us.iter().map(|u| u.name.as_str()).collect();
        for u in &self.s.uses {
            let (name, range) = match u {
                Use::Var { name, range } => (name.as_str(), range),
                Use::Member { base, range, .. } => (base.as_str(), range),
                _ => continue,
            };
            if names.contains(name) && range.start < at {
                self.errors.push(Diagnostic::error(
                    crate::diag::Code::PortUnsupported,
                    format!(
                        "loose uniform `{name}` is read before the struct declarations its \
                        block needs: the gathered block cannot be placed before this read"
                    ),
                    self.loc(range.clone()),
                ));
                break;
            }
        }
        at
    }

    /// A struct that a uniform holds stores its `bool` fields as `uint`
    /// (std140's 4 bytes; naga's uniforms cannot hold a bool): the field's
    /// type changes in the declaration and each read `u.flag` /
    /// `u[i].flag` of a loose uniform becomes `(u.flag != 0u)`. The struct
    /// must serve only as the uniform's type: any other use of its name (a
    /// local, a parameter, a constructor) would read a `uint` as a `bool`,
    /// so it is refused at that use.
    fn struct_bools(&mut self) {
        let s = self.s;
        // The loose uniforms each global struct is the type of.
        let mut held: BTreeMap<&str, Vec<&scan::LooseUniform>> = BTreeMap::new();
        for u in &s.loose_uniforms {
            for n in struct_names(&u.ty) {
                if let Some((k, _)) = s.struct_fields.get_key_value(&n) {
                    held.entry(k.as_str()).or_default().push(u);
                }
            }
        }
        for (name, uniforms) in held {
            let (decl, fields) = &s.struct_fields[name];
            let bools: Vec<(&scan::Member, String, Option<u32>)> = fields
                .iter()
                .filter_map(|f| uint_for_bool(&f.ty).map(|(u, n)| (f, u, n)))
                .collect();
            if bools.is_empty() {
                continue;
            }
            let mut ok_ranges: Vec<Range<usize>> =
                uniforms.iter().map(|u| u.range.clone()).collect();
            ok_ranges.push(decl.clone());
            if let Some(at) = other_use(&self.src.text, name, &ok_ranges) {
                self.errors.push(
                    Diagnostic::error(
                        crate::diag::Code::PortUnsupported,
                        format!(
                            "struct `{name}` holds a `bool` and is the type of a uniform, which \
                        stores it as a `uint`: it cannot also serve here"
                        ),
                        self.loc(at..at + name.len()),
                    )
                    .with_note("declare a struct of its own for the uniform"),
                );
                continue;
            }
            let users: Vec<&str> = uniforms.iter().map(|u| u.name.as_str()).collect();
            for (f, uint, size) in bools {
                self.ed.replace(f.ty_range.clone(), uint.clone());
                self.log(
                    f.decl_range.start,
                    format!(
                        "struct `{name}`: `{}` stored as `{uint}` (a uniform holds it; std140 \
                        stores a bool in 4 bytes), each read compared with 0",
                        f.name
                    ),
                );
                let test = match size {
                    None => (String::from("("), String::from(" != 0u)")),
                    Some(n) => (String::from("notEqual("), format!(", uvec{n}(0u))")),
                };
                for u in &s.uses {
                    let (base, member, range) = match u {
                        Use::Member {
                            base,
                            member,
                            range,
                            ..
                        }
                        | Use::IndexedThenMember {
                            base,
                            member,
                            range,
                            ..
                        } => (base, member, range),
                        _ => continue,
                    };
                    if users.contains(&base.as_str()) && *member == f.name {
                        self.ed.insert(range.start, test.0.clone(), range.start);
                        self.ed.insert(range.end, test.1.clone(), range.end);
                    }
                }
            }
        }
    }

    /// Combined samplers become a texture and a sampler (naga's GLSL
    /// front end takes only Vulkan GLSL's separate ones), each use the
    /// combined constructor `sampler2D(tex, tex_sampler)`, which every
    /// texture function takes. An array becomes one pair per element
    /// (WGSL has no arrays of textures without `binding_array`), indexed
    /// by constants only.
    fn samplers(&mut self) {
        let s = self.s;
        // One replacement per declaration statement (`uniform sampler2D a, b;`).
        let mut decls: BTreeMap<usize, (Range<usize>, Pieces)> = BTreeMap::new();
        for d in &s.samplers {
            let mut pairs = Vec::new();
            for (i, element) in d.elements().iter().enumerate() {
                let base = match d.array {
                    Some(_) => format!("{}_{i}", d.name),
                    None => d.name.replace('.', "_"),
                };
                let texture = if d.array.is_some() || d.in_struct {
                    self.fresh(&base)
                } else {
                    base.clone()
                };
                let sampler = self.fresh(&format!("{base}_sampler"));
                let at = d.name_range.start;
                let tb = self.binding(&super::plan::texture_key(element), at);
                let sb = self.binding(&super::plan::sampler_key(element), at);
                let kind = if d.shadow { "samplerShadow" } else { "sampler" };
                pairs.push((
                    format!(
                        "layout(set = 0, binding = {tb}) uniform {} {texture}; \
                        layout(set = 0, binding = {sb}) uniform {kind} {sampler};",
                        d.texture
                    ),
                    at,
                ));
                self.log(
                    at,
                    format!(
                        "`{} {element}` split into `{} {texture}` (binding {tb}) and `{kind} \
                        {sampler}` (binding {sb})",
                        d.combined, d.texture
                    ),
                );
                self.textures.push(PortedTexture {
                    name: element.clone(),
                    texture: texture.clone(),
                    sampler: sampler.clone(),
                    ty: d.texture.clone(),
                    combined: d.combined.clone(),
                    shadow: d.shadow,
                    texture_binding: tb,
                    sampler_binding: sb,
                    unit: d.unit,
                    location: self.loc(d.range.clone()),
                });
            }
            if d.in_struct {
                // The struct uniform's own statement is the gathered
                // block's; its samplers are declared after `#version`.
                for (text, _) in pairs {
                    self.prelude.push('\n');
                    self.prelude.push_str(&text);
                }
                continue;
            }
            let entry = decls
                .entry(d.range.start)
                .or_insert_with(|| (d.range.clone(), Vec::new()));
            entry.1.extend(pairs.join_pieces(" "));
        }
        for (range, pieces) in decls.into_values() {
            self.ed.replace_pieces(range, pieces);
        }
        self.struct_sampler_members();
        self.sampler_uses();
    }

    /// A struct's sampler members leave its declaration (they are
    /// textures and samplers of their own); a struct of samplers only
    /// leaves its whole statement, as a comment.
    fn struct_sampler_members(&mut self) {
        for (name, (range, members)) in &self.s.struct_fields {
            let samplers: Vec<&scan::Member> = members
                .iter()
                .filter(|m| scan::sampler_of(&m.ty).is_some())
                .collect();
            if samplers.is_empty() {
                continue;
            }
            if samplers.len() == members.len() {
                self.ed.replace(
                    range.clone(),
                    format!(
                        "/* struct {name}: its samplers are textures and samplers of their own */"
                    ),
                );
            } else {
                let mut done: Vec<Range<usize>> = Vec::new();
                for m in &samplers {
                    if !done.contains(&m.decl_range) {
                        self.ed.replace(m.decl_range.clone(), "");
                        done.push(m.decl_range.clone());
                    }
                }
            }
            self.log(
                range.start,
                format!("struct `{name}`: its sampler members moved out (naga holds no sampler in a struct)"),
            );
        }
    }

    /// Every use of a combined sampler, as the combined constructor.
    fn sampler_uses(&mut self) {
        let by_name: BTreeMap<&str, &scan::SamplerDecl> = self
            .s
            .samplers
            .iter()
            .map(|d| (d.name.as_str(), d))
            .collect();
        let pair = |p: &Porter, element: &str| {
            p.textures
                .iter()
                .find(|t| t.name == element)
                .map(|t| format!("{}({}, {})", t.combined, t.texture, t.sampler))
        };
        let indexed: Vec<Range<usize>> = self
            .s
            .uses
            .iter()
            .filter_map(|u| match u {
                Use::Indexed { name, range, .. } if by_name.contains_key(name.as_str()) => {
                    Some(range.clone())
                }
                _ => None,
            })
            .collect();
        for u in &self.s.uses {
            match u {
                Use::Indexed { name, index, range } => {
                    let Some(d) = by_name.get(name.as_str()) else {
                        continue;
                    };
                    let element = index
                        .filter(|i| d.array.is_some_and(|n| *i < n))
                        .and_then(|i| pair(self, &format!("{name}[{i}]")));
                    if element.is_some() {
                        self.round_array_layer(d, range);
                    }
                    match element {
                        Some(with) => self.ed.replace(range.clone(), with),
                        None => self.errors.push(
                            Diagnostic::error(
                                crate::diag::Code::PortUnsupported,
                                format!(
                                    "sampler array `{name}` indexed by other than a constant \
                                    in range"
                                ),
                                self.loc(range.clone()),
                            )
                            .with_note(
                                "WGSL has no arrays of textures (without `binding_array`): \
                                the port splits the array into one texture per element, \
                                so each use needs a constant index",
                            ),
                        ),
                    }
                }
                Use::Member {
                    base,
                    member,
                    range,
                    ..
                } => {
                    let element = format!("{base}.{member}");
                    if !by_name.get(element.as_str()).is_some_and(|d| d.in_struct) {
                        continue;
                    }
                    if let Some(with) = pair(self, &element) {
                        self.ed.replace(range.clone(), with);
                    }
                }
                Use::Var { name, range } => {
                    let Some(d) = by_name.get(name.as_str()) else {
                        continue;
                    };
                    if indexed
                        .iter()
                        .any(|r| r.start <= range.start && range.end <= r.end)
                    {
                        continue;
                    }
                    if let Some(f) = self.filtered_integer_sampling(d, range) {
                        self.errors.push(
                            Diagnostic::error(
                                crate::diag::Code::PortUnsupported,
                                format!(
                                    "`{f}` of the integer texture `{name}`: WGSL samples \
                                    only float textures"
                                ),
                                self.loc(range.clone()),
                            )
                            .with_note(
                                "read it with `texelFetch` (GL samples integer textures \
                                with nearest filtering only)",
                            ),
                        );
                        continue;
                    }
                    self.round_array_layer(d, range);
                    match (d.array, pair(self, name)) {
                        (None, Some(with)) => self.ed.replace(range.clone(), with),
                        _ => self.errors.push(Diagnostic::error(
                            crate::diag::Code::PortUnsupported,
                            format!("sampler array `{name}` used whole: index it by a constant"),
                            self.loc(range.clone()),
                        )),
                    }
                }
                _ => {}
            }
        }
    }

    /// The sampling function (not `texelFetch`, `textureSize`) an integer
    /// sampler at `at` is the first argument of, if any.
    fn filtered_integer_sampling(
        &self,
        d: &scan::SamplerDecl,
        at: &Range<usize>,
    ) -> Option<String> {
        if !(d.texture.starts_with('i') || d.texture.starts_with('u')) {
            return None;
        }
        self.sampling_call(at).map(|(name, _)| name.to_string())
    }

    /// The sampling call (not `texelFetch`, `textureSize`) whose first
    /// argument is at `at`: its name and argument ranges.
    fn sampling_call(&self, at: &Range<usize>) -> Option<(&str, &[Range<usize>])> {
        self.s.uses.iter().find_map(|u| match u {
            Use::Call { name, args, .. } => {
                let first = args.first().is_some_and(|a| a == at);
                let lower = name.to_lowercase();
                let sampling = (lower.starts_with("texture") || lower.starts_with("shadow"))
                    && ![
                        "texturesize",
                        "texturequerylevels",
                        "texturesamples",
                        "texelfetch",
                    ]
                    .contains(&lower.as_str());
                (first && sampling).then_some((name.as_str(), args.as_slice()))
            }
            _ => None,
        })
    }

    /// GLSL picks an array texture's layer as `floor(layer + 0.5)` (GLSL
    /// 4.60 section 8.9); naga's `i32(layer)` truncates, so `0.7` would
    /// read layer 0 instead of 1. The coordinate is rounded first.
    fn round_array_layer(&mut self, d: &scan::SamplerDecl, at: &Range<usize>) {
        let Some(size_and_layer) = (match (d.texture.trim_start_matches(['i', 'u']), d.shadow) {
            ("texture1DArray", false) => Some((2, 'y')),
            ("texture1DArray", true) | ("texture2DArray", false) => {
                Some((3, if d.shadow { 'y' } else { 'z' }))
            }
            ("texture2DArray", true) | ("textureCubeArray", false) => {
                Some((4, if d.shadow { 'z' } else { 'w' }))
            }
            _ => None,
        }) else {
            return;
        };
        let Some(coord) = self
            .sampling_call(at)
            .and_then(|(_, args)| args.get(1).cloned())
        else {
            return;
        };
        let (n, c) = size_and_layer;
        let key = format!("shadercheck_layer{n}{c}");
        let helper = match self.helpers.get(&key) {
            Some(h) => h.clone(),
            None => {
                let h = self.fresh(&key);
                self.prelude.push_str(&format!(
                    "\nvec{n} {h}(vec{n} p) {{ p.{c} = floor(p.{c} + 0.5); return p; }}"
                ));
                self.helpers.insert(key, h.clone());
                h
            }
        };
        self.ed
            .insert(coord.start, format!("{helper}("), coord.start);
        self.ed.insert(coord.end, ")", coord.start);
        self.log(
            coord.start,
            format!(
                "array layer of `{}` rounded as GLSL does (naga truncates it)",
                d.name
            ),
        );
    }

    /// `isnan` and `isinf` become tests of the bits (`floatBitsToUint`):
    /// naga's WGSL writer has no `isnan`/`isinf` (WGSL has none), and a
    /// driver may fold a float comparison that assumes no NaN, never a
    /// bit test. The same results for every float, overloaded for `float`
    /// and `vec2`-`vec4` as the built-ins are.
    fn float_class_tests(&mut self) {
        for u in &self.s.uses {
            let Use::Call {
                name, name_range, ..
            } = u
            else {
                continue;
            };
            let (test, op, vop) = match name.as_str() {
                "isnan" => ("isnan", ">", "greaterThan"),
                "isinf" => ("isinf", "==", "equal"),
                _ => continue,
            };
            let key = format!("shadercheck_{test}");
            let helper = match self.helpers.get(&key) {
                Some(h) => h.clone(),
                None => {
                    let h = self.fresh(&key);
                    let mut defs = format!(
                        "\nbool {h}(float x) {{ return (floatBitsToUint(x) & 0x7fffffffu) {op} \
                         0x7f800000u; }}"
                    );
                    for n in 2..=4 {
                        defs.push_str(&format!(
                            "\nbvec{n} {h}(vec{n} x) {{ return {vop}(floatBitsToUint(x) & \
                             uvec{n}(0x7fffffffu), uvec{n}(0x7f800000u)); }}"
                        ));
                    }
                    self.prelude.push_str(&defs);
                    self.helpers.insert(key, h.clone());
                    h
                }
            };
            self.ed.replace(name_range.clone(), helper);
            self.log(
                name_range.start,
                format!("`{test}` -> a test of the float's bits (WGSL has no `{test}`)"),
            );
        }
    }

    /// `texture2D`, `textureCube`, `shadow2D`, ... (GLSL 1.x, removed from
    /// the core profile) become `texture`, `textureProj`, `textureLod`; a
    /// shadow function's `vec4` result is rebuilt from the core `float`
    /// (GL's default depth mode, luminance: `(r, r, r, 1)`).
    fn legacy_texture_functions(&mut self) {
        for u in &self.s.uses {
            let Use::Call {
                name,
                name_range,
                range,
                ..
            } = u
            else {
                continue;
            };
            let lower = name.to_lowercase();
            let Some((_, core, shadow)) = LEGACY_TEXTURE_FUNCTIONS
                .iter()
                .find(|(legacy, _, _)| *legacy == lower)
            else {
                continue;
            };
            if self.s.globals.contains(name.as_str()) {
                continue; // the shader's own function of that name
            }
            self.ed.replace(name_range.clone(), *core);
            if *shadow {
                self.ed.insert(range.start, "vec4(vec3(", range.start);
                self.ed.insert(range.end, "), 1.0)", range.start);
            }
            let what = if *shadow {
                format!("`{name}` -> `vec4(vec3({core}(...)), 1.0)` (its GLSL 1.x result)")
            } else {
                format!("`{name}` -> `{core}`")
            };
            self.log(range.start, what);
        }
    }

    /// Fixed-function built-ins into explicit declarations ([`fixed`]).
    fn fixed_function(&mut self) {
        // (Nothing to declare still checks the uses: a member GL's state
        // does not have is an error.)
        let mine = fixed::used(self.s, self.stage);
        let s = self.s;
        // Where a built-in is first read (`ftransform()` reads the
        // projection-model-view matrix and `gl_Vertex`).
        let first_use = |name: &str| -> usize {
            let names: Vec<&str> = match name {
                "gl_ModelViewMatrix" => fixed::MATRICES.iter().map(|(b, _, _)| *b).collect(),
                n => vec![n],
            };
            let via_ftransform = matches!(name, "gl_ModelViewMatrix" | "gl_Vertex");
            s.uses
                .iter()
                .filter_map(|u| match u {
                    Use::Var { name: n, range } if names.contains(&n.as_str()) => Some(range.start),
                    Use::Call { name: n, range, .. } if via_ftransform && n == "ftransform" => {
                        Some(range.start)
                    }
                    _ => None,
                })
                .min()
                .unwrap_or(s.prelude_end)
        };
        // Blocks: the ones this stage reads, with the program's members.
        let mut instance: BTreeMap<String, String> = BTreeMap::new();
        for block in mine.blocks.keys() {
            let read = self
                .plan
                .fixed
                .blocks
                .get(block)
                .cloned()
                .unwrap_or_default();
            let per_light = fixed::per_light(block);
            let inst = {
                let mut c = block.chars();
                let lower: String = c
                    .next()
                    .map(|f| f.to_ascii_lowercase().to_string() + c.as_str())
                    .unwrap_or_default();
                self.fresh(&lower)
            };
            let builtin = fixed::builtin_of(block);
            let at = first_use(builtin);
            let binding = self.binding(block, at);
            let mut decl =
                format!("\nlayout(std140, set = 0, binding = {binding}) uniform {block} {{");
            let mut members = Vec::new();
            for (m, t) in fixed::declared_members(block, &read) {
                let stored = match (per_light, t) {
                    (true, "float") => format!(" vec4 {m}[{}];", fixed::MAX_LIGHTS),
                    (true, t) => format!(" {t} {m}[{}];", fixed::MAX_LIGHTS),
                    (false, t) => format!(" {t} {m};"),
                };
                decl.push_str(&stored);
                members.push(PortedMember {
                    name: m.to_string(),
                    internal: m.to_string(),
                    ty: fixed::glsl_type(t, per_light),
                    location: self.loc(at..at + builtin.len()),
                    default: None,
                });
            }
            decl.push_str(&format!(" }} {inst};"));
            self.prelude.push_str(&decl);
            let what = if block == "FixedFunction" {
                "matrices".to_string()
            } else {
                format!("`{builtin}`")
            };
            self.log(
                at,
                format!(
                    "fixed-function {what} -> std140 block `{block}` (binding {binding}), \
                    the members the program reads"
                ),
            );
            self.blocks.push(PortedBlock {
                id: BlockId {
                    name: block.clone(),
                    instance: Some(inst.clone()),
                    binding,
                    gathered: false,
                },
                packing: Packing::Std140,
                members,
                location: self.loc(at..at + builtin.len()),
            });
            instance.insert(block.clone(), inst);
        }
        // Inputs and varyings.
        let mut internal: BTreeMap<String, String> = BTreeMap::new();
        let mut own = FreeNumbers::new(self.inputs.iter().map(|v| v.location));
        for a in &mine.attributes {
            let Some((_, base, ty)) = fixed::ATTRIBUTES.iter().find(|(b, _, _)| b == a) else {
                continue;
            };
            let name = self.fresh(base);
            let location = own.take();
            let at = first_use(a);
            self.prelude
                .push_str(&format!("\nlayout(location = {location}) in {ty} {name};"));
            self.log(
                at,
                format!("fixed-function `{a}` -> vertex input `{name}` (location {location})"),
            );
            self.inputs.push(PortedVar {
                key: a.clone(),
                name: a.clone(),
                internal: name.clone(),
                ty: fixed::glsl_type(ty, false),
                location,
                qualifiers: Vec::new(),
                source: self.loc(at..at + a.len()),
            });
            internal.insert(a.clone(), name);
        }
        for key in &mine.varyings {
            let name = self.fresh(&fixed::varying_internal(key));
            let at = first_use(if key.starts_with("gl_TexCoord") {
                "gl_TexCoord"
            } else if self.stage == Stage::Vertex {
                "gl_FrontColor"
            } else {
                "gl_Color"
            });
            let location = self.location(key, at);
            let (dir, written) = match self.stage {
                Stage::Vertex => ("out", key.clone()),
                Stage::Fragment if key == "gl_FrontColor" => ("in", "gl_Color".to_string()),
                Stage::Fragment => ("in", key.clone()),
            };
            self.prelude.push_str(&format!(
                "\nlayout(location = {location}) {dir} vec4 {name};"
            ));
            self.log(
                at,
                format!("fixed-function `{written}` -> `{dir} vec4 {name}` (location {location})"),
            );
            let var = PortedVar {
                key: key.clone(),
                name: written.clone(),
                internal: name.clone(),
                ty: fixed::glsl_type("vec4", false),
                location,
                qualifiers: Vec::new(),
                source: self.loc(at..at + 2),
            };
            if self.stage == Stage::Vertex && key == "gl_FrontColor" {
                // GL 2.1 (section 2.15.4, applying 2.14.6) clamps a vertex
                // shader's colours to [0, 1] before they are interpolated
                // (in 3.0 and later's compatibility profile, while
                // GL_CLAMP_VERTEX_COLOR is TRUE, as it starts).
                self.epilogue
                    .push(format!("{name} = clamp({name}, 0.0, 1.0);"));
                self.log(
                    at,
                    "`gl_FrontColor` clamped to [0, 1] after `main`, as GL clamps a vertex \
                     shader's colours"
                        .to_string(),
                );
            }
            match self.stage {
                Stage::Vertex => self.outputs.push(var),
                Stage::Fragment => self.inputs.push(var),
            }
            internal.insert(written, name);
        }
        self.fixed_uses(&instance, &internal);
    }

    /// Every use of a fixed-function built-in, as its declaration's name.
    fn fixed_uses(
        &mut self,
        instance: &BTreeMap<String, String>,
        internal: &BTreeMap<String, String>,
    ) {
        let s = self.s;
        let inner: Vec<Range<usize>> = s
            .uses
            .iter()
            .filter_map(|u| match u {
                Use::IndexedThenMember { base, range, .. }
                    if fixed::state_block(base).is_some_and(|b| b.per_light) =>
                {
                    Some(range.clone())
                }
                Use::Indexed { name, range, .. } if name == "gl_TexCoord" => Some(range.clone()),
                _ => None,
            })
            .collect();
        // The base name of an indexed use is rewritten with it; a name
        // inside its index is a use of its own.
        let inside = |r: &Range<usize>| inner.iter().any(|o| o.start == r.start);
        for u in &s.uses {
            match u {
                Use::Var { name, range } if !inside(range) => {
                    if let Some((_, m, _)) = fixed::MATRICES.iter().find(|(b, _, _)| b == name) {
                        if let Some(i) = instance.get("FixedFunction") {
                            self.ed.replace(range.clone(), format!("{i}.{m}"));
                        }
                    } else if let Some(sb) = fixed::state_block(name) {
                        match (sb.per_light, instance.get(sb.block)) {
                            (false, Some(i)) => self.ed.replace(range.clone(), i.clone()),
                            _ => self.errors.push(Diagnostic::error(
                                crate::diag::Code::PortLegacyBuiltin,
                                format!(
                                    "`{name}` read other than as `{name}[i].member` (or a member \
                                     it does not have)"
                                ),
                                self.loc(range.clone()),
                            )),
                        }
                    } else if let Some(n) = internal.get(name) {
                        self.ed.replace(range.clone(), n.clone());
                    }
                }
                Use::IndexedThenMember {
                    base,
                    member,
                    index_range,
                    range,
                } => {
                    let Some(sb) = fixed::state_block(base).filter(|b| b.per_light) else {
                        continue;
                    };
                    let Some((_, ty)) = sb.members.iter().find(|(m, _)| m == member) else {
                        self.errors.push(Diagnostic::error(
                            crate::diag::Code::PortLegacyBuiltin,
                            format!("`{base}[i]` has no member `{member}`"),
                            self.loc(range.clone()),
                        ));
                        continue;
                    };
                    let Some(i) = instance.get(sb.block) else {
                        continue;
                    };
                    // The index is copied, not re-typed, so that a rewrite
                    // inside it (another light's member) applies there.
                    let x = match (*ty, self.opts.fault) {
                        ("float", Some(PortFault::ShiftSplitElement)) => ".y",
                        ("float", _) => ".x",
                        _ => "",
                    };
                    self.ed.replace_with(
                        range.clone(),
                        vec![
                            Piece::Text(format!("{i}.{member}["), range.start),
                            Piece::Copy(index_range.clone()),
                            Piece::Text(format!("]{x}"), range.start),
                        ],
                    );
                }
                Use::Indexed { name, index, range } if name == "gl_TexCoord" => {
                    match index.and_then(|i| internal.get(&format!("gl_TexCoord[{i}]"))) {
                        Some(n) => self.ed.replace(range.clone(), n.clone()),
                        None => self.errors.push(Diagnostic::error(
                            crate::diag::Code::PortLegacyBuiltin,
                            format!(
                                "`gl_TexCoord` indexed by other than a constant up to {}",
                                fixed::MAX_TEXCOORD
                            ),
                            self.loc(range.clone()),
                        )),
                    }
                }
                Use::Call { name, range, .. } if name == "ftransform" => {
                    let (Some(ff), Some(v)) =
                        (instance.get("FixedFunction"), internal.get("gl_Vertex"))
                    else {
                        continue;
                    };
                    self.ed.replace(
                        range.clone(),
                        format!("({ff}.modelViewProjectionMatrix * {v})"),
                    );
                    self.log(
                        range.start,
                        "`ftransform()` -> the projection-model-view product",
                    );
                }
                _ => {}
            }
        }
    }

    fn is_varying(&self, dir: Direction) -> bool {
        dir == Direction::of_varyings(self.stage)
    }

    fn io_vars(&mut self) {
        // Non-varying I/O (vertex inputs, fragment outputs): declaration order.
        // (A matrix input takes a location per column.)
        let mut own = FreeNumbers::new(
            self.s
                .io_vars
                .iter()
                .filter(|v| !self.is_varying(v.direction))
                .filter_map(|v| v.location.map(|l| (l, columns_of(&v.ty).unwrap_or(1))))
                .flat_map(|(l, c)| l..l + c),
        );
        let mut groups: BTreeMap<usize, Vec<&scan::IoVar>> = BTreeMap::new();
        for v in &self.s.io_vars {
            groups.entry(v.range.start).or_default().push(v);
        }
        for vars in groups.values() {
            if let ([v], true) = (vars.as_slice(), vars.iter().any(|v| self.split_varying(v))) {
                let columns = self.piece_locations(&v.name, &v.ty, v.range.start);
                let m = SplitVarying {
                    key: v.name.clone(),
                    shown: v.name.clone(),
                    internal: v.name.clone(),
                    ty: v.ty.clone(),
                    dir: v.direction,
                    qualifiers: v.qualifiers.clone(),
                    at: v.range.start,
                };
                let text = self.split_pieces(&m, &columns);
                self.ed.replace(v.range.clone(), text);
                continue;
            }
            let mut decls = Vec::new();
            for v in vars {
                if self.split_varying(v) {
                    self.errors.push(Diagnostic::error(
                        crate::diag::Code::PortUnsupported,
                        format!(
                            "matrix or array varying `{}` declared with others in one \
                            statement: declare it on its own so its pieces can become varyings",
                            v.name
                        ),
                        self.loc(v.range.clone()),
                    ));
                    continue;
                }
                if self.is_varying(v.direction) {
                    self.unsplittable_varying(&v.name, &v.ty, v.range.clone());
                }
                let varying = self.is_varying(v.direction);
                let location = match (v.location, varying) {
                    (Some(l), _) => l,
                    (None, true) => self.location(&v.name, v.range.start),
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
            let matrix_input = self.stage == Stage::Vertex && v0.direction == Direction::In;
            if decls.len() == 1 && self.widens(v0) {
                self.widen_output(v0, loc0);
            } else if let (1, true, Some(c)) = (decls.len(), matrix_input, columns_of(&v0.ty)) {
                let more: Vec<u32> = (1..c)
                    .map(|k| match v0.location {
                        Some(l) => l + k,
                        None => own.take(),
                    })
                    .collect();
                self.matrix_input(v0, loc0, &more);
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
                let key = b.members.first().map(|m| format!("{}.{}", b.name, m.name));
                let first = match key {
                    Some(k) => self.location(&k, b.range.start),
                    None => 0,
                };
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
                let internal = match &b.instance {
                    Some(_) => self.fresh(&format!("{}_{}", b.name, m.name)),
                    None => m.name.clone(),
                };
                let mut quals = b.qualifiers.clone();
                quals.extend(m.qualifiers.iter().cloned());
                let shown = match &b.instance {
                    Some(i) => format!("{i}.{}", m.name),
                    None => m.name.clone(),
                };
                if plan::varying_pieces(&m.ty).is_some() {
                    let columns = self.piece_locations(&key, &m.ty, m.decl_range.start);
                    let mv = SplitVarying {
                        key,
                        shown,
                        internal: internal.clone(),
                        ty: m.ty.clone(),
                        dir: b.direction,
                        qualifiers: quals,
                        at: m.decl_range.start,
                    };
                    pieces.push((self.split_pieces(&mv, &columns), m.decl_range.start));
                    if let Some(inst) = &b.instance {
                        self.rewrite_member_uses(inst, &m.name, &internal, true);
                    }
                    continue;
                }
                self.unsplittable_varying(&shown, &m.ty, m.decl_range.clone());
                let location = self.location(&key, b.range.start);
                let q = qualifier_prefix(&quals);
                pieces.push((
                    format!(
                        "layout(location = {location}) {q}{dir} {} {internal};",
                        m.ty
                    ),
                    m.decl_range.start,
                ));
                self.log(
                    m.decl_range.start,
                    format!(
                        "I/O block member `{shown}` flattened to `{dir} {internal}` at location \
                        {location} (naga mis-scopes block members)"
                    ),
                );
                if let Some(inst) = &b.instance {
                    self.rewrite_member_uses(inst, &m.name, &internal, true);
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
        self.log(
            v.range.start,
            format!(
                "`out vec3 {}` widened to `out vec4 {wide}` (alpha 1.0) at location {location}: \
                WebGPU needs every component of an RGBA target",
                v.name
            ),
        );
        if let Some(o) = self.outputs.iter_mut().find(|o| o.name == v.name) {
            o.internal = wide.clone();
            o.ty = GlslType::vector(crate::types::Scalar::Float, 4);
        }
        self.epilogue
            .push(format!("{wide} = vec4({}, 1.0);", v.name));
    }

    /// A varying the port cannot split (an array of matrices or structs, an
    /// unsized array, a struct): naga would refuse it without a line.
    fn unsplittable_varying(&mut self, name: &str, ty: &GlslType, at: Range<usize>) {
        if !matches!(ty, GlslType::Array { .. } | GlslType::Struct { .. }) {
            return;
        }
        self.errors.push(
            Diagnostic::error(
                crate::diag::Code::PortUnsupported,
                format!(
                    "varying `{name}` of type `{ty}` cannot be ported: WGSL's stage \
                    interface holds only scalars and vectors"
                ),
                self.loc(at),
            )
            .with_note(
                "the port splits a matrix into its columns and a sized array of scalars or \
                vectors into its elements; declare this one's pieces as varyings of their own",
            ),
        );
    }

    /// A matrix or a sized array passed between the stages (`out mat3
    /// tbn;`, `varying vec3 l[2];`): WGSL's stage interface holds only
    /// scalars and vectors, so the port splits it.
    fn split_varying(&self, v: &scan::IoVar) -> bool {
        self.is_varying(v.direction) && plan::varying_pieces(&v.ty).is_some()
    }

    /// The planned location of each piece (column, element) of split
    /// varying `key`.
    fn piece_locations(&mut self, key: &str, ty: &GlslType, at: usize) -> Vec<u32> {
        let c = plan::varying_pieces(ty).map_or(1, |(n, _)| n);
        (0..c)
            .map(|i| self.location(&plan::piece_key(key, i), at))
            .collect()
    }

    /// The declarations of a split varying: one varying a piece (a column,
    /// an element) at `locations`; a vertex output keeps the whole as a
    /// private global the new `main` copies out piece by piece after the
    /// user's, a fragment input gets it rebuilt before. Records each piece
    /// as a ported variable, as the IR declares them.
    fn split_pieces(&mut self, m: &SplitVarying, locations: &[u32]) -> String {
        let SplitVarying {
            key,
            shown,
            internal,
            ty,
            dir,
            qualifiers,
            at,
        } = m;
        let (dir, at) = (*dir, *at);
        let Some((_, piece)) = plan::varying_pieces(ty) else {
            return String::new();
        };
        let (what, whole) = match ty {
            GlslType::Matrix { .. } => ("column", "matrix"),
            _ => ("element", "array"),
        };
        let names: Vec<String> = (0..locations.len())
            .map(|c| self.fresh(&format!("{internal}_{what}{c}")))
            .collect();
        let word = if dir == Direction::In { "in" } else { "out" };
        let q = qualifier_prefix(qualifiers);
        let mut text = String::new();
        for (c, (n, l)) in names.iter().zip(locations).enumerate() {
            text.push_str(&format!("layout(location = {l}) {q}{word} {piece} {n}; "));
            let var = PortedVar {
                key: plan::piece_key(key, c as u32),
                name: format!("{shown}[{c}]"),
                internal: n.clone(),
                ty: piece.clone(),
                location: *l,
                qualifiers: qualifiers.clone(),
                source: self.loc(at..at + 1),
            };
            match dir {
                Direction::In => {
                    self.inputs.push(var);
                }
                Direction::Out => {
                    self.outputs.push(var);
                    self.epilogue.push(format!("{n} = {internal}[{c}];"));
                }
            }
        }
        // (`vec3[2] l;`: the array type first, as GLSL allows since 1.20.)
        text.push_str(&format!("{ty} {internal};"));
        if dir == Direction::In {
            self.prologue
                .push(format!("{internal} = {ty}({});", names.join(", ")));
        }
        let list = locations
            .iter()
            .map(|l| l.to_string())
            .collect::<Vec<_>>()
            .join(", ");
        self.log(
            at,
            format!(
                "`{word} {ty} {shown}`: one `{piece}` varying a{} {what} (locations {list}), {} \
                (WGSL's stage interface holds only scalars and vectors)",
                if what == "element" { "n" } else { "" },
                if dir == Direction::In {
                    format!("the {whole} rebuilt at the start of `main`")
                } else {
                    format!("written from the {whole} at the end of `main`")
                }
            ),
        );
        text
    }

    /// A matrix vertex input (`in mat4 m;` at location L, a column a
    /// location): WGSL takes only scalars and vectors as stage inputs, so
    /// each column is an input of its own and `main` first rebuilds the
    /// matrix (a private global of the same name).
    fn matrix_input(&mut self, v: &scan::IoVar, first: u32, more: &[u32]) {
        let (GlslType::Matrix { rows, columns, .. }, Some(_)) = (&v.ty, self.s.main_name.as_ref())
        else {
            return;
        };
        let locations: Vec<u32> = std::iter::once(first).chain(more.iter().copied()).collect();
        let names: Vec<String> = (0..*columns)
            .map(|c| self.fresh(&format!("{}_column{c}", v.name)))
            .collect();
        let mut text = String::new();
        for (n, l) in names.iter().zip(&locations) {
            text.push_str(&format!("layout(location = {l}) in vec{rows} {n}; "));
        }
        text.push_str(&format!("{} {};", v.ty, v.name));
        self.ed.replace(v.range.clone(), text);
        self.prologue
            .push(format!("{} = {}({});", v.name, v.ty, names.join(", ")));
        self.log(
            v.range.start,
            format!(
                "`in {} {}`: one `vec{rows}` input a column (locations {}), the matrix \
                rebuilt at the start of `main` (WGSL has no matrix stage inputs)",
                v.ty,
                v.name,
                locations
                    .iter()
                    .map(|l| l.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        );
    }

    /// Renames the user's `main` and appends a `main` that rebuilds the
    /// matrix inputs, calls it, then writes the widened outputs and the
    /// pieces of split varyings.
    fn finish_widening(&mut self) {
        let Some(main) = self.s.main_name.clone() else {
            return;
        };
        if self.epilogue.is_empty() && self.prologue.is_empty() {
            return;
        }
        let user_main = self.fresh("main_ported");
        self.ed.replace(main.clone(), user_main.clone());
        let mut epilogue = "\nvoid main() {\n".to_string();
        for p in &self.prologue {
            epilogue.push_str(&format!("    {p}\n"));
        }
        epilogue.push_str(&format!("    {user_main}();\n"));
        for e in &self.epilogue {
            epilogue.push_str(&format!("    {e}\n"));
        }
        epilogue.push_str("}\n");
        self.ed.insert(self.s.end, epilogue, main.start);
    }

    /// `gl_FragColor` and `gl_FragData[i]` become declared outputs.
    /// A fragment shader writes its colours through `gl_FragColor`,
    /// through `gl_FragData`, or through outputs it declares: one of the
    /// three (GLSL 1.30 section 7.2; glslang refuses a mix). Mixed, the
    /// ported outputs would share location 0 and naga would say only that.
    fn mixed_outputs(&mut self) -> bool {
        if self.stage != Stage::Fragment {
            return false;
        }
        let first = |n: &str| {
            self.s.uses.iter().find_map(|u| match u {
                Use::Var { name, range } | Use::Indexed { name, range, .. } if name == n => {
                    Some(range.clone())
                }
                _ => None,
            })
        };
        let (color, data) = (first("gl_FragColor"), first("gl_FragData"));
        let user = self
            .s
            .io_vars
            .iter()
            .find(|v| v.direction == Direction::Out && !v.name.starts_with("gl_"));
        let clash = match (&color, &data, user) {
            (Some(c), Some(d), _) => Some((
                c.clone(),
                "`gl_FragColor` and `gl_FragData` are both written".to_string(),
                self.loc(d.clone()),
                "`gl_FragData` written here".to_string(),
            )),
            (Some(r), None, Some(v)) | (None, Some(r), Some(v)) => Some((
                r.clone(),
                format!(
                    "`{}` is written beside the declared output `{}`",
                    if color.is_some() {
                        "gl_FragColor"
                    } else {
                        "gl_FragData"
                    },
                    v.name
                ),
                self.loc(v.range.clone()),
                format!("`{}` declared here", v.name),
            )),
            _ => None,
        };
        let Some((at, msg, related, what)) = clash else {
            return false;
        };
        self.errors.push(
            Diagnostic::error(crate::diag::Code::PortSyntax, msg, self.loc(at))
                .with_related(related, what)
                .with_note(
                    "a fragment shader writes its colours through gl_FragColor, gl_FragData \
                    or outputs it declares: one of them (GLSL 1.30 section 7.2)",
                ),
        );
        true
    }

    fn frag_outputs(&mut self) {
        if self.mixed_outputs() {
            return;
        }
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
                                "`gl_FragData` indexed by a non-constant expression cannot be \
                                    ported",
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
