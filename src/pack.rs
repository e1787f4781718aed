//! Uniform bytes for each block, filled by member name at the reflected
//! offsets. Which scene quantity goes into which member is declared (the
//! manifest's `uniforms`, then the program's, then the scene's), never
//! hard-coded per shader; a member with no source is an error naming it.

use std::collections::BTreeMap;

use crate::corpus::UniformSource;
use crate::diag::Diagnostic;
use crate::reflect::BlockReflection;
use crate::rules::{layout_of, Rules};
use crate::scene::values::{SceneValues, Value};
use crate::types::{GlslType, Scalar};

fn resolve(source: &UniformSource, values: Option<&SceneValues>) -> Result<Value, String> {
    match source {
        UniformSource::Number(x) => Ok(Value::Scalar(*x)),
        UniformSource::Vector(v) => Ok(Value::Vector(v.clone())),
        UniformSource::Quantity(q) => values
            .ok_or_else(|| format!("`{q}` needs a scene"))?
            .quantity(q),
    }
}

/// A matrix given literally, as a list of its components column by
/// column, as the matrix it is.
fn shaped(ty: &GlslType, v: Value) -> Value {
    match (ty, v) {
        (GlslType::Matrix { columns, rows, .. }, Value::Vector(v))
            if v.len() == (*columns * *rows) as usize =>
        {
            Value::Matrix(v.chunks(*rows as usize).map(<[f64]>::to_vec).collect())
        }
        (_, v) => v,
    }
}

/// Writes `value` as `ty` at `offset` (matrix columns `matrix_stride` apart).
fn write(
    buf: &mut [u8],
    offset: usize,
    ty: &GlslType,
    matrix_stride: u32,
    value: &Value,
) -> Result<(), String> {
    let end = offset + layout_of(ty, Rules::Std140).size as usize;
    if end > buf.len() {
        return Err(format!(
            "bytes {offset}..{end} lie outside the {}-byte block",
            buf.len()
        ));
    }
    let put = |buf: &mut [u8], at: usize, bytes: [u8; 4]| buf[at..at + 4].copy_from_slice(&bytes);
    let scalar_bytes = |s: Scalar, x: f64| -> Result<[u8; 4], String> {
        Ok(match s {
            Scalar::Float => (x as f32).to_le_bytes(),
            Scalar::Int if x.fract() == 0.0 && x.abs() <= f64::from(i32::MAX) => {
                (x as i32).to_le_bytes()
            }
            Scalar::Uint | Scalar::Bool
                if x.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&x) =>
            {
                (x as u32).to_le_bytes()
            }
            _ => return Err(format!("{x} is not a valid {s:?}")),
        })
    };
    match (ty, value) {
        (GlslType::Scalar { scalar }, Value::Scalar(x)) => {
            put(buf, offset, scalar_bytes(*scalar, *x)?)
        }
        (GlslType::Scalar { scalar }, Value::Vector(v)) if v.len() == 1 => {
            put(buf, offset, scalar_bytes(*scalar, v[0])?)
        }
        // A longer vector is truncated (a vec4 colour into a vec3 member).
        (GlslType::Vector { scalar, size }, Value::Vector(v)) if v.len() >= *size as usize => {
            for (k, x) in v.iter().take(*size as usize).enumerate() {
                put(buf, offset + 4 * k, scalar_bytes(*scalar, *x)?);
            }
        }
        (GlslType::Matrix { columns, rows, .. }, Value::Matrix(cols))
            if cols.len() >= *columns as usize
                && cols.iter().all(|c| c.len() >= *rows as usize) =>
        {
            for (c, col) in cols.iter().take(*columns as usize).enumerate() {
                for (r, x) in col.iter().take(*rows as usize).enumerate() {
                    put(
                        buf,
                        offset + c * matrix_stride as usize + 4 * r,
                        (*x as f32).to_le_bytes(),
                    );
                }
            }
        }
        // An array of scalars or vectors from one flat list, element by
        // element at std140's stride (16 bytes for `float[N]`: the port
        // stores it as `vec4[N]`).
        (
            GlslType::Array {
                element,
                len: Some(n),
            },
            Value::Vector(v),
        ) if matches!(**element, GlslType::Scalar { .. } | GlslType::Vector { .. }) => {
            let comps = element.components();
            if v.len() != *n as usize * comps {
                return Err(format!(
                    "{} values for a `{ty}` ({} needed)",
                    v.len(),
                    *n as usize * comps
                ));
            }
            let stride = layout_of(ty, Rules::Std140).array_stride.unwrap_or(16) as usize;
            for (i, chunk) in v.chunks(comps).enumerate() {
                let value = if comps == 1 {
                    Value::Scalar(chunk[0])
                } else {
                    Value::Vector(chunk.to_vec())
                };
                write(buf, offset + i * stride, element, matrix_stride, &value)?;
            }
        }
        (t, v) => return Err(format!("cannot write {} into a `{t}`", describe(v))),
    }
    Ok(())
}

