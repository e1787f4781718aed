//! The headless GPU runner on wgpu (Vulkan): one device for a whole run,
//! shaders handed over as naga IR, an `Rgba32Float` colour target with a
//! `Depth32Float` depth buffer, read back with 256-byte row padding.
//! Validation errors are caught with error scopes and returned as
//! diagnostics; no adapter is an error of its own ([`GpuError::NoAdapter`]).

mod pipeline;
mod readback;
mod textures;
pub mod webgpu;

use std::borrow::Cow;
use std::collections::BTreeMap;

use serde::Serialize;

pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

pub use crate::scene::texture::DEPTH_SENTINEL;

/// The adapter a result was produced on, recorded with every result.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct AdapterSummary {
    pub name: String,
    pub driver: String,
    pub driver_info: String,
    pub backend: String,
    pub device_type: String,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GpuError {
    /// No Vulkan adapter at all (no driver installed).
    NoAdapter(String),
    /// `--adapter` / `WGPU_ADAPTER_NAME` names no adapter.
    UnknownAdapter {
        wanted: String,
        available: Vec<String>,
    },
    /// Device creation or a wgpu validation error.
    Device(String),
}

impl std::fmt::Display for GpuError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GpuError::NoAdapter(why) => write!(
                f,
                "no Vulkan adapter found ({why}); install a Vulkan driver, e.g. lavapipe: \
                    `apt-get install mesa-vulkan-drivers libvulkan1`"
            ),
            GpuError::UnknownAdapter { wanted, available } => write!(
                f,
                "no adapter matches `{wanted}`; available: {}",
                if available.is_empty() {
                    "none".into()
                } else {
                    available.join(", ")
                }
            ),
            GpuError::Device(e) => write!(f, "{e}"),
        }
    }
}

/// A float image read back from the GPU, rows top to bottom.
#[derive(Debug, Clone)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 4]>,
    /// The depth buffer, row by row, where the draw asked for it
    /// ([`Draw::read_depth`]).
    pub depth: Option<Vec<f32>>,
    /// The render pass's GPU time from timestamp queries, milliseconds,
    /// where the device has them.
    pub gpu_ms: Option<f64>,
}

/// Two images are equal when their pixels are (how long the pass took is
/// not part of the image).
impl PartialEq for Image {
    fn eq(&self, o: &Self) -> bool {
        (self.width, self.height) == (o.width, o.height) && self.pixels == o.pixels
    }
}

impl Image {
    pub fn at(&self, x: u32, y: u32) -> [f32; 4] {
        self.pixels[(y * self.width + x) as usize]
    }
}

/// A vertex attribute stream bound at a shader location.
#[derive(Debug, Clone)]
pub struct VertexStream {
    pub location: u32,
    pub format: wgpu::VertexFormat,
    /// Tightly packed little-endian values.
    pub data: Vec<u8>,
}

/// One uniform buffer at `set 0, binding`.
#[derive(Debug, Clone)]
pub struct UniformBuffer {
    pub binding: u32,
    pub bytes: Vec<u8>,
}

/// A texture and its sampler at their bindings.
#[derive(Debug, Clone)]
pub struct DrawTexture {
    pub texture_binding: u32,
    pub sampler_binding: u32,
    pub image: crate::scene::texture::TexImage,
    pub shape: TextureShape,
}

/// How a texture is viewed: the image is every layer (one for an array,
/// each of a cube's six faces), as an application that uploads one image
/// to each would.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum TextureShape {
    #[default]
    D2,
    D2Array,
    Cube,
    /// A 3D texture one texel deep, the image its one slice.
    D3,
    /// A cube array of one cube, the image on each of its six faces.
    CubeArray,
    /// A 2D depth texture sampled through a `LessEqual` comparison, every
    /// texel at the depth [`crate::scene::texture::PROBE_DEPTH`] (the image's texels
    /// unused).
    Depth,
}

impl TextureShape {
    fn layers(self) -> u32 {
        match self {
            TextureShape::D2 | TextureShape::D2Array | TextureShape::Depth | TextureShape::D3 => 1,
            TextureShape::Cube | TextureShape::CubeArray => 6,
        }
    }

    fn view(self) -> wgpu::TextureViewDimension {
        match self {
            TextureShape::D2 | TextureShape::Depth => wgpu::TextureViewDimension::D2,
            TextureShape::D2Array => wgpu::TextureViewDimension::D2Array,
            TextureShape::Cube => wgpu::TextureViewDimension::Cube,
            TextureShape::D3 => wgpu::TextureViewDimension::D3,
            TextureShape::CubeArray => wgpu::TextureViewDimension::CubeArray,
        }
    }

    fn dimension(self) -> wgpu::TextureDimension {
        match self {
            TextureShape::D3 => wgpu::TextureDimension::D3,
            _ => wgpu::TextureDimension::D2,
        }
    }
}

