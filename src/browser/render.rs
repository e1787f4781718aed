//! A draw rendered on the browser's WebGPU: the [`Draw`] wgpu is given,
//! with the WGSL text naga wrote for it, as plain data for `draw.js`, and
//! the frame read back as wgpu's is.

use std::collections::BTreeMap;

use base64::engine::general_purpose::STANDARD;
use base64::Engine;
use serde::Serialize;

use crate::gpu::{Draw, Image, TextureShape};
use crate::scene::texture::{Filter, Wrap, PROBE_DEPTH};

use super::{Browser, Error};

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
pub fn describe(d: &Draw, wgsl: [&str; 2]) -> Result<Description, Error> {
    if !d.point_viewports.is_empty() {
        return Err(Error::Unsupported(
            "a draw of one viewport per vertex".into(),
        ));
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

fn texture(t: &crate::gpu::DrawTexture) -> Texture {
    let i = &t.image;
    Texture {
        texture_binding: t.texture_binding,
        sampler_binding: t.sampler_binding,
        shape: match t.shape {
            TextureShape::D2 => "d2",
            TextureShape::D2Array => "d2array",
            TextureShape::Cube => "cube",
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

impl Browser {
    /// Renders `d` with the WGSL `wgsl` on the browser's device: the frame
    /// as wgpu's runner reads it back (RGBA, channels the target lacks at
    /// the clear value). A WebGPU error in the draw is an
    /// [`Error::Device`].
    pub fn render(&mut self, d: &Draw, wgsl: [&str; 2]) -> Result<Image, Error> {
        let desc = serde_json::to_string(&describe(d, wgsl)?).expect("plain data serialises");
        let answer = self.session.evaluate(&format!(
            "(async () => {{ const r = await shadercheckDraw(window.shadercheckDevice, {desc}); \
                return r.error ? r : {{ pixels: shadercheckBase64(r.pixels) }}; }})()"
        ))?;
        if let Some(e) = answer["error"].as_str() {
            return Err(Error::Device(e.to_string()));
        }
        let bytes = answer["pixels"]
            .as_str()
            .and_then(|p| STANDARD.decode(p).ok())
            .ok_or_else(|| Error::Protocol(format!("no pixels in the answer: {answer:.200}")))?;
        image(d, &bytes)
    }
}

/// The frame's bytes (tightly packed f32 texels of `d.channels`) as RGBA.
fn image(d: &Draw, bytes: &[u8]) -> Result<Image, Error> {
    let channels = d.channels.clamp(1, 4) as usize;
    let channels = if channels == 3 { 4 } else { channels };
    let texels = (d.width * d.height) as usize;
    if bytes.len() != texels * channels * 4 {
        return Err(Error::Protocol(format!(
            "{} bytes of pixels for a {}x{} frame of {channels} channels",
            bytes.len(),
            d.width,
            d.height
        )));
    }
    let clear = d.clear.map(|c| c as f32);
    let pixels = bytes
        .chunks_exact(channels * 4)
        .map(|t| {
            let mut p = clear;
            for (c, v) in t.chunks_exact(4).enumerate() {
                p[c] = f32::from_le_bytes([v[0], v[1], v[2], v[3]]);
            }
            p
        })
        .collect();
    Ok(Image {
        width: d.width,
        height: d.height,
        pixels,
        gpu_ms: None,
    })
}
