//! `render`: a scene through the whole pipeline: its program is ported and
//! translated, its uniform blocks packed by member name, its mesh bound to
//! the vertex inputs by name, and the draw handed to the GPU runner.

pub mod gl;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::corpus::{Manifest, UniformSource};
use crate::diag::{Diagnostic, Location};
use crate::gpu::{self, Draw, Image, UniformBuffer, VertexStream};
use crate::pack;
use crate::port::PortOptions;
use crate::program::{self, ReadyProgram};
use crate::scene::values::SceneValues;
use crate::scene::{Mesh, Scene};
use crate::translate::ENTRY_POINT;

impl ReadyProgram {
    /// Every uniform block of both stages, packed (a block shared by the
    /// stages is one buffer at one binding).
    pub fn uniforms(
        &self,
        values: Option<&SceneValues>,
        overrides: &BTreeMap<String, UniformSource>,
    ) -> Result<Vec<UniformBuffer>, Vec<Diagnostic>> {
        let mut sources = self.sources.clone();
        sources.extend(overrides.clone());
        let mut out: Vec<UniformBuffer> = Vec::new();
        let mut errors = Vec::new();
        for b in self
            .vertex
            .reflection
            .blocks
            .iter()
            .chain(&self.fragment.reflection.blocks)
        {
            if out.iter().any(|u| u.binding == b.id.binding) {
                continue;
            }
            match pack::pack_block(b, &sources, values) {
                Ok(bytes) => out.push(UniformBuffer {
                    binding: b.id.binding,
                    bytes,
                }),
                Err(d) => errors.extend(d),
            }
        }
        if errors.is_empty() {
            Ok(out)
        } else {
            Err(errors)
        }
    }

    /// A scene's `uniforms` entries that name no member of either stage's
    /// blocks, each an error at its key in the scene file: a misspelt key
    /// would otherwise leave the member at its default with no word.
    /// A scene's uniform entries with a GLSL name alone (`"lightPos"`, a
    /// loose uniform or a member of a block without an instance name)
    /// given as each block member of that name (`FragmentUniforms.lightPos`,
    /// in every stage that has it); other entries as they are.
    pub fn member_names(
        &self,
        entries: BTreeMap<String, UniformSource>,
    ) -> BTreeMap<String, UniformSource> {
        let blocks = || {
            self.vertex
                .reflection
                .blocks
                .iter()
                .chain(&self.fragment.reflection.blocks)
        };
        let mut out = BTreeMap::new();
        for (name, source) in entries {
            let members: Vec<String> = if name.contains('.') {
                Vec::new()
            } else {
                blocks()
                    .flat_map(|b| b.members.iter().map(move |m| (b, m)))
                    .filter(|(_, m)| m.name == name)
                    .map(|(b, m)| format!("{}.{}", b.id.name, m.name))
                    .collect()
            };
            if members.is_empty() {
                out.insert(name, source);
                continue;
            }
            for m in members {
                // (An entry naming the member in full wins.)
                out.entry(m).or_insert_with(|| source.clone());
            }
        }
        out
    }

    pub fn unknown_uniforms(
        &self,
        overrides: &BTreeMap<String, UniformSource>,
        scene: &Path,
    ) -> Vec<Diagnostic> {
        let known: Vec<String> = self
            .vertex
            .reflection
            .blocks
            .iter()
            .chain(&self.fragment.reflection.blocks)
            .flat_map(|b| {
                b.members
                    .iter()
                    .map(|m| format!("{}.{}", b.id.name, m.name))
            })
            .collect();
        let src = crate::source::SourceFile::read(scene).ok();
        overrides
            .keys()
            .filter(|k| !known.contains(k))
            .map(|k| {
                let at = src
                    .as_ref()
                    .and_then(|s| {
                        s.text
                            .find(k.as_str())
                            .map(|i| Location::new(s, i..i + k.len()))
                    })
                    .unwrap_or_else(|| Location::file(scene.display().to_string()));
                let mut names = known.clone();
                names.sort_by_key(|n| !n.ends_with(k.rsplit('.').next().unwrap_or(k)));
                names.truncate(6);
                Diagnostic::error(
                    crate::diag::Code::PackUnknownMember,
                    format!("scene uniform `{k}` names no member of the program's uniform blocks"),
                    at,
                )
                .with_note(if names.is_empty() {
                    "the program has no uniform block".to_string()
                } else {
                    format!(
                        "keys are `Block.member` or a uniform's GLSL name, such as {}",
                        names.join(", ")
                    )
                })
            })
            .collect()
    }