/// Everything one draw needs, as plain data.
#[derive(Debug, Clone)]
pub struct Draw {
    pub vertex: naga::Module,
    pub fragment: naga::Module,
    pub streams: Vec<VertexStream>,
    pub vertex_count: u32,
    pub indices: Option<Vec<u32>>,
    pub uniforms: Vec<UniformBuffer>,
    /// 2D textures with their samplers (set 0, the bindings the port gave).
    pub textures: Vec<DrawTexture>,
    pub topology: wgpu::PrimitiveTopology,
    pub width: u32,
    pub height: u32,
    pub clear: [f64; 4],
    /// Per-draw viewports: `(x, y, first vertex)`, one vertex each, 1x1 px
    /// (the vertex probe). Empty: one draw over the whole target.
    pub point_viewports: Vec<(u32, u32, u32)>,
    pub depth_test: bool,
    /// Reads the depth buffer back ([`Image::depth`]): every fragment
    /// writes its depth (compared `Always`) over [`DEPTH_SENTINEL`], and
    /// none writes the colour target (a depth-only stage's probe).
    pub read_depth: bool,
    /// Entry points of the two modules.
    pub entry_points: [String; 2],
    /// Names the shader pair (e.g. the program) so that its pipeline is
    /// built once per device and reused; `None`: built for this draw only.
    pub pipeline: Option<String>,
    /// Components of the colour target: 4 (`Rgba32Float`), or 2 or 1 for a
    /// fragment stage whose output at location 0 is a `vec2` or a `float`
    /// (WebGPU refuses a target with more components than the output). The
    /// image is read back as RGBA whatever it is, the channels the target
    /// lacks at the clear value.
    pub channels: u32,
}

/// The colour target's format for `channels` components.
fn color_format(channels: u32) -> wgpu::TextureFormat {
    match channels {
        1 => wgpu::TextureFormat::R32Float,
        2 => wgpu::TextureFormat::Rg32Float,
        _ => COLOR_FORMAT,
    }
}

/// What a cached pipeline is built from, besides its shaders (named by
/// `program`): two draws with equal keys share a pipeline.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct PipelineKey {
    pub program: String,
    pub entry_points: [String; 2],
    pub inputs: Vec<(u32, wgpu::VertexFormat)>,
    pub bindings: Vec<u32>,
    /// (texture binding, sampler binding) of each texture.
    pub textures: Vec<(u32, u32, TextureShape)>,
    pub topology: wgpu::PrimitiveTopology,
    pub depth_test: bool,
    pub read_depth: bool,
    pub channels: u32,
}

impl Draw {
    /// The uniform bindings (set 0) of the draw's bind group, sorted: one
    /// per buffer the caller hands over (every block either stage declares).
    pub fn bindings(&self) -> Vec<u32> {
        let mut b: Vec<u32> = self.uniforms.iter().map(|u| u.binding).collect();
        b.sort_unstable();
        b.dedup();
        b
    }

    pub fn texture_bindings(&self) -> Vec<(u32, u32, TextureShape)> {
        self.textures
            .iter()
            .map(|t| (t.texture_binding, t.sampler_binding, t.shape))
            .collect()
    }

    fn key(&self) -> Option<PipelineKey> {
        Some(PipelineKey {
            program: self.pipeline.clone()?,
            entry_points: self.entry_points.clone(),
            inputs: self
                .streams
                .iter()
                .map(|s| (s.location, s.format))
                .collect(),
            bindings: self.bindings(),
            textures: self.texture_bindings(),
            topology: self.topology,
            depth_test: self.depth_test,
            read_depth: self.read_depth,
            channels: self.channels,
        })
    }
}

/// A compiled pipeline and the layout of its uniform bind group.
struct Compiled {
    pipeline: wgpu::RenderPipeline,
    bind_group_layout: wgpu::BindGroupLayout,
    bindings: Vec<u32>,
}

/// The device, reused for every render of a run.
pub struct Gpu {
    pub adapter: AdapterSummary,
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipelines: std::sync::Mutex<std::collections::HashMap<PipelineKey, std::sync::Arc<Compiled>>>,
    /// The device was opened with timestamp queries.
    timestamps: bool,
}

