//! Per-stage probes. A full frame mixes rasterization with shading; a probe
//! isolates one stage with exact inputs:
//!
//! - fragment probe: a generated vertex stage draws one point per case at
//!   its own pixel, carrying the case's values as the fragment shader's
//!   inputs (a point is not interpolated);
//! - vertex probe: the shader under test runs once per case, each case
//!   drawn as a point into its own 1x1 viewport; a generated fragment stage
//!   writes one of its outputs to the float target (one pass per output).
//!
//! Both stages are generated from reflection, so any shader of the corpus
//! can be probed.

use crate::gpu::{Draw, Gpu, GpuError, UniformBuffer, VertexStream};
use crate::port::PortedVar;
use crate::types::{GlslType, Scalar};

/// A value the probe could not read: the point was clipped or not drawn.
const SENTINEL: f64 = -7777.0;

/// One case: a value per variable, in the order of the shader's reflected
/// inputs, each with the variable's component count.
pub type Case = Vec<Vec<f32>>;

fn wgsl_type(t: &GlslType) -> Result<String, GpuError> {
    let s = |s: &Scalar| match s {
        Scalar::Float => Ok("f32"),
        Scalar::Int => Ok("i32"),
        Scalar::Uint => Ok("u32"),
        _ => Err(GpuError::Device(format!("cannot probe a `{t}` variable"))),
    };
    Ok(match t {
        GlslType::Scalar { scalar } => s(scalar)?.to_string(),
        GlslType::Vector { scalar, size } => format!("vec{size}<{}>", s(scalar)?),
        _ => return Err(GpuError::Device(format!("cannot probe a `{t}` variable"))),
    })
}

fn interpolation(v: &PortedVar) -> &'static str {
    let integer = matches!(
        v.ty,
        GlslType::Scalar {
            scalar: Scalar::Int | Scalar::Uint
        } | GlslType::Vector {
            scalar: Scalar::Int | Scalar::Uint,
            ..
        }
    );
    if integer || v.qualifiers.iter().any(|q| q == "flat") {
        "@interpolate(flat) "
    } else if v.qualifiers.iter().any(|q| q == "noperspective") {
        "@interpolate(linear) "
    } else {
        ""
    }
}

fn parse_wgsl(src: &str) -> Result<naga::Module, GpuError> {
    naga::front::wgsl::parse_str(src).map_err(|e| {
        GpuError::Device(format!(
            "generated probe stage does not parse: {}",
            e.emit_to_string(src)
        ))
    })
}

/// The streams of a table of cases for variables `vars`, located at
/// `location(k)` for variable k.
fn streams(
    vars: &[PortedVar],
    cases: &[Case],
    location: impl Fn(usize, &PortedVar) -> u32,
) -> Result<Vec<VertexStream>, GpuError> {
    let mut out = Vec::new();
    for (k, v) in vars.iter().enumerate() {
        if let GlslType::Matrix {
            scalar: Scalar::Float,
            columns,
            rows,
        } = v.ty
        {
            out.extend(matrix_streams(
                v,
                k,
                cases,
                location(k, v),
                (columns, rows),
            )?);
            continue;
        }
        out.push(stream(v, k, cases, location(k, v))?);
    }
    Ok(out)
}

/// A matrix input's streams, one a column at consecutive locations from
/// `at` (as the port splits it), each case's value column by column.
fn matrix_streams(
    v: &PortedVar,
    k: usize,
    cases: &[Case],
    at: u32,
    (columns, rows): (u32, u32),
) -> Result<Vec<VertexStream>, GpuError> {
    let column = GlslType::Vector {
        scalar: Scalar::Float,
        size: rows,
    };
    let format = crate::render::vertex_format(&column).ok_or_else(|| {
        GpuError::Device(format!(
            "cannot probe input `{}` of type `{}`",
            v.name, v.ty
        ))
    })?;
    (0..columns)
        .map(|c| {
            let mut data = Vec::with_capacity(cases.len() * rows as usize * 4);
            for (i, case) in cases.iter().enumerate() {
                let value = case
                    .get(k)
                    .filter(|x| x.len() == (columns * rows) as usize)
                    .ok_or_else(|| {
                        GpuError::Device(format!("case {i}: no matrix value for `{}`", v.name))
                    })?;
                let col = &value[(c * rows) as usize..((c + 1) * rows) as usize];
                data.extend(col.iter().flat_map(|x| x.to_le_bytes()));
            }
            Ok(VertexStream {
                location: at + c,
                format,
                data,
            })
        })
        .collect()
}