    /// Vertex streams for a mesh, bound by the vertex inputs' names.
    pub fn streams(&self, mesh: &Mesh) -> Result<Vec<VertexStream>, Vec<Diagnostic>> {
        let mut out = Vec::new();
        let mut errors = Vec::new();
        for input in &self.vertex.reflection.inputs {
            let attr = self
                .attributes
                .get(&input.name)
                .cloned()
                .unwrap_or_else(|| input.name.clone());
            let Some(format) = vertex_format(&input.ty) else {
                errors.push(Diagnostic::error(
                    crate::diag::Code::RenderAttribute,
                    format!(
                        "vertex input `{}` of type `{}` cannot be fed from a mesh",
                        input.name, input.ty
                    ),
                    input.source.clone(),
                ));
                continue;
            };
            let comps = (format.size() / 4) as usize;
            let data = match crate::scene::attributes::values(mesh, &attr) {
                Ok(d) => d,
                Err(e) => {
                    let mut d = Diagnostic::error(
                        crate::diag::Code::RenderAttribute,
                        format!(
                            "vertex input `{}` reads mesh attribute `{attr}`: {e}",
                            input.name
                        ),
                        input.source.clone(),
                    );
                    if attr == input.name {
                        d = d.with_note("map it in the manifest's `[attributes]`");
                    }
                    errors.push(d);
                    continue;
                }
            };
            out.push(VertexStream {
                location: input.location,
                format,
                data: stream_bytes(format, &data, comps),
            });
        }
        if errors.is_empty() {
            Ok(out)
        } else {
            Err(errors)
        }
    }
}

/// The bytes of a vertex stream in its format: floats for float inputs,
/// integers (truncated toward zero, as a cast) for `ivec`/`uvec` inputs,
/// never float bits read as integers; `comps` components of each value.
pub fn stream_bytes(format: wgpu::VertexFormat, data: &[[f64; 4]], comps: usize) -> Vec<u8> {
    use wgpu::VertexFormat as F;
    let values = data.iter().flat_map(|v| v.iter().copied().take(comps));
    match format {
        F::Sint32 | F::Sint32x2 | F::Sint32x3 | F::Sint32x4 => {
            values.flat_map(|x| (x as i32).to_le_bytes()).collect()
        }
        F::Uint32 | F::Uint32x2 | F::Uint32x3 | F::Uint32x4 => {
            values.flat_map(|x| (x as u32).to_le_bytes()).collect()
        }
        _ => values.flat_map(|x| (x as f32).to_le_bytes()).collect(),
    }
}

/// The vertex format of a GLSL vertex input type.
pub fn vertex_format(t: &crate::types::GlslType) -> Option<wgpu::VertexFormat> {
    use crate::types::{GlslType as G, Scalar as S};
    use wgpu::VertexFormat as F;
    Some(match t {
        G::Scalar { scalar: S::Float } => F::Float32,
        G::Vector {
            scalar: S::Float,
            size: 2,
        } => F::Float32x2,
        G::Vector {
            scalar: S::Float,
            size: 3,
        } => F::Float32x3,
        G::Vector {
            scalar: S::Float,
            size: 4,
        } => F::Float32x4,
        G::Scalar { scalar: S::Int } => F::Sint32,
        G::Vector {
            scalar: S::Int,
            size: 2,
        } => F::Sint32x2,
        G::Vector {
            scalar: S::Int,
            size: 3,
        } => F::Sint32x3,
        G::Vector {
            scalar: S::Int,
            size: 4,
        } => F::Sint32x4,
        G::Scalar { scalar: S::Uint } => F::Uint32,
        G::Vector {
            scalar: S::Uint,
            size: 2,
        } => F::Uint32x2,
        G::Vector {
            scalar: S::Uint,
            size: 3,
        } => F::Uint32x3,
        G::Vector {
            scalar: S::Uint,
            size: 4,
        } => F::Uint32x4,
        _ => return None,
    })
}

