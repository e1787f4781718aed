//! The same cases on OpenGL: the original fragment shader as written (only
//! `#include` expanded), fed by a generated vertex stage that draws one
//! point per case at the case's pixel and writes the case's values to
//! outputs named as the fragment shader's inputs (GLSL matches varyings by
//! name). A point is not interpolated, so the fragment reads the values
//! exactly, as on the device's probe. Uniforms go in by name through GL's
//! own interface; every texture is a white 1x1 one, as on the device.

use std::collections::BTreeMap;

use crate::gl::{Attribute, GlDraw, GlFrame, GlProfile, Texture};
use crate::port::PortedVar;
use crate::types::{GlslType, Scalar};

/// The value the target is cleared to: a pixel still holding it in every
/// channel was not drawn.
pub(super) const SENTINEL: f64 = -7777.0;

/// The `#version` line of a shader's text and its number (110 where it
/// has none, as GL reads it).
fn version(text: &str) -> (String, u32) {
    text.lines()
        .map(str::trim)
        .find(|l| l.starts_with('#') && l[1..].trim_start().starts_with("version"))
        .map(|l| {
            let n = l[1..]
                .split_whitespace()
                .nth(1)
                .and_then(|w| w.parse().ok())
                .unwrap_or(110);
            (l.to_string(), n)
        })
        .unwrap_or_else(|| (String::new(), 110))
}

fn type_name(t: &GlslType) -> Option<String> {
    let prefix = |s: &Scalar| match s {
        Scalar::Float => Some(""),
        Scalar::Int => Some("i"),
        Scalar::Uint => Some("u"),
        _ => None,
    };
    Some(match t {
        GlslType::Scalar { scalar } => match scalar {
            Scalar::Float => "float".into(),
            Scalar::Int => "int".into(),
            Scalar::Uint => "uint".into(),
            _ => return None,
        },
        GlslType::Vector { scalar, size } => format!("{}vec{size}", prefix(scalar)?),
        _ => return None,
    })
}

/// A varying's interpolation qualifiers as written, each followed by a
/// space (the two stages must agree on them).
fn interpolation(v: &PortedVar) -> String {
    v.qualifiers
        .iter()
        .filter(|q| matches!(q.as_str(), "flat" | "smooth" | "noperspective" | "centroid"))
        .map(|q| format!("{q} "))
        .collect()
}

/// The generated vertex shader: `Err` says why the fragment's inputs
/// cannot be fed this way.
pub(super) fn vertex_text(fragment: &str, inputs: &[PortedVar]) -> Result<String, String> {
    let (line, n) = version(fragment);
    if line.contains(" es") {
        return Err("an OpenGL ES shader".into());
    }
    let (attr, out) = if n < 130 {
        ("attribute", "varying")
    } else {
        ("in", "out")
    };
    let mut decl = String::new();
    let mut body = String::from("    gl_Position = vec4(shadercheck_pixel.xy, 0.5, 1.0);\n");
    decl.push_str(&format!("{attr} vec4 shadercheck_pixel;\n"));
    // Members of one input block, in order: (block name, declaration,
    // assignment) lines; GLSL matches a block by its block name.
    let mut blocks: Vec<(String, String, String)> = Vec::new();
    for (k, v) in inputs.iter().enumerate() {
        if v.name.starts_with("gl_") {
            return Err(format!(
                "the built-in input `{}`: the generated vertex stage writes user outputs only",
                v.name
            ));
        }
        let t =
            type_name(&v.ty).ok_or_else(|| format!("the input `{}` of type `{}`", v.name, v.ty))?;
        let q = interpolation(v);
        decl.push_str(&format!("{attr} vec4 shadercheck_a{k};\n"));
        let swizzle = &"xyzw"[..v.ty.components()];
        let value = format!("{t}(shadercheck_a{k}.{swizzle})");
        match v.key.split_once('.') {
            Some((block, member)) => {
                let b = match blocks.iter().position(|(name, ..)| name == block) {
                    Some(b) => b,
                    None => {
                        blocks.push((block.to_string(), String::new(), String::new()));
                        blocks.len() - 1
                    }
                };
                blocks[b].1.push_str(&format!("    {q}{t} {member};\n"));
                blocks[b]
                    .2
                    .push_str(&format!("    shadercheck_b{b}.{member} = {value};\n"));
            }
            None => {
                decl.push_str(&format!("{q}{out} {t} {};\n", v.name));
                body.push_str(&format!("    {} = {value};\n", v.name));
            }
        }
    }
    for (b, (name, members, assign)) in blocks.iter().enumerate() {
        if n < 150 {
            return Err(format!(
                "the input block `{name}` of a shader before GLSL 1.50"
            ));
        }
        decl.push_str(&format!("out {name} {{\n{members}}} shadercheck_b{b};\n"));
        body.push_str(assign);
    }
    Ok(format!("{line}\n{decl}void main() {{\n{body}}}\n"))
}