/// A scalar or vector input's stream at `at`.
fn stream(v: &PortedVar, k: usize, cases: &[Case], at: u32) -> Result<VertexStream, GpuError> {
    let format = crate::render::vertex_format(&v.ty).ok_or_else(|| {
        GpuError::Device(format!(
            "cannot probe input `{}` of type `{}`",
            v.name, v.ty
        ))
    })?;
    let n = v.ty.components();
    let mut data = Vec::with_capacity(cases.len() * n * 4);
    for (i, c) in cases.iter().enumerate() {
        let value = c
            .get(k)
            .ok_or_else(|| GpuError::Device(format!("case {i}: no value for `{}`", v.name)))?;
        if let Some(why) = v.ty.count_mismatch(value.len()) {
            return Err(GpuError::Device(format!("case {i}: `{}` {why}", v.name)));
        }
        match v.ty {
            GlslType::Scalar {
                scalar: Scalar::Int,
            }
            | GlslType::Vector {
                scalar: Scalar::Int,
                ..
            } => data.extend(value.iter().flat_map(|x| (*x as i32).to_le_bytes())),
            GlslType::Scalar {
                scalar: Scalar::Uint,
            }
            | GlslType::Vector {
                scalar: Scalar::Uint,
                ..
            } => data.extend(value.iter().flat_map(|x| (*x as u32).to_le_bytes())),
            _ => data.extend(value.iter().flat_map(|x| x.to_le_bytes())),
        }
    }
    Ok(VertexStream {
        location: at,
        format,
        data,
    })
}

/// A white 1x1 texture for each texture and sampler pair the modules
/// declare (the port declares each texture just before its sampler), of
/// the texture's shape (a 2D array of one layer, a cube of six white
/// faces): a probe evaluates the lighting, and a modulating texture that
/// is white leaves it as it is.
fn white_textures(modules: [&naga::Module; 2]) -> Vec<crate::gpu::DrawTexture> {
    use crate::gpu::TextureShape;
    let mut images: Vec<(u32, TextureShape)> = Vec::new();
    let mut samplers = Vec::new();
    for m in modules {
        for (_, g) in m.global_variables.iter() {
            let Some(b) = &g.binding else { continue };
            match m.types[g.ty].inner {
                naga::TypeInner::Image {
                    dim,
                    arrayed,
                    class,
                } if !images.iter().any(|(i, _)| *i == b.binding) => {
                    let shape = match (dim, arrayed) {
                        _ if matches!(class, naga::ImageClass::Depth { .. }) => TextureShape::Depth,
                        (naga::ImageDimension::Cube, true) => TextureShape::CubeArray,
                        (naga::ImageDimension::Cube, false) => TextureShape::Cube,
                        (naga::ImageDimension::D3, _) => TextureShape::D3,
                        (_, true) => TextureShape::D2Array,
                        _ => TextureShape::D2,
                    };
                    images.push((b.binding, shape))
                }
                naga::TypeInner::Sampler { .. } if !samplers.contains(&b.binding) => {
                    samplers.push(b.binding)
                }
                _ => {}
            }
        }
    }
    images
        .into_iter()
        .zip(samplers)
        .map(|((t, shape), s)| crate::gpu::DrawTexture {
            texture_binding: t,
            sampler_binding: s,
            shape,
            image: crate::scene::texture::TexImage {
                sampler: "white".into(),
                width: 1,
                height: 1,
                texels: vec![255; 4],
                filter: Default::default(),
                wrap: Default::default(),
            },
        })
        .collect()
}

/// A draw of `n` points on a `size` target cleared to the sentinel, with no
/// depth test (each case owns its pixel).
fn points(
    vertex: naga::Module,
    fragment: naga::Module,
    streams: Vec<VertexStream>,
    n: usize,
    uniforms: &[UniformBuffer],
    (width, height): (u32, u32),
    point_viewports: Vec<(u32, u32, u32)>,
) -> Draw {
    let textures = white_textures([&vertex, &fragment]);
    let channels = target_channels(&fragment);
    let read_depth = depth_only(&fragment);
    Draw {
        vertex,
        fragment,
        streams,
        vertex_count: n as u32,
        indices: None,
        uniforms: uniforms.to_vec(),
        textures,
        topology: wgpu::PrimitiveTopology::PointList,
        width,
        height,
        clear: [SENTINEL; 4],
        point_viewports,
        depth_test: false,
        read_depth,
        entry_points: [
            crate::translate::ENTRY_POINT.to_string(),
            crate::translate::ENTRY_POINT.to_string(),
        ],
        pipeline: None,
        channels,
    }
}