impl Gpu {
    /// Opens a Vulkan device. `name` (or else `WGPU_ADAPTER_NAME`) picks an
    /// adapter by case-insensitive substring; it is checked against the
    /// adapters present (wgpu's own lookup panics on a name that matches nothing).
    pub fn new(name: Option<&str>) -> Result<Gpu, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::VULKAN;
        let instance = wgpu::Instance::new(desc);
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::VULKAN));
        if adapters.is_empty() {
            return Err(GpuError::NoAdapter(
                "wgpu enumerated no Vulkan adapters".into(),
            ));
        }
        let wanted = name
            .map(str::to_string)
            .or_else(|| std::env::var("WGPU_ADAPTER_NAME").ok())
            .filter(|s| !s.is_empty());
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        let adapter = match &wanted {
            Some(w) => {
                let lw = w.to_lowercase();
                let i = names
                    .iter()
                    .position(|n| n.to_lowercase().contains(&lw))
                    .ok_or_else(|| GpuError::UnknownAdapter {
                        wanted: w.clone(),
                        available: names.clone(),
                    })?;
                adapters
                    .into_iter()
                    .nth(i)
                    .expect("index from the same list")
            }
            None => pollster::block_on(
                instance.request_adapter(&wgpu::RequestAdapterOptions::default()),
            )
            .map_err(|e| GpuError::NoAdapter(e.to_string()))?,
        };
        let info = adapter.get_info();
        // Timestamps where the adapter has them: the trade-off study times
        // the render pass itself, not only the wall clock.
        let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("shadercheck"),
            required_features: features,
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(format!("cannot open {}: {e}", info.name)))?;
        Ok(Gpu {
            adapter: AdapterSummary {
                name: info.name,
                driver: info.driver,
                driver_info: info.driver_info,
                backend: format!("{:?}", info.backend),
                device_type: format!("{:?}", info.device_type),
            },
            device,
            queue,
            pipelines: Default::default(),
            timestamps: features.contains(wgpu::Features::TIMESTAMP_QUERY),
        })
    }

    /// Whether renders report their pass time ([`Image::gpu_ms`]).
    pub fn timestamps(&self) -> bool {
        self.timestamps
    }

    /// How many pipelines this device has compiled and kept.
    pub fn cached_pipelines(&self) -> usize {
        self.pipelines.lock().map_or(0, |p| p.len())
    }

    /// The pipeline of a draw, from the cache when the draw names one.
    fn compiled(&self, d: &Draw) -> std::sync::Arc<Compiled> {
        let key = d.key();
        if let Some(c) = key
            .as_ref()
            .and_then(|k| self.pipelines.lock().ok()?.get(k).cloned())
        {
            return c;
        }
        let c = std::sync::Arc::new(self.compile(d));
        if let (Some(k), Ok(mut cache)) = (key, self.pipelines.lock()) {
            cache.insert(k, c.clone());
        }
        c
    }

    /// Whether a frame fits the device: its texture side and the readback
    /// buffer against the adapter's limits (the error names the limit).
    pub fn check_size(&self, width: u32, height: u32) -> Result<(), GpuError> {
        let limits = self.device.limits();
        let side = limits.max_texture_dimension_2d;
        if width == 0 || height == 0 || width > side || height > side {
            return Err(GpuError::Device(format!(
                "image size {width}x{height} is outside 1..={side} (the device's \
                    max_texture_dimension_2d)"
            )));
        }
        let row = u64::from((width * 16).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT));
        let bytes = row * u64::from(height);
        if bytes > limits.max_buffer_size {
            return Err(GpuError::Device(format!(
                "a {width}x{height} Rgba32Float frame needs a {bytes}-byte readback buffer, \
                    over the device's max_buffer_size of {}",
                limits.max_buffer_size
            )));
        }
        Ok(())
    }

    /// Whether each buffer a draw creates fits the device's
    /// `max_buffer_size`: checked before any is created, since wgpu
    /// reports an oversized one only when it is used, as a panic.
    fn check_buffers(&self, d: &Draw) -> Result<(), GpuError> {
        let max = self.device.limits().max_buffer_size;
        let streams = d
            .streams
            .iter()
            .map(|s| ("a vertex stream", s.data.len() as u64));
        let indices = d
            .indices
            .iter()
            .map(|i| ("the index buffer", 4 * i.len() as u64));
        let uniforms = d
            .uniforms
            .iter()
            .map(|u| ("a uniform block", u.bytes.len() as u64));
        match streams
            .chain(indices)
            .chain(uniforms)
            .find(|(_, n)| *n > max)
        {
            Some((what, n)) => Err(GpuError::Device(format!(
                "{what} needs {n} bytes, over the device's max_buffer_size of {max}"
            ))),
            None => Ok(()),
        }
    }

    /// Compiles (and caches) a draw's pipeline ahead of rendering, so that a
    /// timed render excludes pipeline creation.
    pub fn warm(&self, d: &Draw) {
        let _ = self.scoped(|| {
            let _ = self.compiled(d);
        });
    }

    /// Runs `f` inside error scopes of every filter (out of memory,
    /// internal, validation): an error none of them caught would reach
    /// wgpu's default handler, which panics. The first error caught wins.
    fn scoped<T>(&self, f: impl FnOnce() -> T) -> (T, Option<String>) {
        let filters = [
            (wgpu::ErrorFilter::OutOfMemory, "out of memory"),
            (wgpu::ErrorFilter::Internal, "internal error"),
            (wgpu::ErrorFilter::Validation, "validation error"),
        ];
        let scopes: Vec<_> = filters
            .iter()
            .map(|(f, what)| (self.device.push_error_scope(*f), *what))
            .collect();
        let out = f();
        let mut error = None;
        // Scopes pop innermost first.
        for (scope, what) in scopes.into_iter().rev() {
            if let Some(e) = pollster::block_on(scope.pop()) {
                error.get_or_insert(format!("wgpu {what}: {e}"));
            }
        }
        (out, error)
    }

    /// Renders one draw and reads the colour target back.
    pub fn render(&self, d: &Draw) -> Result<Image, GpuError> {
        self.check_size(d.width, d.height)?;
        self.check_buffers(d)?;
        match self.scoped(|| self.encode_and_read(d)) {
            (_, Some(e)) => Err(GpuError::Device(e)),
            (r, None) => r,
        }
    }
}