/// The draw of one batch of a fragment probe: `pixels` the probe's
/// clip-space positions (two a case), `cases` a value per input.
#[allow(clippy::too_many_arguments)]
pub(super) fn fragment_draw(
    fragment: &str,
    vertex: String,
    inputs: &[PortedVar],
    cases: &[Vec<Vec<f32>>],
    pixels: &[f32],
    values: BTreeMap<String, Vec<f64>>,
    samplers: &[String],
    size: (u32, u32),
) -> GlDraw {
    let mut attributes = vec![Attribute {
        name: "shadercheck_pixel".into(),
        data: pixels
            .chunks(2)
            .flat_map(|p| [p[0], p[1], 0.5, 1.0])
            .collect(),
    }];
    attributes.extend(per_case(inputs, cases, |k, _| format!("shadercheck_a{k}")));
    GlDraw {
        profile: Some(GlProfile::of_source(fragment)),
        vertex,
        fragment: fragment.to_string(),
        ..points(attributes, cases.len(), values, samplers, size)
    }
}

/// Each input's values over the cases, four a case, named by `name`.
fn per_case(
    inputs: &[PortedVar],
    cases: &[Vec<Vec<f32>>],
    name: impl Fn(usize, &PortedVar) -> String,
) -> Vec<Attribute> {
    inputs
        .iter()
        .enumerate()
        .map(|(k, v)| Attribute {
            name: name(k, v),
            data: cases
                .iter()
                .flat_map(|c| match v.ty {
                    // A column a location, each padded to four.
                    GlslType::Matrix { rows, .. } => c[k]
                        .chunks(rows as usize)
                        .flat_map(|col| {
                            let mut x = col.to_vec();
                            x.resize(4, 0.0);
                            x
                        })
                        .collect::<Vec<f32>>(),
                    _ => {
                        let mut x = c[k].clone();
                        x.resize(4, 0.0);
                        x
                    }
                })
                .collect(),
        })
        .collect()
}

/// A probe's draw of `n` points, with a white 1x1 texture per sampler, on
/// a target cleared to the sentinel (the shaders and profile to be set).
fn points(
    attributes: Vec<Attribute>,
    n: usize,
    values: BTreeMap<String, Vec<f64>>,
    samplers: &[String],
    (width, height): (u32, u32),
) -> GlDraw {
    GlDraw {
        attributes,
        indices: (0..n as u32).collect(),
        values,
        textures: samplers
            .iter()
            .map(|s| Texture {
                sampler: s.clone(),
                width: 1,
                height: 1,
                texels: vec![255; 4],
                linear: false,
                wrap: 0x2901,
            })
            .collect(),
        width,
        height,
        clear: [SENTINEL; 4],
        points: true,
        ..GlDraw::default()
    }
}

/// The generated fragment shader of a vertex probe on GL: it reads the
/// vertex stage's output `k` by its name (an output block by its block
/// name, every member declared in order) and writes it, padded to a vec4.
pub(super) fn fragment_text(
    vertex: &str,
    outputs: &[PortedVar],
    k: usize,
) -> Result<String, String> {
    let (line, n) = version(vertex);
    if line.contains(" es") {
        return Err("an OpenGL ES shader".into());
    }
    let input = if n < 130 { "varying" } else { "in" };
    let (decl_out, target) = if n < 130 {
        (String::new(), "gl_FragColor")
    } else {
        ("out vec4 shadercheck_out;\n".to_string(), "shadercheck_out")
    };
    let declared = |v: &PortedVar| -> Result<(String, String), String> {
        if v.name.starts_with("gl_") {
            return Err(format!(
                "the built-in output `{}`: the generated fragment stage reads user outputs only",
                v.name
            ));
        }
        let t = type_name(&v.ty)
            .ok_or_else(|| format!("the output `{}` of type `{}`", v.name, v.ty))?;
        let q = interpolation(v);
        Ok((q, t))
    };
    let v = &outputs[k];
    let (q, t) = declared(v)?;
    let (decl, read) = match v.key.split_once('.') {
        Some((block, member)) => {
            if n < 150 {
                return Err(format!(
                    "the output block `{block}` of a shader before GLSL 1.50"
                ));
            }
            let mut members = String::new();
            for o in outputs
                .iter()
                .filter(|o| o.key.split_once('.').map(|(b, _)| b) == Some(block))
            {
                let (q, t) = declared(o)?;
                let m = o.key.split_once('.').map_or("", |(_, m)| m);
                members.push_str(&format!("    {q}{t} {m};\n"));
            }
            (
                format!("in {block} {{\n{members}}} shadercheck_in;\n"),
                format!("shadercheck_in.{member}"),
            )
        }
        None => (format!("{q}{input} {t} {};\n", v.name), v.name.clone()),
    };
    let pad = ", 0.0".repeat(4 - v.ty.components());
    Ok(format!(
        "{line}\n{decl}{decl_out}void main() {{\n    {target} = vec4({read}{pad});\n}}\n"
    ))
}