fn describe(v: &Value) -> String {
    match v {
        Value::Scalar(_) => "a scalar".into(),
        Value::Vector(v) => format!("a {}-component vector", v.len()),
        Value::Matrix(c) => format!("a {}x{} matrix", c.len(), c.first().map_or(0, Vec::len)),
    }
}

/// The bytes of one block: every member from its declared source, at the
/// offsets naga's IR gives (the layout check proves them equal to std140),
/// sized to WGSL's minimum binding size.
pub fn pack_block(
    block: &BlockReflection,
    sources: &BTreeMap<String, UniformSource>,
    values: Option<&SceneValues>,
) -> Result<Vec<u8>, Vec<Diagnostic>> {
    let size = block.wgsl_size.unwrap_or(0) as usize;
    let mut buf = vec![0u8; size];
    let mut errors = Vec::new();
    for m in &block.members {
        let key = format!("{}.{}", block.id.name, m.name);
        let Some(ir) = m.naga else {
            errors.push(Diagnostic::error(
                crate::diag::Code::PackLayout,
                format!("`{key}` has no offset in naga's IR"),
                m.location.clone(),
            ));
            continue;
        };
        let source = match source_of(&key, m, sources) {
            Ok(s) => s,
            Err(d) => {
                errors.push(d);
                continue;
            }
        };
        let result = literal_fits(&source, &m.ty)
            .and_then(|()| resolve(&source, values))
            .map(|v| shaped(&m.ty, v))
            .and_then(|v| {
                write(
                    &mut buf,
                    ir.offset as usize,
                    &m.ty,
                    ir.matrix_stride.unwrap_or(16),
                    &v,
                )
            });
        if let Err(e) = result {
            errors.push(Diagnostic::error(
                crate::diag::Code::PackValue,
                format!("uniform `{key}`: {e}"),
                m.location.clone(),
            ));
        }
    }
    if errors.is_empty() {
        Ok(buf)
    } else {
        Err(errors)
    }
}

/// A constant written out in the manifest or scene has exactly the
/// member's components: only a scene quantity is cut to fit (a colour's
/// alpha into a `vec3`), since a longer literal is a typo, not a choice.
fn literal_fits(source: &UniformSource, ty: &GlslType) -> Result<(), String> {
    match (source, ty) {
        (UniformSource::Vector(v), GlslType::Scalar { .. } | GlslType::Vector { .. })
            if v.len() != ty.components() =>
        {
            Err(format!(
                "{} values for a `{ty}` ({} needed)",
                v.len(),
                ty.components()
            ))
        }
        _ => Ok(()),
    }
}

/// Where a member's value comes from: its key's source, else a loose
/// uniform's initializer (GL's value until the application writes one),
/// else an error naming it, with a likely source.
fn source_of(
    key: &str,
    m: &crate::reflect::MemberReflection,
    sources: &BTreeMap<String, UniformSource>,
) -> Result<UniformSource, Diagnostic> {
    let initial = m.default.as_ref().map(|d| match d.as_slice() {
        [x] => UniformSource::Number(*x),
        v => UniformSource::Vector(v.to_vec()),
    });
    sources.get(key).cloned().or(initial).ok_or_else(|| {
        Diagnostic::error(
            crate::diag::Code::PackNoSource,
            format!("uniform `{key}` has no source"),
            m.location.clone(),
        )
        .with_note(match suggest(&m.name, &m.ty) {
            Some(q) => format!(
                "declare one in the manifest's or the scene's `uniforms`, perhaps \
                 \"{key}\" = \"{q}\""
            ),
            None => format!(
                "declare one in the manifest's or the scene's `uniforms`: a scene \
                 quantity or a constant (\"{key}\" = [..])"
            ),
        })
    })
}