/// A scene with everything it needs to be drawn.
pub struct PreparedScene {
    pub scene: Scene,
    pub path: PathBuf,
    pub program: ReadyProgram,
    pub mesh: Mesh,
    pub values: SceneValues,
    pub draw: Draw,
}

/// The manifest a scene names (relative to the scene file), or the one
/// beside or above it ([`Manifest::locate`]), wherever the command runs.
pub fn scene_manifest(scene: &Scene, path: &Path) -> PathBuf {
    match &scene.manifest {
        Some(m) => path.parent().unwrap_or(Path::new(".")).join(m),
        None => Manifest::locate(path)
            .unwrap_or_else(|| PathBuf::from("glsl").join(crate::corpus::MANIFEST_NAME)),
    }
}

/// Deliberate faults, for tests that show `check` catches them.
#[derive(Debug, Clone, Default)]
pub struct Faults {
    pub port: PortOptions,
    /// Moves the bytes of one member (`Block.member`) by this many bytes
    /// after packing: a layout fault.
    pub misplace: Option<(String, i64)>,
    /// The host hands the device the upper 3x3 of `view_model` as the
    /// normal matrix, not its inverse transpose: a fault of the host's
    /// quantities, which the reference derives for itself.
    pub uninverted_normal_matrix: bool,
    /// A fault of the program generated for a fixed-function scene, which
    /// GL's own pipeline, drawn from the scene's state, does not share.
    pub fixed_function: Option<FfFault>,
}

/// A fault of a fixed-function scene's generated program.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FfFault {
    /// The program leaves out the scene's last light.
    DropLastLight,
    /// The fog's density (or linear scale) is handed over scaled by this.
    ScaleFog(f64),
}

/// The name a program's pipeline is cached under: its own, and a digest
/// of the GLSL handed to naga, so that a program ported otherwise (a
/// test's fault) never reuses another port's pipeline.
fn pipeline_name(program: &ReadyProgram) -> String {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    program.vertex.ported.text.hash(&mut h);
    program.fragment.ported.text.hash(&mut h);
    format!(
        "program|{}|{}|{:016x}",
        program.dir.display(),
        program.spec.name,
        h.finish()
    )
}

pub fn prepare(path: &Path) -> Result<PreparedScene, Vec<Diagnostic>> {
    prepare_with(path, &Faults::default())
}

pub fn prepare_with(path: &Path, faults: &Faults) -> Result<PreparedScene, Vec<Diagnostic>> {
    prepare_as(path, faults, None)
}

/// Prepares a scene with another program of its manifest than the one it
/// names (a variant of it: `check --program`).
pub fn prepare_as(
    path: &Path,
    faults: &Faults,
    program: Option<&str>,
) -> Result<PreparedScene, Vec<Diagnostic>> {
    let mut scene = Scene::load(path).map_err(|d| vec![d])?;
    let program = match scene.fixed_function.clone() {
        Some(state) => fixed_program(&mut scene, &state, path, faults, program)?,
        None => manifest_program(&mut scene, path, faults, program)?,
    };
    finish_prepare(scene, path, faults, program)
}

