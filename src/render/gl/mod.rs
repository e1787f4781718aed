//! A scene as the OpenGL oracle draws it: the program's original shaders
//! as written (only `#include` expanded), the same mesh, and every input
//! from the scene's own values by the manifest's keys, the same quantities
//! the port's packer reads; the GL side then sets each through GL's own
//! interface ([`crate::gl`]). What the port made of the shaders (its
//! blocks, bindings, locations, packing) is not used: that is what the
//! oracle checks.

use crate::diag::{Code, Diagnostic, Location, Severity};
use crate::gl::{self, Attribute, Composed, FixedState, GlDraw, GlLight, GlMaterial, GlProfile};
use crate::gl::{parse_log, Level};
use crate::scene::quantity::{GlState, Quantity};
use crate::scene::texture::{Filter, Wrap};
use crate::scene::values::Value;

use super::PreparedScene;

mod varyings;

/// What the GL side draws, and what it says of the draw's making.
pub struct GlRequest {
    pub draw: GlDraw,
    /// The composed vertex and fragment shaders (their files, to place
    /// GL's messages).
    pub composed: [Composed; 2],
    /// Warnings: what the GL side changed (the manifest's `varyings`).
    pub notes: Vec<Diagnostic>,
}

/// The draw of `p` on GL.
pub fn gl_draw(
    p: &PreparedScene,
    opts: &crate::preprocess::Options,
) -> Result<GlRequest, Vec<Diagnostic>> {
    if let Some(state) = &p.scene.fixed_function {
        return Ok(fixed_function_draw(p, state));
    }
    let ready = &p.program;
    let compose = |path: &std::path::Path| {
        gl::compose(path, opts).map_err(|(file, line, e)| {
            let at = crate::source::SourceFile::read(&file)
                .ok()
                .and_then(|src| line_location(&src, line))
                .unwrap_or_else(|| Location::file(file.display().to_string()));
            vec![Diagnostic::error(Code::PreprocessInclude, e, at)]
        })
    };
    let vertex = compose(&ready.vertex.ported.source.path)?;
    let mut fragment = compose(&ready.fragment.ported.source.path)?;
    let fragment_file = Location::file(ready.fragment.ported.source.path.display().to_string());
    let mut notes = Vec::new();
    if !ready.spec.varyings.is_empty() {
        let (text, said) = varyings::connect(&vertex.text, &fragment.text, &ready.spec.varyings)
            .map_err(|e| vec![Diagnostic::error(Code::GlInput, e, fragment_file.clone())])?;
        fragment.text = text;
        notes.extend(
            said.into_iter()
                .map(|m| Diagnostic::warning(Code::GlInput, m, fragment_file.clone())),
        );
    }
    let profile = match (
        GlProfile::of_source(&vertex.text),
        GlProfile::of_source(&fragment.text),
    ) {
        (GlProfile::Core, GlProfile::Core) => GlProfile::Core,
        _ => GlProfile::Compatibility,
    };
    let mut values = std::collections::BTreeMap::new();
    let mut sources = ready.sources.clone();
    sources.extend(p.scene.uniforms.clone());
    let mut errors = Vec::new();
    for b in ready
        .vertex
        .reflection
        .blocks
        .iter()
        .chain(&ready.fragment.reflection.blocks)
    {
        match crate::pack::member_values(b, &sources, Some(&p.values)) {
            Ok(v) => values.extend(v),
            Err(d) => errors.extend(d),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let mut attributes = Vec::new();
    for input in &ready.vertex.reflection.inputs {
        let attr = ready
            .attributes
            .get(&input.name)
            .cloned()
            .unwrap_or_else(|| input.name.clone());
        if let Ok(v) = crate::scene::attributes::values(&p.mesh, &attr) {
            attributes.push(Attribute {
                name: input.name.clone(),
                data: v.iter().flatten().map(|x| *x as f32).collect(),
            });
        }
    }
    let textures = gl_textures(p);
    let fixed = (profile == GlProfile::Compatibility).then(|| fixed_state(p));
    let draw = GlDraw {
        profile: Some(profile),
        vertex: vertex.text.clone(),
        fragment: fragment.text.clone(),
        attributes,
        indices: p.mesh.indices.clone(),
        values,
        fixed,
        fixed_function: None,
        textures,
        width: p.scene.width(),
        height: p.scene.height(),
        clear: p.scene.image.background,
        points: false,
        viewports: Vec::new(),
        read_depth: false,
    };
    Ok(GlRequest {
        draw,
        composed: [vertex, fragment],
        notes,
    })
}

/// The scene's textures as GL uploads them.
fn gl_textures(p: &PreparedScene) -> Vec<gl::Texture> {
    p.draw
        .textures
        .iter()
        .map(|t| gl::Texture {
            sampler: t.image.sampler.clone(),
            width: t.image.width,
            height: t.image.height,
            texels: t.image.texels.clone(),
            linear: t.image.filter == Filter::Linear,
            wrap: match t.image.wrap {
                Wrap::Repeat => 0x2901,
                Wrap::ClampToEdge => 0x812F,
                Wrap::MirrorRepeat => 0x8370,
            },
        })
        .collect()
}

/// A fixed-function scene as GL draws it with no shader: its state set by
/// GL's own calls, the mesh's positions and normals as client arrays.
fn fixed_function_draw(p: &PreparedScene, state: &crate::scene::fixed::FixedFunction) -> GlRequest {
    use crate::scene::fixed::FogMode;
    let colour = state.color_material.is_some() && state.lighting;
    let attributes = [("gl_Vertex", "position"), ("gl_Normal", "normal")]
        .into_iter()
        .chain(colour.then_some(("gl_Color", "color")))
        .chain(state.textures.iter().map(|t| {
            if t.unit == 0 {
                ("gl_MultiTexCoord0", "texcoord")
            } else {
                ("gl_MultiTexCoord1", "texcoord1")
            }
        }))
        .filter_map(|(name, attr)| {
            let v = crate::scene::attributes::values(&p.mesh, attr).ok()?;
            Some(Attribute {
                name: name.to_string(),
                data: v.iter().flatten().map(|x| *x as f32).collect(),
            })
        })
        .collect();
    let f4 = |v: [f64; 4]| v.map(|x| x as f32);
    let fixed_function = gl::FixedFunction {
        lights: if state.lighting {
            p.scene.lights.len() as u32
        } else {
            0
        },
        local_viewer: state.local_viewer,
        normalize: state.normalize,
        rescale_normal: state.rescale_normal,
        two_side: state.two_side,
        separate_specular: state.separate_specular,
        color_material: state.color_material.map(|c| (c.face.gl(), c.mode.gl())),
        flat: state.shade_model == crate::scene::fixed::ShadeModel::Flat,
        color: f4(state.color),
        fog: state.fog.as_ref().map(|f| gl::GlFog {
            mode: match f.mode {
                FogMode::Linear => 0x2601,
                FogMode::Exp => 0x0800,
                FogMode::Exp2 => 0x0801,
            },
            start: f.start as f32,
            end: f.end as f32,
            density: f.density as f32,
            color: f4(f.color),
        }),
        alpha_test: state
            .alpha_test
            .as_ref()
            .map(|a| (a.func.gl(), a.reference as f32)),
        textures: state.textures.iter().map(tex_unit).collect(),
    };
    let draw = GlDraw {
        profile: Some(GlProfile::Compatibility),
        attributes,
        indices: p.mesh.indices.clone(),
        fixed: Some(fixed_state(p)),
        fixed_function: Some(fixed_function),
        textures: gl_textures(p),
        width: p.scene.width(),
        height: p.scene.height(),
        clear: p.scene.image.background,
        ..GlDraw::default()
    };
    let none = || Composed {
        text: String::new(),
        files: Vec::new(),
    };
    GlRequest {
        draw,
        composed: [none(), none()],
        notes: Vec::new(),
    }
}

fn tex_unit(t: &crate::scene::fixed::TextureUnit) -> gl::GlTexUnit {
    use crate::scene::fixed::TexGenMode;
    let f4 = |v: &[f64; 4]| v.map(|x| x as f32);
    gl::GlTexUnit {
        unit: t.unit,
        env: t.env.gl(),
        color: f4(&t.color),
        matrix: t.matrix.map(|m| m.map(|x| x as f32)),
        texgen: t.texgen.as_ref().map(|g| gl::GlTexGen {
            mode: g.mode.gl(),
            plane: match g.mode {
                TexGenMode::ObjectLinear => Some(0x2501),
                TexGenMode::EyeLinear => Some(0x2502),
                TexGenMode::SphereMap => None,
            },
            s: f4(&g.s),
            t: f4(&g.t),
        }),
    }
}

/// GL's compile and link logs, debug output, errors and unset inputs of a
/// frame, as diagnostics at the user's files and lines: none is dropped.
/// A compile or link error, or an input GL has that the draw gave no
/// value, is an error; warnings stay warnings; debug output and
/// `glGetError` are warnings.
pub fn frame_diagnostics(frame: &gl::GlFrame, composed: &[Composed; 2]) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (log, c) in [
        (&frame.vertex_log, &composed[0]),
        (&frame.fragment_log, &composed[1]),
    ] {
        out.extend(log_diagnostics(log, c));
    }
    let program = Location::file(file_of(&composed[1], None).display().to_string());
    for l in parse_log(&frame.link_log) {
        out.push(Diagnostic::new(
            severity(l.level),
            Code::GlLink,
            format!("OpenGL's link: {}", l.message),
            program.clone(),
        ));
    }
    if !frame.linked && !out.iter().any(|d| d.is_error()) {
        out.push(Diagnostic::error(
            Code::GlLink,
            "OpenGL refuses the program (its log says nothing more)",
            program.clone(),
        ));
    }
    for m in &frame.messages {
        out.push(Diagnostic::warning(
            Code::GlDebug,
            format!("OpenGL: {m}"),
            program.clone(),
        ));
    }
    for u in &frame.unset {
        out.push(Diagnostic::error(
            Code::GlInput,
            format!("OpenGL's program has `{u}`, which the scene gives no value"),
            program.clone(),
        ));
    }
    out
}

/// A shader's compile log as diagnostics, each at the file and line of
/// the source string it names.
pub fn log_diagnostics(log: &str, c: &Composed) -> Vec<Diagnostic> {
    parse_log(log)
        .into_iter()
        .map(|l| {
            let file = file_of(c, l.string);
            let at = crate::source::SourceFile::read(&file)
                .ok()
                .and_then(|src| l.line.and_then(|n| line_location(&src, n)))
                .unwrap_or_else(|| Location::file(file.display().to_string()));
            Diagnostic::new(
                severity(l.level),
                Code::GlCompile,
                format!("OpenGL: {}", l.message),
                at,
            )
        })
        .collect()
}

fn severity(l: Level) -> Severity {
    match l {
        Level::Error => Severity::Error,
        Level::Warning => Severity::Warning,
        Level::Note => Severity::Note,
    }
}

/// The file of a composed shader's source string (0, the shader itself,
/// where the log names none).
fn file_of(c: &Composed, string: Option<usize>) -> std::path::PathBuf {
    c.files
        .get(string.unwrap_or(0))
        .or(c.files.first())
        .cloned()
        .unwrap_or_default()
}

/// The location of a 1-based line of a file.
fn line_location(src: &crate::source::SourceFile, line: usize) -> Option<Location> {
    if line == 0 {
        return None;
    }
    let start: usize = src
        .text
        .split_inclusive('\n')
        .take(line - 1)
        .map(str::len)
        .sum();
    let len = src.text[start.min(src.text.len())..]
        .find('\n')
        .unwrap_or(src.text.len() - start.min(src.text.len()));
    Some(Location::new(src, start..start + len))
}

fn f32s<const N: usize>(v: &[f64]) -> [f32; N] {
    std::array::from_fn(|i| v.get(i).copied().unwrap_or(0.0) as f32)
}

/// GL 2.1's state from the scene's values: the matrices the shader's
/// `gl_ModelViewMatrix` and `gl_ProjectionMatrix` read, and GL's stored
/// lights, material and light model (the quantities `gl.*` of the port's
/// blocks).
fn fixed_state(p: &PreparedScene) -> FixedState {
    let v = &p.values;
    let matrix = |q: Quantity| match v.quantity(&q) {
        Ok(Value::Matrix(cols)) => {
            let flat: Vec<f64> = cols.iter().flatten().copied().collect();
            f32s::<16>(&flat)
        }
        _ => f32s::<16>(&[]),
    };
    let lights = (0..crate::scene::values::GL_MAX_LIGHTS)
        .map(|i| {
            let l = v.gl_light(i);
            GlLight {
                ambient: f32s(&l[0]),
                diffuse: f32s(&l[1]),
                specular: f32s(&l[2]),
                position: f32s(&l[3]),
                spot_direction: f32s(&l[5]),
                spot_exponent: l[6][0] as f32,
                spot_cutoff: l[7][0] as f32,
                attenuation: [l[9][0] as f32, l[10][0] as f32, l[11][0] as f32],
            }
        })
        .collect();
    let m = &v.material;
    let ambient = match v.quantity(&Quantity::Gl(GlState::LightModelAmbient)) {
        Ok(Value::Vector(a)) => f32s(&a),
        _ => [0.2, 0.2, 0.2, 1.0],
    };
    FixedState {
        modelview: matrix(Quantity::ViewModel),
        projection: matrix(Quantity::Projection),
        lights,
        material: GlMaterial {
            ambient: f32s(&m.ambient),
            diffuse: f32s(&m.diffuse),
            specular: f32s(&m.specular),
            emission: f32s(&m.emissive),
            shininess: *m.shininess.get_ref() as f32,
        },
        light_model_ambient: ambient,
    }
}