/// The type of a fragment stage's output at location 0, if it has one.
fn colour_output(fragment: &naga::Module) -> Option<naga::Handle<naga::Type>> {
    let result = fragment
        .entry_points
        .iter()
        .find(|e| e.stage == naga::ShaderStage::Fragment)?
        .function
        .result
        .as_ref()?;
    let at_zero =
        |b: &Option<naga::Binding>| matches!(b, Some(naga::Binding::Location { location: 0, .. }));
    match &fragment.types[result.ty].inner {
        naga::TypeInner::Struct { members, .. } => {
            members.iter().find(|m| at_zero(&m.binding)).map(|m| m.ty)
        }
        _ => at_zero(&result.binding).then_some(result.ty),
    }
}

/// Whether a fragment stage writes no colour at location 0: a depth-only
/// pass (a shadow map's), whose probe reads the depth it leaves.
pub fn depth_only(fragment: &naga::Module) -> bool {
    fragment
        .entry_points
        .iter()
        .any(|e| e.stage == naga::ShaderStage::Fragment)
        && colour_output(fragment).is_none()
}

/// The components of a fragment stage's output at location 0: 1 for a
/// scalar, 2 for a `vec2`, else 4 (the target it is drawn into).
fn target_channels(fragment: &naga::Module) -> u32 {
    let Some(ty) = colour_output(fragment) else {
        return 4;
    };
    match fragment.types[ty].inner {
        naga::TypeInner::Scalar(_) => 1,
        naga::TypeInner::Vector {
            size: naga::VectorSize::Bi,
            ..
        } => 2,
        _ => 4,
    }
}

/// The pixel grid for `n` cases: (width, height).
fn grid(n: usize) -> (u32, u32) {
    let w = n.clamp(1, 256) as u32;
    (w, (n as u32).div_ceil(w).max(1))
}

/// Runs a fragment shader on exact inputs: one result per case.
/// `inputs` are the shader's reflected inputs; `uniforms` its packed blocks;
/// `pipeline` names the shader so that repeated probes share a pipeline.
pub fn probe_fragment(
    gpu: &Gpu,
    fragment: &naga::Module,
    inputs: &[PortedVar],
    uniforms: &[UniformBuffer],
    cases: &[Case],
    pipeline: Option<&str>,
) -> Result<Vec<[f32; 4]>, GpuError> {
    probe_fragments(gpu, fragment, inputs, uniforms, cases, pipeline)?
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            p.ok_or_else(|| GpuError::Device(format!("fragment probe: case {i} was not drawn")))
        })
        .collect()
}

/// The probe's target for `n` cases: (width, height).
pub fn grid_of(n: usize) -> (u32, u32) {
    grid(n)
}

/// The pixel of case `i` on the probe's grid of `n` cases: what the
/// fragment reads as its position's x and y (pixel centres).
pub fn fragment_pixel(i: usize, n: usize) -> (u32, u32) {
    let (w, _) = grid(n);
    (i as u32 % w, i as u32 / w)
}

