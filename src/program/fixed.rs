//! The generated program of a scene's state, as the other stages take a
//! manifest's: its built-in blocks fed from GL's state, its own uniforms
//! (current colour, fog, alpha reference) from the state's values.

use std::collections::BTreeMap;
use std::path::Path;

use super::Program;
use crate::corpus::{ProgramSpec, UniformSource};
use crate::diag::{Code, Diagnostic, Location};
use crate::model::{LightingModel, Shading};
use crate::port::PortOptions;
use crate::scene::fixed::{AlphaFunc, FixedFunction, FogMode, ShadeModel, TexEnv, TexGenMode};
use crate::scene::Scene;
use crate::source::SourceFile;

use crate::ff::{generate, Generated, Key};

/// Where the port's blocks of GL's built-ins and its built-in attributes
/// come from: GL's state as the scene sets it.
const SOURCES: &str = r#"
[uniforms]
"FixedFunction.modelViewMatrix" = "view_model"
"FixedFunction.projectionMatrix" = "projection"
"FixedFunction.modelViewProjectionMatrix" = "pvm"
"FixedFunction.normalMatrix" = "normal_matrix"
"FrontMaterial.emission" = "material.emissive"
"FrontMaterial.ambient" = "material.ambient"
"FrontMaterial.diffuse" = "material.diffuse"
"FrontMaterial.specular" = "material.specular"
"FrontMaterial.shininess" = "material.shininess"
"LightModel.ambient" = "gl.light_model.ambient"
"FrontLightModelProduct.sceneColor" = "gl.front_light_model_product.scene_color"
"LightSource.ambient" = "gl.light_source.ambient"
"LightSource.diffuse" = "gl.light_source.diffuse"
"LightSource.specular" = "gl.light_source.specular"
"LightSource.position" = "gl.light_source.position"
"LightSource.halfVector" = "gl.light_source.half_vector"
"LightSource.spotDirection" = "gl.light_source.spot_direction"
"LightSource.spotExponent" = "gl.light_source.spot_exponent"
"LightSource.spotCutoff" = "gl.light_source.spot_cutoff"
"LightSource.spotCosCutoff" = "gl.light_source.spot_cos_cutoff"
"LightSource.constantAttenuation" = "gl.light_source.constant_attenuation"
"LightSource.linearAttenuation" = "gl.light_source.linear_attenuation"
"LightSource.quadraticAttenuation" = "gl.light_source.quadratic_attenuation"
"FrontLightProduct.ambient" = "gl.front_light_product.ambient"
"FrontLightProduct.diffuse" = "gl.front_light_product.diffuse"
"FrontLightProduct.specular" = "gl.front_light_product.specular"

[attributes]
gl_Vertex = "position"
gl_Normal = "normal"
gl_Color = "color"
gl_MultiTexCoord0 = "texcoord"
gl_MultiTexCoord1 = "texcoord1"
"#;

#[derive(serde::Deserialize)]
struct Sources {
    uniforms: BTreeMap<String, UniformSource>,
    attributes: BTreeMap<String, String>,
}

/// A scene's generated program: the key, its sources, and the program
/// ported and translated from them.
pub struct FfProgram {
    pub key: Key,
    pub generated: Generated,
    pub program: Program,
}

/// The key of `state` in `scene` (read from `path`), or why it has none.
pub fn key(state: &FixedFunction, scene: &Scene, path: &Path) -> Result<Key, Diagnostic> {
    Key::of(state, scene).map_err(|e| {
        Diagnostic::error(
            Code::SceneRange,
            format!("fixed_function: {e}"),
            Location::file(path.display().to_string()),
        )
    })
}

/// The program of `key` for `state`; `dir` is where its generated files
/// are named (in diagnostics and the layout).
pub fn program(state: &FixedFunction, key: Key, dir: &Path, opts: PortOptions) -> FfProgram {
    let generated = generate(&key);
    let name = format!("ff-{}", key.name());
    let title = format!("OpenGL 2.1's fixed-function pipeline: {}", key.name());
    let texts = [generated.vertex.as_str(), generated.fragment.as_str()];
    let program = build(&name, title, texts, dir, opts, model(state, &key));
    FfProgram {
        key,
        generated,
        program,
    }
}

/// The übershader ([`crate::ff::uber`]) for a state it covers, or why not.
pub fn ubershader(key: &Key, dir: &Path, opts: PortOptions) -> Result<Program, &'static str> {
    if let Some(why) = crate::ff::uber::unsupported(key) {
        return Err(why);
    }
    let texts = [crate::ff::uber::VERTEX, crate::ff::uber::FRAGMENT];
    let title = "every fixed-function feature behind a uniform switch".to_string();
    Ok(build(UBERSHADER, title, texts, dir, opts, None))
}

/// The name `check --program` takes for a fixed-function scene's
/// übershader.
pub const UBERSHADER: &str = "ubershader";

fn build(
    name: &str,
    title: String,
    [vertex, fragment]: [&str; 2],
    dir: &Path,
    opts: PortOptions,
    model: Option<LightingModel>,
) -> Program {
    let vertex = SourceFile::new(dir.join(format!("{name}.vert")), vertex);
    let fragment = SourceFile::new(dir.join(format!("{name}.frag")), fragment);
    let sources: Sources = toml::from_str(SOURCES).expect("the built-in sources parse");
    let mut program = Program::of_sources(name, &vertex, &fragment, opts);
    program.sources = sources.uniforms;
    program.attributes = sources.attributes;
    program.dir = dir.to_path_buf();
    program.spec = Some(ProgramSpec {
        name: name.to_string(),
        section: "fixed function".into(),
        title,
        vertex: format!("{name}.vert"),
        fragment: format!("{name}.frag"),
        model,
        varyings: BTreeMap::new(),
        expect: None,
        uniforms: BTreeMap::new(),
    });
    program
}