/// The program generated for a fixed-function scene's state, its own
/// uniforms' values put among the scene's.
/// `program` may name the übershader instead (`check --program
/// ubershader`).
fn fixed_program(
    scene: &mut Scene,
    state: &crate::scene::fixed::FixedFunction,
    path: &Path,
    faults: &Faults,
    program: Option<&str>,
) -> Result<ReadyProgram, Vec<Diagnostic>> {
    use crate::corpus::UniformSource;
    use crate::program::fixed::{self, UBERSHADER};
    let mut key = fixed::key(state, scene, path).map_err(|d| vec![d])?;
    let at = || Location::file(path.display().to_string());
    match program {
        None => {}
        Some(UBERSHADER) => {
            let dir = path.parent().unwrap_or(Path::new("."));
            let uber = fixed::ubershader(&key, dir, faults.port.clone()).map_err(|why| {
                vec![Diagnostic::error(
                    crate::diag::Code::InputProgram,
                    format!("program: the übershader does not draw {why}"),
                    at(),
                )]
            })?;
            let own = fixed::uber_uniforms(state, scene);
            scene.uniforms.extend(own);
            return uber.into_ready();
        }
        Some(other) => {
            return Err(vec![Diagnostic::error(
                crate::diag::Code::InputProgram,
                format!(
                    "program: a fixed-function scene draws its generated program or                      `{UBERSHADER}`, not `{other}`"
                ),
                at(),
            )])
        }
    }
    if faults.fixed_function == Some(FfFault::DropLastLight) {
        if let Some(l) = key.lighting.as_mut() {
            l.lights.pop();
        }
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let ff = fixed::program(state, key, dir, faults.port.clone());
    let mut own = fixed::uniforms(state);
    if let Some(FfFault::ScaleFog(by)) = faults.fixed_function {
        for name in ["ffFogScale", "ffFogDensity"] {
            if let Some(UniformSource::Number(x)) = own.get_mut(name) {
                *x *= by;
            }
        }
    }
    scene.uniforms.extend(own);
    ff.program.into_ready()
}

/// The program a scene names in its manifest (or `program`, a variant).
fn manifest_program(
    scene: &mut Scene,
    path: &Path,
    faults: &Faults,
    program: Option<&str>,
) -> Result<ReadyProgram, Vec<Diagnostic>> {
    let manifest = Manifest::load(&scene_manifest(scene, path)).map_err(|d| vec![d])?;
    if let Some(p) = program.filter(|p| manifest.program(p).is_none()) {
        let at = scene_manifest(scene, path);
        return Err(vec![program::unknown_program(
            &manifest,
            &at,
            p,
            crate::diag::Code::InputProgram,
            Location::file(at.display().to_string()),
        )]);
    }
    let name = program.unwrap_or(scene.program.get_ref());
    if manifest.program(name).is_none() {
        let src = crate::source::SourceFile::read(path).map_err(|e| {
            vec![Diagnostic::error(
                crate::diag::Code::SceneIo,
                e,
                Location::file(path.display().to_string()),
            )]
        })?;
        return Err(vec![program::unknown_program(
            &manifest,
            &scene_manifest(scene, path),
            name,
            crate::diag::Code::SceneProgram,
            Location::new(&src, scene.program.span()),
        )]);
    }
    program::ready_program(&manifest, name, faults.port.clone())
}

fn finish_prepare(
    mut scene: Scene,
    path: &Path,
    faults: &Faults,
    program: ReadyProgram,
) -> Result<PreparedScene, Vec<Diagnostic>> {
    scene.uniforms = program.member_names(std::mem::take(&mut scene.uniforms));
    let mut values = SceneValues::of(&scene);
    if faults.uninverted_normal_matrix {
        values.matrices.normal = glam::DMat3::from_mat4(values.matrices.view_model);
    }
    let in_scene = |d: Vec<Diagnostic>| -> Vec<Diagnostic> {
        d.into_iter()
            .map(|d| d.with_note(format!("while packing scene {}", path.display())))
            .collect()
    };
    let unknown = program.unknown_uniforms(&scene.uniforms, path);
    if !unknown.is_empty() {
        return Err(unknown);
    }
    let mut uniforms = program
        .uniforms(Some(&values), &scene.uniforms)
        .map_err(in_scene)?;
    if let Some((member, by)) = &faults.misplace {
        misplace(&program, &mut uniforms, member, *by);
    }
    let mesh = scene
        .mesh
        .build(path.parent().unwrap_or(Path::new(".")))
        .map_err(|e| {
            vec![Diagnostic::error(
                crate::diag::Code::SceneMesh,
                e,
                Location::file(path.display().to_string()),
            )]
        })?;
    let streams = program.streams(&mesh).map_err(in_scene)?;
    let textures = bind_textures(&program, &scene, path)?;
    let draw = Draw {
        vertex: program.vertex.translation.module.clone(),
        fragment: program.fragment.translation.module.clone(),
        streams,
        vertex_count: mesh.positions.len() as u32,
        indices: Some(mesh.indices.clone()),
        uniforms,
        textures,
        topology: wgpu::PrimitiveTopology::TriangleList,
        width: scene.width(),
        height: scene.height(),
        clear: scene.image.background,
        point_viewports: Vec::new(),
        depth_test: true,
        read_depth: false,
        entry_points: [ENTRY_POINT.to_string(), ENTRY_POINT.to_string()],
        pipeline: Some(pipeline_name(&program)),
        channels: 4,
    };
    Ok(PreparedScene {
        scene,
        path: path.to_path_buf(),
        program,
        mesh,
        values,
        draw,
    })
}

/// The scene's textures at the bindings of the program's samplers: each
/// sampler needs one, and each texture names a sampler the program has.
fn bind_textures(
    program: &ReadyProgram,
    scene: &Scene,
    path: &Path,
) -> Result<Vec<crate::gpu::DrawTexture>, Vec<Diagnostic>> {
    let at = || Location::file(path.display().to_string());
    let err = |msg: String| Diagnostic::error(crate::diag::Code::SceneTexture, msg, at());
    let mut seen: Vec<&str> = Vec::new();
    let mut out = Vec::new();
    let mut errors = Vec::new();
    let samplers = program
        .vertex
        .reflection
        .textures
        .iter()
        .chain(&program.fragment.reflection.textures)
        .map(|t| &t.ported);
    for t in samplers {
        if seen.contains(&t.name.as_str()) {
            continue;
        }
        seen.push(&t.name);
        if t.ty != "texture2D" || t.shadow {
            errors.push(
                Diagnostic::error(
                    crate::diag::Code::SceneTexture,
                    format!(
                        "`{} {}`: `render` and `check` bind 2D colour textures only",
                        t.combined, t.name
                    ),
                    t.location.clone(),
                )
                .with_note("translate and layout handle every sampler type"),
            );
            continue;
        }
        match scene.textures.iter().find(|s| s.sampler == t.name) {
            Some(spec) => match spec.image(path) {
                Ok(image) => out.push(crate::gpu::DrawTexture {
                    texture_binding: t.texture_binding,
                    sampler_binding: t.sampler_binding,
                    image,
                    shape: Default::default(),
                }),
                Err(d) => errors.push(d),
            },
            None => errors.push(err(format!(
                "the program samples `{}`, but the scene binds no `[[texture]]` to it",
                t.name
            ))),
        }
    }
    for s in &scene.textures {
        if !seen.contains(&s.sampler.as_str()) {
            let names = if seen.is_empty() {
                "none".to_string()
            } else {
                seen.join(", ")
            };
            errors.push(err(format!(
                "`[[texture]]` binds `{}`, which program `{}` does not sample (it samples: {names})",
                s.sampler, program.spec.name
            )));
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// Moves a member's bytes within its block (a deliberate layout fault).
fn misplace(program: &ReadyProgram, uniforms: &mut [UniformBuffer], member: &str, by: i64) {
    let blocks = program
        .vertex
        .reflection
        .blocks
        .iter()
        .chain(&program.fragment.reflection.blocks);
    misplace_member(blocks, uniforms, member, by);
}

/// Moves the bytes of `member` (`Block.member`) of one of `blocks` by `by`
/// bytes within its packed buffer: a deliberate layout fault.
pub(crate) fn misplace_member<'a>(
    blocks: impl Iterator<Item = &'a crate::reflect::BlockReflection>,
    uniforms: &mut [UniformBuffer],
    member: &str,
    by: i64,
) {
    for b in blocks {
        let Some(m) = b
            .members
            .iter()
            .find(|m| format!("{}.{}", b.id.name, m.name) == member)
        else {
            continue;
        };
        let (Some(ir), Some(buf)) = (
            m.naga,
            uniforms.iter_mut().find(|u| u.binding == b.id.binding),
        ) else {
            continue;
        };
        let size = crate::rules::layout_of(&m.ty, crate::rules::Rules::Std140).size as usize;
        let from = ir.offset as usize;
        let to = (from as i64 + by).clamp(0, (buf.bytes.len() - size) as i64) as usize;
        let bytes = buf.bytes[from..from + size].to_vec();
        buf.bytes[from..from + size].fill(0);
        buf.bytes[to..to + size].copy_from_slice(&bytes);
        return;
    }
}

/// Renders a prepared scene.
pub fn render(gpu: &gpu::Gpu, p: &PreparedScene) -> Result<Image, gpu::GpuError> {
    gpu.render(&p.draw)
}

/// A PNG as a GL window shows the frame: RGB, opaque (the default
/// framebuffer does not display alpha, and an image viewer would blend a
/// shader's `alpha = intensity * diffuse.a` with its own background), values
/// clamped to [0, 1]; NaN and infinities in magenta. The shader's alpha is
/// kept in the float output ([`pfm_alpha_bytes`]).
pub fn png_bytes(img: &Image) -> Vec<u8> {
    let mut rgb = Vec::with_capacity(img.pixels.len() * 3);
    for p in &img.pixels {
        if p.iter().any(|c| !c.is_finite()) {
            rgb.extend([255, 0, 255]);
        } else {
            rgb.extend(
                p[..3]
                    .iter()
                    .map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8),
            );
        }
    }
    crate::compare::png(img.width, img.height, &rgb)
}

/// The alpha channel as a greyscale Portable FloatMap (`Pf`), beside the
/// RGB one: PFM holds at most three channels.
pub fn pfm_alpha_bytes(img: &Image) -> Vec<u8> {
    let mut out = format!("Pf\n{} {}\n-1.0\n", img.width, img.height).into_bytes();
    for y in (0..img.height).rev() {
        for x in 0..img.width {
            out.extend(img.at(x, y)[3].to_le_bytes());
        }
    }
    out
}

/// The path of the alpha file beside an RGB PFM: `out.pfm` -> `out.alpha.pfm`.
pub fn alpha_path(rgb: &Path) -> PathBuf {
    let stem = rgb
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    rgb.with_file_name(format!("{stem}.alpha.pfm"))
}

/// The float data as a Portable FloatMap (RGB, little-endian, rows bottom to top).
pub fn pfm_bytes(img: &Image) -> Vec<u8> {
    let mut out = format!("PF\n{} {}\n-1.0\n", img.width, img.height).into_bytes();
    for y in (0..img.height).rev() {
        for x in 0..img.width {
            for c in &img.at(x, y)[..3] {
                out.extend(c.to_le_bytes());
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_inputs_get_integers_not_float_bits() {
        let data = [[1.0, -2.0, 3.9, 1.0]];
        let int = stream_bytes(wgpu::VertexFormat::Sint32x3, &data, 3);
        assert_eq!(
            int,
            [1i32, -2, 3]
                .iter()
                .flat_map(|x| x.to_le_bytes())
                .collect::<Vec<u8>>()
        );
        let uint = stream_bytes(wgpu::VertexFormat::Uint32x4, &data, 4);
        assert_eq!(
            uint,
            [1u32, 0, 3, 1]
                .iter()
                .flat_map(|x| x.to_le_bytes())
                .collect::<Vec<u8>>()
        );
        let float = stream_bytes(wgpu::VertexFormat::Float32x2, &data, 2);
        assert_eq!(
            float,
            [1f32, -2.0]
                .iter()
                .flat_map(|x| x.to_le_bytes())
                .collect::<Vec<u8>>()
        );
    }
}