/// [`probe_fragment`], with `None` for a case that was not drawn (its
/// fragment discarded); for a depth-only stage ([`depth_only`]), the
/// depth it left in the first component.
pub fn probe_fragments(
    gpu: &Gpu,
    fragment: &naga::Module,
    inputs: &[PortedVar],
    uniforms: &[UniformBuffer],
    cases: &[Case],
    pipeline: Option<&str>,
) -> Result<Vec<Option<[f32; 4]>>, GpuError> {
    let mut outs = String::from("struct ProbeOut {\n    @builtin(position) position: vec4<f32>,\n");
    let mut args = String::from("@location(0) pixel: vec2<f32>");
    let mut body =
        String::from("    var o: ProbeOut;\n    o.position = vec4<f32>(pixel, 0.5, 1.0);\n");
    for (k, v) in inputs.iter().enumerate() {
        let t = wgsl_type(&v.ty)?;
        outs.push_str(&format!(
            "    @location({}) {}v{k}: {t},\n",
            v.location,
            interpolation(v)
        ));
        args.push_str(&format!(", @location({}) a{k}: {t}", k + 1));
        body.push_str(&format!("    o.v{k} = a{k};\n"));
    }
    let src =
        format!("{outs}}}\n\n@vertex\nfn main({args}) -> ProbeOut {{\n{body}    return o;\n}}\n");
    let vertex = parse_wgsl(&src)?;
    let (w, h) = grid(cases.len());
    let pixels: Vec<f32> = (0..cases.len() as u32)
        .flat_map(|i| {
            let (x, y) = (i % w, i / w);
            [
                (x as f32 + 0.5) / w as f32 * 2.0 - 1.0,
                1.0 - (y as f32 + 0.5) / h as f32 * 2.0,
            ]
        })
        .collect();
    let mut all = vec![VertexStream {
        location: 0,
        format: wgpu::VertexFormat::Float32x2,
        data: bytemuck::cast_slice(&pixels).to_vec(),
    }];
    all.extend(streams(inputs, cases, |k, _| k as u32 + 1)?);
    let draw = points(
        vertex,
        fragment.clone(),
        all,
        cases.len(),
        uniforms,
        (w, h),
        Vec::new(),
    );
    let img = gpu.render(&Draw {
        pipeline: pipeline.map(|p| format!("{p} (fragment probe)")),
        ..draw
    })?;
    if let Some(depth) = &img.depth {
        // A depth-only stage: its depth in the first component.
        return Ok((0..cases.len() as u32)
            .map(|i| {
                let z = depth[(i / w * w + i % w) as usize];
                (z != crate::gpu::DEPTH_SENTINEL).then_some([z, 0.0, 0.0, 0.0])
            })
            .collect());
    }
    Ok((0..cases.len() as u32)
        .map(|i| {
            let p = img.at(i % w, i / w);
            (!p.iter().all(|c| f64::from(*c) == SENTINEL)).then_some(p)
        })
        .collect())
}

/// Runs a vertex shader on exact inputs. Returns, per reflected output, one
/// value per case (`None` where the case's point was clipped).
pub fn probe_vertex(
    gpu: &Gpu,
    vertex: &naga::Module,
    inputs: &[PortedVar],
    outputs: &[PortedVar],
    uniforms: &[UniformBuffer],
    cases: &[Case],
    pipeline: Option<&str>,
) -> Result<Vec<Vec<Option<[f32; 4]>>>, GpuError> {
    let (w, h) = grid(cases.len());
    let streams = streams(inputs, cases, |_, v| v.location)?;
    let viewports: Vec<(u32, u32, u32)> =
        (0..cases.len() as u32).map(|i| (i % w, i / w, i)).collect();
    let mut result = Vec::new();
    for (k, o) in outputs.iter().enumerate() {
        let t = wgsl_type(&o.ty)?;
        let n = o.ty.components();
        let v = match (t.contains("f32"), n) {
            (true, _) => "v".to_string(),
            (false, 1) => "f32(v)".to_string(),
            (false, n) => format!("vec{n}<f32>(v)"),
        };
        let conv = match n {
            4 => v,
            n => format!("vec4<f32>({v}{})", ", 0.0".repeat(4 - n)),
        };
        let src = format!(
            "@fragment\nfn main(@location({}) {}v: {t}) -> @location(0) \
            vec4<f32> {{\n    return {conv};\n}}\n",
            o.location,
            interpolation(o)
        );
        let fragment = parse_wgsl(&src)?;
        let draw = points(
            vertex.clone(),
            fragment,
            streams.clone(),
            cases.len(),
            uniforms,
            (w, h),
            viewports.clone(),
        );
        let img = gpu.render(&Draw {
            pipeline: pipeline.map(|p| format!("{p} (vertex probe, output {k})")),
            ..draw
        })?;
        result.push(
            (0..cases.len() as u32)
                .map(|i| {
                    let p = img.at(i % w, i / w);
                    (!p.iter().all(|c| f64::from(*c) == SENTINEL)).then_some(p)
                })
                .collect(),
        );
    }
    Ok(result)
}
