//! A draw as WebGPU's JavaScript API takes it: the [`Draw`] wgpu is given,
//! with the WGSL text naga wrote for it, as plain data for `draw.js`,
//! which draws it on a page's device as this runner does (the browser
//! oracle's page and the report's `webgpu.html` both run it).

use std::collections::BTreeMap;

use base64::engine::general_purpose::STANDARD;
use base64::Engine;
use serde::Serialize;

use crate::scene::texture::{Filter, Wrap, PROBE_DEPTH};

use super::{Draw, TextureShape};

/// The script that draws a [`Description`] on a WebGPU device,
/// `shadercheckDraw(device, desc)`, resolving to `{pixels}` (the target's
/// texels, tightly packed f32) or `{error}`.
pub const DRAW_JS: &str = include_str!("draw.js");

/// A draw `draw.js` does not make.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Unsupported(pub &'static str);

impl std::fmt::Display for Unsupported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

/// A draw as `draw.js` reads it: WebGPU's names, bytes in base64.
#[derive(Debug, Clone, Serialize)]
pub struct Description {
    pub wgsl: [String; 2],
    pub entry_points: [String; 2],
    pub streams: Vec<Stream>,
    pub vertex_count: u32,
    pub indices: Option<String>,
    pub uniforms: Vec<Uniform>,
    pub textures: Vec<Texture>,
    pub topology: &'static str,
    pub width: u32,
    pub height: u32,
    pub clear: [f64; 4],
    pub depth_test: bool,
    pub channels: u32,
}

#[derive(Debug, Clone, Serialize)]
pub struct Stream {
    pub location: u32,
    pub format: String,
    pub stride: u64,
    pub data: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct Uniform {
    pub binding: u32,
    pub bytes: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct Texture {
    pub texture_binding: u32,
    pub sampler_binding: u32,
    pub shape: &'static str,
    pub width: u32,
    pub height: u32,
    pub texels: String,
    pub filter: &'static str,
    pub wrap: &'static str,
    /// Every texel's depth, for a depth texture.
    pub depth: f64,
}

/// `d` as `draw.js` draws it, with `wgsl` the text of its two modules.
/// A draw of per-vertex viewports (the probe's) is not one a scene makes.
pub fn describe(d: &Draw, wgsl: [&str; 2]) -> Result<Description, Unsupported> {
    if !d.point_viewports.is_empty() {
        return Err(Unsupported("a draw of one viewport per vertex"));
    }
    let channels = match d.channels {
        1 | 2 => d.channels,
        _ => 4,
    };
    // One buffer per binding, the last given winning, as wgpu binds them.
    let uniforms: BTreeMap<u32, &[u8]> = d
        .uniforms
        .iter()
        .map(|u| (u.binding, u.bytes.as_slice()))
        .collect();
    Ok(Description {
        wgsl: wgsl.map(str::to_string),
        entry_points: d.entry_points.clone(),
        streams: d
            .streams
            .iter()
            .map(|s| Stream {
                location: s.location,
                format: format!("{:?}", s.format).to_lowercase(),
                stride: s.format.size(),
                data: STANDARD.encode(&s.data),
            })
            .collect(),
        vertex_count: d.vertex_count,
        indices: d
            .indices
            .as_ref()
            .map(|i| STANDARD.encode(bytemuck::cast_slice::<u32, u8>(i))),
        uniforms: uniforms
            .into_iter()
            .map(|(binding, b)| Uniform {
                binding,
                bytes: STANDARD.encode(b),
            })
            .collect(),
        textures: d.textures.iter().map(texture).collect(),
        topology: topology(d.topology),
        width: d.width,
        height: d.height,
        clear: d.clear,
        depth_test: d.depth_test,
        channels,
    })
}

fn texture(t: &super::DrawTexture) -> Texture {
    let i = &t.image;
    Texture {
        texture_binding: t.texture_binding,
        sampler_binding: t.sampler_binding,
        shape: match t.shape {
            TextureShape::D2 => "d2",
            TextureShape::D2Array => "d2array",
            TextureShape::Cube => "cube",
            TextureShape::D3 => "d3",
            TextureShape::CubeArray => "cubearray",
            TextureShape::Depth => "depth",
        },
        width: i.width,
        height: i.height,
        texels: STANDARD.encode(&i.texels),
        filter: match i.filter {
            Filter::Nearest => "nearest",
            Filter::Linear => "linear",
        },
        wrap: match i.wrap {
            Wrap::Repeat => "repeat",
            Wrap::ClampToEdge => "clamp-to-edge",
            Wrap::MirrorRepeat => "mirror-repeat",
        },
        depth: PROBE_DEPTH,
    }
}

fn topology(t: wgpu::PrimitiveTopology) -> &'static str {
    use wgpu::PrimitiveTopology as T;
    match t {
        T::PointList => "point-list",
        T::LineList => "line-list",
        T::LineStrip => "line-strip",
        T::TriangleList => "triangle-list",
        T::TriangleStrip => "triangle-strip",
    }
}