/// Every member of a block with its value, by its key (`Block.member`),
/// flat as the member's type holds it (a matrix column by column, its
/// declared rows each; an array element by element): the values the
/// packer writes, for another implementation (the OpenGL oracle) to
/// write at its own offsets.
pub fn member_values(
    block: &BlockReflection,
    sources: &BTreeMap<String, UniformSource>,
    values: Option<&SceneValues>,
) -> Result<Vec<(String, Vec<f64>)>, Vec<Diagnostic>> {
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for m in &block.members {
        let key = format!("{}.{}", block.id.name, m.name);
        let flat = source_of(&key, m, sources).and_then(|s| {
            literal_fits(&s, &m.ty)
                .and_then(|()| resolve(&s, values))
                .map(|v| shaped(&m.ty, v))
                .and_then(|v| flatten(&m.ty, &v))
                .map_err(|e| {
                    Diagnostic::error(
                        crate::diag::Code::PackValue,
                        format!("uniform `{key}`: {e}"),
                        m.location.clone(),
                    )
                })
        });
        match flat {
            Ok(v) => out.push((key, v)),
            Err(d) => errors.push(d),
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// A value flat as `ty` holds it (what [`write`] writes, in its order).
fn flatten(ty: &GlslType, v: &Value) -> Result<Vec<f64>, String> {
    Ok(match (ty, v) {
        (GlslType::Scalar { .. }, Value::Scalar(x)) => vec![*x],
        (GlslType::Scalar { .. }, Value::Vector(v)) if v.len() == 1 => v.clone(),
        (GlslType::Vector { size, .. }, Value::Vector(v)) if v.len() >= *size as usize => {
            v[..*size as usize].to_vec()
        }
        (GlslType::Matrix { columns, rows, .. }, Value::Matrix(cols))
            if cols.len() >= *columns as usize
                && cols.iter().all(|c| c.len() >= *rows as usize) =>
        {
            cols.iter()
                .take(*columns as usize)
                .flat_map(|c| c[..*rows as usize].to_vec())
                .collect()
        }
        (
            GlslType::Array {
                element,
                len: Some(n),
            },
            Value::Vector(v),
        ) if matches!(**element, GlslType::Scalar { .. } | GlslType::Vector { .. })
            && v.len() == *n as usize * element.components() =>
        {
            v.clone()
        }
        (t, v) => return Err(format!("cannot write {} into a `{t}`", describe(v))),
    })
}

/// The scene quantity a uniform is likely fed from, by its name and type
/// (`viewPos` a `vec3`: `camera.position`); none where nothing fits both.
fn suggest(name: &str, ty: &GlslType) -> Option<&'static str> {
    let n = name.to_ascii_lowercase().replace('_', "");
    let has = |w: &[&str]| w.iter().any(|x| n.contains(x));
    let (mat4, mat3, vec, float) = match ty {
        GlslType::Matrix {
            columns: 4,
            rows: 4,
            ..
        } => (true, false, false, false),
        GlslType::Matrix {
            columns: 3,
            rows: 3,
            ..
        } => (false, true, false, false),
        GlslType::Vector { size: 3 | 4, .. } => (false, false, true, false),
        GlslType::Scalar { .. } => (false, false, false, true),
        _ => return None,
    };
    let light = has(&["light", "lamp"]);
    Some(match () {
        _ if mat3 && has(&["normal"]) => "normal_matrix",
        _ if mat4 && has(&["mvp", "pvm", "modelviewproj", "projviewmodel"]) => "pvm",
        _ if mat4 && has(&["modelview", "viewmodel"]) => "view_model",
        _ if mat4 && has(&["proj"]) => "projection",
        _ if mat4 && has(&["view", "camera"]) => "view",
        _ if mat4 && has(&["model", "world"]) => "model",
        _ if vec && light && has(&["dir"]) => "light.direction",
        _ if vec && light && has(&["pos"]) => "light.position",
        _ if vec && light && has(&["color", "colour"]) => "light.color",
        _ if vec && has(&["viewpos", "campos", "camerapos", "eye"]) => "camera.position",
        _ if vec && !light && has(&["diffuse", "albedo", "objectcolor", "objectcolour"]) => {
            "material.diffuse"
        }
        _ if vec && !light && has(&["specular"]) => "material.specular",
        _ if vec && !light && has(&["ambient"]) => "material.ambient",
        _ if vec && !light && has(&["emissi"]) => "material.emissive",
        _ if float && has(&["shininess"]) => "material.shininess",
        _ => return None,
    })
}

#[cfg(test)]
mod suggestions {
    use super::suggest;
    use crate::types::{GlslType, Scalar};

    #[test]
    fn a_source_is_suggested_by_name_and_type_or_not_at_all() {
        let v3 = GlslType::vector(Scalar::Float, 3);
        let m4 = GlslType::matrix(4, 4);
        assert_eq!(suggest("lightPos", &v3), Some("light.position"));
        assert_eq!(suggest("viewPos", &v3), Some("camera.position"));
        assert_eq!(suggest("lightColor", &v3), Some("light.color"));
        assert_eq!(suggest("objectColor", &v3), Some("material.diffuse"));
        assert_eq!(suggest("projection", &m4), Some("projection"));
        assert_eq!(suggest("model", &m4), Some("model"));
        assert_eq!(
            suggest("shininess", &GlslType::scalar(Scalar::Float)),
            Some("material.shininess")
        );
        // Not by name alone: a light's position is no matrix, a matrix no colour.
        assert_eq!(suggest("lightPos", &m4), None);
        assert_eq!(suggest("time", &GlslType::scalar(Scalar::Float)), None);
        assert_eq!(
            suggest("lightSpaceMatrix", &GlslType::vector(Scalar::Float, 2)),
            None
        );
    }
}
