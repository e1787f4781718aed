//! The fixed-function state reduced to what changes the computation: two
//! states with the same key share one generated program.

use serde::Serialize;

use crate::model::LightKind;
use crate::scene::fixed::{
    AlphaFunc, ColorMaterial, ColorMode, FixedFunction, FogMode, ShadeModel, TexEnv, TexGenMode,
};
use crate::scene::Scene;

/// GL 2.1's lights (`GL_MAX_LIGHTS`).
pub const MAX_LIGHTS: usize = 8;

#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize)]
pub struct Key {
    /// `None`: lighting disabled, the current colour.
    pub lighting: Option<Lighting>,
    pub flat: bool,
    pub fog: Option<FogMode>,
    /// `None` where no fragment can fail the test (disabled, or `always`).
    pub alpha_test: Option<AlphaFunc>,
    /// The eye-space normal's treatment, where something reads the normal
    /// (lighting, sphere-map coordinates).
    pub normal: Option<NormalKey>,
    /// The enabled texture units, in unit order.
    pub textures: Vec<TexKey>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub struct NormalKey {
    pub normalize: bool,
    pub rescale: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub struct TexKey {
    pub unit: u32,
    pub env: TexEnv,
    pub matrix: bool,
    pub texgen: Option<TexGenMode>,
}

#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize)]
pub struct Lighting {
    /// Lights 0 to n-1, each enabled.
    pub lights: Vec<LightKey>,
    pub local_viewer: bool,
    pub two_side: bool,
    pub separate_specular: bool,
    pub color_material: Option<ColorMaterial>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub struct LightKey {
    pub kind: LightKind,
    /// Attenuation other than GL's `(1, 0, 0)`: point and spot lights only
    /// (GL does not attenuate a directional light).
    pub attenuated: bool,
    /// The light's ambient colour is not black.
    pub ambient: bool,
    /// The light's and the material's specular colours are both not black.
    pub specular: bool,
    /// A spot light's exponent is not 0.
    pub spot_exponent: bool,
}

impl Key {
    /// The key of a scene's state, or why the state has none.
    pub fn of(state: &FixedFunction, scene: &Scene) -> Result<Key, String> {
        if state.lighting && scene.lights.len() > MAX_LIGHTS {
            return Err(format!(
                "{} lights: GL has {MAX_LIGHTS}",
                scene.lights.len()
            ));
        }
        let black = |c: &[f64]| c.iter().take(3).all(|x| *x == 0.0);
        let cm = state.color_material.filter(|_| state.lighting);
        let specular_material =
            !black(&scene.material.specular) || cm.is_some_and(|c| c.mode == ColorMode::Specular);
        let lighting = state.lighting.then(|| Lighting {
            lights: scene
                .lights
                .iter()
                .map(|l| LightKey {
                    kind: l.kind,
                    attenuated: l.kind != LightKind::Directional
                        && l.attenuation != [1.0, 0.0, 0.0],
                    ambient: !black(&l.ambient),
                    specular: specular_material && !black(&l.color),
                    spot_exponent: l.kind == LightKind::Spot && l.exponent != 0.0,
                })
                .collect(),
            local_viewer: state.local_viewer,
            two_side: state.two_side,
            separate_specular: state.separate_specular,
            color_material: cm,
        });
        let mut textures: Vec<TexKey> = state
            .textures
            .iter()
            .map(|t| TexKey {
                unit: t.unit,
                env: t.env,
                matrix: t.matrix.is_some(),
                texgen: t.texgen.as_ref().map(|g| g.mode),
            })
            .collect();
        textures.sort_by_key(|t| t.unit);
        let sphere = textures
            .iter()
            .any(|t| t.texgen == Some(TexGenMode::SphereMap));
        let normal = (lighting.is_some() || sphere).then_some(NormalKey {
            normalize: state.normalize,
            rescale: state.rescale_normal,
        });
        Ok(Key {
            normal,
            textures,
            lighting,
            flat: state.shade_model == ShadeModel::Flat,
            fog: state.fog.as_ref().map(|f| f.mode),
            alpha_test: state
                .alpha_test
                .as_ref()
                .map(|a| a.func)
                .filter(|f| *f != AlphaFunc::Always),
        })
    }

    /// A name for the key's program, the same for the same key: what it
    /// computes, in words joined by `-` (`lit-directional-spot_att_exp-local-fog_linear`).
    pub fn name(&self) -> String {
        let mut parts = Vec::new();
        match &self.lighting {
            None => parts.push("unlit".to_string()),
            Some(l) => {
                parts.push("lit".to_string());
                for k in &l.lights {
                    let mut p = match k.kind {
                        LightKind::Directional => "directional",
                        LightKind::Point => "point",
                        LightKind::Spot => "spot",
                    }
                    .to_string();
                    for (on, tag) in [
                        (k.attenuated, "_att"),
                        (k.spot_exponent, "_exp"),
                        (k.ambient, "_amb"),
                        (!k.specular, "_nospec"),
                    ] {
                        if on {
                            p.push_str(tag);
                        }
                    }
                    parts.push(p);
                }
                if l.local_viewer {
                    parts.push("local".into());
                }
                for (on, tag) in [
                    (l.two_side, "two_side"),
                    (l.separate_specular, "separate_specular"),
                ] {
                    if on {
                        parts.push(tag.into());
                    }
                }
                if let Some(c) = l.color_material {
                    parts.push(format!("cm_{:?}_{:?}", c.face, c.mode).to_lowercase());
                }
            }
        }
        if let Some(n) = self.normal {
            for (on, tag) in [(n.normalize, "normalize"), (n.rescale, "rescale")] {
                if on {
                    parts.push(tag.into());
                }
            }
        }
        for t in &self.textures {
            let mut p = format!("tex{}_{:?}", t.unit, t.env).to_lowercase();
            if t.matrix {
                p.push_str("_matrix");
            }
            if let Some(g) = t.texgen {
                p.push_str(&format!("_{g:?}").to_lowercase());
            }
            parts.push(p);
        }
        if self.flat {
            parts.push("flat".into());
        }
        if let Some(f) = self.fog {
            parts.push(format!("fog_{}", fog_name(f)));
        }
        if let Some(a) = self.alpha_test {
            parts.push(format!("alpha_{}", alpha_name(a)));
        }
        parts.join("-")
    }
}

pub(super) fn fog_name(f: FogMode) -> &'static str {
    match f {
        FogMode::Linear => "linear",
        FogMode::Exp => "exp",
        FogMode::Exp2 => "exp2",
    }
}

fn alpha_name(a: AlphaFunc) -> &'static str {
    match a {
        AlphaFunc::Never => "never",
        AlphaFunc::Less => "less",
        AlphaFunc::Equal => "equal",
        AlphaFunc::Lequal => "lequal",
        AlphaFunc::Greater => "greater",
        AlphaFunc::Notequal => "notequal",
        AlphaFunc::Gequal => "gequal",
        AlphaFunc::Always => "always",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::SourceFile;

    fn scene(extra: &str) -> Scene {
        let text = format!(
            "[fixed_function]\n{extra}\n[image]\nwidth = 8\nheight = 8\n[camera]\neye = [0.0, 0.0, 4.0]\n\
             target = [0.0, 0.0, 0.0]\nprojection = {{ kind = \"perspective\", fov_y = 40.0, near = 0.5, far = 10.0 }}\n\
             [mesh]\nkind = \"sphere\"\nradius = 1.0\nsegments = 8\nrings = 4\n\
             [[light]]\nkind = \"point\"\nposition = [1.0, 2.0, 3.0]\nattenuation = [1.0, 0.0, 0.0]\n\
             [material]\ndiffuse = [0.5, 0.5, 0.5, 1.0]\n"
        );
        Scene::parse(&SourceFile::new("s.toml", text)).unwrap()
    }

    fn key(extra: &str) -> Key {
        let s = scene(extra);
        Key::of(s.fixed_function.as_ref().unwrap(), &s).unwrap()
    }

    #[test]
    fn values_that_do_not_change_the_code_share_a_key() {
        let a = key("fog = { mode = \"exp\", density = 0.1 }");
        let b = key("fog = { mode = \"exp\", density = 0.9, color = [1.0, 0.0, 0.0, 1.0] }");
        assert_eq!(a, b);
        assert_ne!(a, key("fog = { mode = \"exp2\", density = 0.1 }"));
        // GL's default attenuation and a black specular material leave
        // their code out; `always` tests nothing.
        let l = &key("").lighting.unwrap().lights[0];
        assert!(!l.attenuated && !l.specular && !l.ambient);
        assert_eq!(
            key("alpha_test = { func = \"always\", ref = 0.5 }"),
            key("")
        );
    }

    #[test]
    fn a_disabled_feature_writes_no_code_or_uniform() {
        let plain = super::super::generate(&key(""));
        let text = format!("{}{}", plain.vertex, plain.fragment);
        for absent in [
            "pow",
            "Fog",
            "discard",
            "Attenuation",
            "spot",
            "normalize(n)",
            "flat",
        ] {
            assert!(!text.contains(absent), "{absent}: {text}");
        }
        let all = super::super::generate(&key(
            "normalize = true\nshade_model = \"flat\"\nfog = { mode = \"linear\", start = 1.0, end = 2.0 }\n\
             alpha_test = { func = \"less\", ref = 0.5 }",
        ));
        let text = format!("{}{}", all.vertex, all.fragment);
        for present in ["normalize(n)", "flat out", "ffFogEnd", "discard"] {
            assert!(text.contains(present), "{present}: {text}");
        }
        assert_eq!(all.parts.len(), 7, "{:#?}", all.parts);
    }
}
