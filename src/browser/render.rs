//! A draw rendered on the browser's WebGPU by `draw.js`
//! ([`crate::gpu::webgpu`]), the frame read back as wgpu's is.

use base64::engine::general_purpose::STANDARD;
use base64::Engine;

use crate::gpu::webgpu::describe;
use crate::gpu::{Draw, Image};

use super::{Browser, Error};

impl Browser {
    /// Renders `d` with the WGSL `wgsl` on the browser's device: the frame
    /// as wgpu's runner reads it back (RGBA, channels the target lacks at
    /// the clear value). A WebGPU error in the draw is an
    /// [`Error::Device`].
    pub fn render(&mut self, d: &Draw, wgsl: [&str; 2]) -> Result<Image, Error> {
        let desc = describe(d, wgsl).map_err(|e| Error::Unsupported(e.to_string()))?;
        let desc = serde_json::to_string(&desc).expect("plain data serialises");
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
        depth: None,
        width: d.width,
        height: d.height,
        pixels,
        gpu_ms: None,
    })
}
