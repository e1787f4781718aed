//! A scene's `[uniforms]` overrides as the CPU reference must see them: the
//! packer hands the device the override, so the reference's quantity the
//! member was fed from takes the override's value too, or the check would
//! fail a correct shader.

use std::collections::BTreeMap;

use crate::corpus::UniformSource;

use super::quantity::{MaterialField, Quantity};
use super::values::{SceneValues, Value};

/// `values` with the overrides of members the manifest feeds from the
/// material applied to the material. An override the reference cannot
/// follow is an error naming the member: a member fed from another
/// quantity or from a constant (the reference evaluates the model, not the
/// member), or one material quantity feeding several members that the
/// overrides set apart.
pub fn apply(
    values: &SceneValues,
    sources: &BTreeMap<String, UniformSource>,
    overrides: &BTreeMap<String, UniformSource>,
) -> Result<SceneValues, String> {
    let mut out = values.clone();
    for (member, new) in overrides {
        let Some(old) = sources.get(member) else {
            continue;
        };
        if old == new {
            continue;
        }
        let UniformSource::Quantity(Quantity::Material(field)) = old else {
            return Err(format!(
                "`{member}` is overridden, but the manifest feeds it from `{}`, which the \
                 reference cannot follow (only members fed from the material can be): \
                 give the scene's own value instead",
                source_name(old)
            ));
        };
        for (other, source) in sources {
            if source == old && other != member && overrides.get(other) != Some(new) {
                return Err(format!(
                    "`{member}` is overridden, but `{other}` still reads `{}`: the reference \
                     has one value of it; override both, or set the scene's material",
                    source_name(old)
                ));
            }
        }
        let value = match new {
            UniformSource::Number(x) => vec![*x],
            UniformSource::Vector(v) => v.clone(),
            UniformSource::Quantity(q) => match values.quantity(q)? {
                Value::Scalar(x) => vec![x],
                Value::Vector(v) => v,
                Value::Matrix(_) => {
                    return Err(format!("`{member}` is overridden by a matrix, `{q}`"))
                }
            },
        };
        set(&mut out, *field, &value).map_err(|e| format!("`{member}`: {e}"))?;
    }
    Ok(out)
}

fn source_name(s: &UniformSource) -> String {
    match s {
        UniformSource::Quantity(q) => q.to_string(),
        UniformSource::Number(x) => x.to_string(),
        UniformSource::Vector(v) => format!("{v:?}"),
    }
}

/// Material `field` set to `value` (a colour of 3 keeps its alpha).
fn set(values: &mut SceneValues, field: MaterialField, value: &[f64]) -> Result<(), String> {
    let m = &mut values.material;
    let colour = match field {
        MaterialField::Shininess => {
            let [s] = value else {
                return Err(format!("the shininess is a number, not {value:?}"));
            };
            m.shininess = toml::Spanned::new(m.shininess.span(), *s);
            return Ok(());
        }
        MaterialField::Diffuse => &mut m.diffuse,
        MaterialField::Ambient => &mut m.ambient,
        MaterialField::Specular => &mut m.specular,
        MaterialField::Emissive => &mut m.emissive,
    };
    match value.len() {
        3 | 4 => colour[..value.len()].copy_from_slice(value),
        n => return Err(format!("a colour has 3 or 4 components, not {n}")),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values() -> SceneValues {
        let path = std::path::Path::new("scenes/sphere-directional-diffuse.toml");
        SceneValues::of(&super::super::Scene::load(path).unwrap())
    }

    fn map(entries: &[(&str, UniformSource)]) -> BTreeMap<String, UniformSource> {
        entries
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect()
    }

    fn diffuse() -> UniformSource {
        UniformSource::Quantity(Quantity::Material(MaterialField::Diffuse))
    }

    #[test]
    fn a_material_member_s_override_reaches_the_material() {
        let sources = map(&[("M.diffuse", diffuse())]);
        let o = map(&[("M.diffuse", UniformSource::Vector(vec![0.2, 0.9, 0.2]))]);
        let v = apply(&values(), &sources, &o).unwrap();
        assert_eq!(v.material.diffuse, [0.2, 0.9, 0.2, 1.0]);
    }

    #[test]
    fn an_override_the_reference_cannot_follow_is_refused_by_name() {
        let sources = map(&[
            ("M.diffuse", diffuse()),
            ("N.diffuse", diffuse()),
            ("M.k", UniformSource::Number(0.1)),
        ]);
        let one = map(&[("M.diffuse", UniformSource::Vector(vec![0.2, 0.9, 0.2]))]);
        let e = apply(&values(), &sources, &one).unwrap_err();
        assert!(e.contains("`N.diffuse` still reads"), "{e}");
        let k = map(&[("M.k", UniformSource::Number(0.2))]);
        let e = apply(&values(), &sources, &k).unwrap_err();
        assert!(e.contains("`M.k` is overridden"), "{e}");
    }
}