/// The draw of one batch of a vertex probe for one output: the original
/// vertex stage fed its attributes by name, `fragment` reading the output,
/// each case a point in its own 1x1 viewport.
#[allow(clippy::too_many_arguments)]
pub(super) fn vertex_draw(
    vertex: &str,
    fragment: String,
    inputs: &[PortedVar],
    cases: &[Vec<Vec<f32>>],
    values: BTreeMap<String, Vec<f64>>,
    samplers: &[String],
    size: (u32, u32),
    viewports: Vec<(u32, u32)>,
) -> GlDraw {
    let attributes = per_case(inputs, cases, |_, v| v.name.clone());
    GlDraw {
        profile: Some(GlProfile::of_source(vertex)),
        vertex: vertex.to_string(),
        fragment,
        viewports,
        ..points(attributes, cases.len(), values, samplers, size)
    }
}

/// Case `i`'s pixel of a frame, `None` where nothing was drawn there.
pub(super) fn read(frame: &GlFrame, (x, y): (u32, u32)) -> Option<[f32; 4]> {
    let at = (y * frame.width + x) as usize;
    if let Some(depth) = &frame.depth {
        // A depth-only stage: its depth in the first component.
        let z = *depth.get(at)?;
        return (z != crate::scene::texture::DEPTH_SENTINEL).then_some([z, 0.0, 0.0, 0.0]);
    }
    let p = *frame.pixels.get(at)?;
    (!p.iter().all(|c| f64::from(*c) == SENTINEL)).then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn var(name: &str, ty: GlslType, qualifiers: &[&str]) -> PortedVar {
        PortedVar {
            key: name.into(),
            name: name.into(),
            internal: name.into(),
            ty,
            location: 0,
            qualifiers: qualifiers.iter().map(|q| q.to_string()).collect(),
            source: crate::diag::Location::file("x.frag"),
        }
    }

    #[test]
    fn the_vertex_stage_feeds_each_input_by_name() {
        let inputs = [
            var(
                "Normal",
                GlslType::Vector {
                    scalar: Scalar::Float,
                    size: 3,
                },
                &[],
            ),
            var(
                "id",
                GlslType::Scalar {
                    scalar: Scalar::Int,
                },
                &["flat"],
            ),
        ];
        let v = vertex_text("#version 330 core\nin vec3 Normal;\n", &inputs).unwrap();
        assert!(v.starts_with("#version 330 core\n"), "{v}");
        assert!(v.contains("out vec3 Normal;"), "{v}");
        assert!(v.contains("flat out int id;"), "{v}");
        assert!(v.contains("id = int(shadercheck_a1.x);"), "{v}");
        let old = vertex_text("#version 120\nvarying vec3 Normal;\n", &inputs[..1]).unwrap();
        assert!(
            old.contains("attribute vec4 shadercheck_pixel;")
                && old.contains("varying vec3 Normal;"),
            "{old}"
        );
        let mut member = var(
            "vs.Normal",
            GlslType::Vector {
                scalar: Scalar::Float,
                size: 3,
            },
            &[],
        );
        member.key = "VS_OUT.Normal".into();
        let v = vertex_text("#version 330 core\n", &[member.clone()]).unwrap();
        assert!(
            v.contains("out VS_OUT {\n    vec3 Normal;\n} shadercheck_b0;"),
            "{v}"
        );
        assert!(
            v.contains("shadercheck_b0.Normal = vec3(shadercheck_a0.xyz);"),
            "{v}"
        );
        assert!(vertex_text("#version 120\n", &[member]).is_err());
    }
}