/// The übershader's switches and values for `state` (in `scene`), by
/// their GLSL names.
pub fn uber_uniforms(state: &FixedFunction, scene: &Scene) -> BTreeMap<String, UniformSource> {
    let on = |b: bool| UniformSource::Number(if b { 1.0 } else { 0.0 });
    let mut out = BTreeMap::from([
        ("ffLighting".to_string(), on(state.lighting)),
        (
            "ffLightCount".to_string(),
            UniformSource::Number(scene.lights.len() as f64),
        ),
        ("ffLocalViewer".to_string(), on(state.local_viewer)),
        ("ffNormalize".to_string(), on(state.normalize)),
        (
            "ffCurrentColor".to_string(),
            UniformSource::Vector(state.color.to_vec()),
        ),
    ]);
    let fog = state.fog.as_ref();
    let mode = fog.map_or(0.0, |f| match f.mode {
        FogMode::Linear => 1.0,
        FogMode::Exp => 2.0,
        FogMode::Exp2 => 3.0,
    });
    let number = |x: f64| UniformSource::Number(x);
    out.insert("ffFogMode".into(), number(mode));
    out.insert("ffFogEnd".into(), number(fog.map_or(1.0, |f| f.end)));
    out.insert(
        "ffFogScale".into(),
        number(fog.map_or(1.0, |f| 1.0 / (f.end - f.start))),
    );
    out.insert(
        "ffFogDensity".into(),
        number(fog.map_or(1.0, |f| f.density)),
    );
    out.insert(
        "ffFogColor".into(),
        UniformSource::Vector(fog.map_or(vec![0.0; 4], |f| f.color.to_vec())),
    );
    let test = state.alpha_test.as_ref();
    out.insert(
        "ffAlphaFunc".into(),
        number(test.map_or(0.0, |a| f64::from(a.func.gl() - 0x01FF))),
    );
    out.insert(
        "ffAlphaRef".into(),
        number(test.map_or(0.0, |a| a.reference.clamp(0.0, 1.0))),
    );
    out
}

/// The lighting model the CPU reference evaluates where the state is GL
/// 2.1's lighting alone (smooth, normalised, no fog or alpha test); other
/// states are judged by the program's own evaluation and by Mesa.
fn model(state: &FixedFunction, key: &Key) -> Option<LightingModel> {
    let l = key.lighting.as_ref()?;
    let alone = state.normalize
        && !l.two_side
        && !l.separate_specular
        && !state.rescale_normal
        && key.textures.is_empty()
        && l.color_material.is_none()
        && state.shade_model == ShadeModel::Smooth
        && key.fog.is_none()
        && key.alpha_test.is_none();
    if !alone || l.lights.is_empty() {
        return None;
    }
    let text = format!(
        "light = \"{}\"\nshading = \"gouraud\"\nterms = [\"diffuse\", \"ambient\", \"specular\"]\n\
         ambient = {{ form = \"additive\" }}\ngl = {{ lights = {}, local_viewer = {} }}\n",
        match l.lights[0].kind {
            crate::model::LightKind::Directional => "directional",
            crate::model::LightKind::Point => "point",
            crate::model::LightKind::Spot => "spot",
        },
        l.lights.len(),
        l.local_viewer
    );
    let m: LightingModel = toml::from_str(&text).ok()?;
    debug_assert_eq!(m.shading, Shading::Gouraud);
    Some(m)
}

/// The values of the generated program's own uniforms, by their GLSL
/// names, as a scene's `[uniforms]` gives them.
pub fn uniforms(state: &FixedFunction) -> BTreeMap<String, UniformSource> {
    let mut out = BTreeMap::new();
    let mut set = |name: &str, v: UniformSource| {
        out.insert(name.to_string(), v);
    };
    if !state.lighting {
        set(
            "ffCurrentColor",
            UniformSource::Vector(state.color.to_vec()),
        );
    }
    if let Some(f) = &state.fog {
        set("ffFogColor", UniformSource::Vector(f.color.to_vec()));
        match f.mode {
            FogMode::Linear => {
                set("ffFogEnd", UniformSource::Number(f.end));
                set("ffFogScale", UniformSource::Number(1.0 / (f.end - f.start)));
            }
            FogMode::Exp | FogMode::Exp2 => set("ffFogDensity", UniformSource::Number(f.density)),
        }
    }
    for t in &state.textures {
        let i = t.unit;
        if let Some(g) = t
            .texgen
            .as_ref()
            .filter(|g| g.mode != TexGenMode::SphereMap)
        {
            set(
                &format!("ffTexPlaneS{i}"),
                UniformSource::Vector(g.s.to_vec()),
            );
            set(
                &format!("ffTexPlaneT{i}"),
                UniformSource::Vector(g.t.to_vec()),
            );
        }
        if let Some(m) = &t.matrix {
            for c in 0..4 {
                set(
                    &format!("ffTexMatrix{i}c{c}"),
                    UniformSource::Vector(m[4 * c..4 * c + 4].to_vec()),
                );
            }
        }
        if t.env == TexEnv::Blend {
            set(
                &format!("ffTexEnvColor{i}"),
                UniformSource::Vector(t.color.to_vec()),
            );
        }
    }
    if let Some(a) = state
        .alpha_test
        .as_ref()
        .filter(|a| a.func != AlphaFunc::Always)
    {
        set(
            "ffAlphaRef",
            UniformSource::Number(a.reference.clamp(0.0, 1.0)),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_built_in_sources_parse() {
        let s: super::Sources = toml::from_str(super::SOURCES).unwrap();
        assert_eq!(s.uniforms.len(), 26);
        assert_eq!(s.attributes["gl_Normal"], "normal");
    }
}
