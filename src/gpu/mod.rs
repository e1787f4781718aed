//! The headless GPU runner on wgpu (Vulkan): one device for a whole run,
//! shaders handed over as naga IR, an `Rgba32Float` colour target with a
//! `Depth32Float` depth buffer, read back with 256-byte row padding.
//! Validation errors are caught with error scopes and returned as
//! diagnostics; no adapter is an error of its own ([`GpuError::NoAdapter`]).

use std::borrow::Cow;
use std::collections::BTreeMap;

use serde::Serialize;

pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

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
    /// A 2D depth texture sampled through a `LessEqual` comparison, every
    /// texel at the depth [`crate::interp::DEPTH`] (the image's texels
    /// unused).
    Depth,
}

impl TextureShape {
    fn layers(self) -> u32 {
        match self {
            TextureShape::D2 | TextureShape::D2Array | TextureShape::Depth => 1,
            TextureShape::Cube => 6,
        }
    }

    fn view(self) -> wgpu::TextureViewDimension {
        match self {
            TextureShape::D2 | TextureShape::Depth => wgpu::TextureViewDimension::D2,
            TextureShape::D2Array => wgpu::TextureViewDimension::D2Array,
            TextureShape::Cube => wgpu::TextureViewDimension::Cube,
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

    fn module(&self, m: &naga::Module, label: &str) -> wgpu::ShaderModule {
        self.device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Naga(Cow::Owned(m.clone())),
            })
    }

    fn compile(&self, d: &Draw) -> Compiled {
        let vs = self.module(&d.vertex, "vertex");
        let fs = self.module(&d.fragment, "fragment");
        let attributes: Vec<[wgpu::VertexAttribute; 1]> = d
            .streams
            .iter()
            .map(|s| {
                [wgpu::VertexAttribute {
                    format: s.format,
                    offset: 0,
                    shader_location: s.location,
                }]
            })
            .collect();
        let layouts: Vec<Option<wgpu::VertexBufferLayout>> = d
            .streams
            .iter()
            .zip(&attributes)
            .map(|(s, a)| {
                Some(wgpu::VertexBufferLayout {
                    array_stride: s.format.size(),
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: a,
                })
            })
            .collect();
        // An explicit layout of every uniform binding either stage declares:
        // a derived one would hold only the bindings each stage uses.
        let bindings = d.bindings();
        let entry = |binding: u32, ty: wgpu::BindingType| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty,
            count: None,
        };
        let mut entries: Vec<wgpu::BindGroupLayoutEntry> = bindings
            .iter()
            .map(|b| {
                entry(
                    *b,
                    wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                )
            })
            .collect();
        for (t, s, shape) in d.texture_bindings() {
            let depth = shape == TextureShape::Depth;
            entries.push(entry(
                t,
                wgpu::BindingType::Texture {
                    sample_type: if depth {
                        wgpu::TextureSampleType::Depth
                    } else {
                        wgpu::TextureSampleType::Float { filterable: true }
                    },
                    view_dimension: shape.view(),
                    multisampled: false,
                },
            ));
            entries.push(entry(
                s,
                wgpu::BindingType::Sampler(if depth {
                    wgpu::SamplerBindingType::Comparison
                } else {
                    wgpu::SamplerBindingType::Filtering
                }),
            ));
        }
        let bgl = self
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("uniforms"),
                entries: &entries,
            });
        let layout = self
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("shadercheck"),
                bind_group_layouts: &[Some(&bgl)],
                immediate_size: 0,
            });
        let pipeline = self
            .device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("shadercheck"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &vs,
                    entry_point: Some(&d.entry_points[0]),
                    compilation_options: Default::default(),
                    buffers: &layouts,
                },
                primitive: wgpu::PrimitiveState {
                    topology: d.topology,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(d.depth_test),
                    depth_compare: Some(if d.depth_test {
                        wgpu::CompareFunction::Less
                    } else {
                        wgpu::CompareFunction::Always
                    }),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &fs,
                    entry_point: Some(&d.entry_points[1]),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: color_format(d.channels),
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            });
        Compiled {
            pipeline,
            bind_group_layout: bgl,
            bindings,
        }
    }

    /// Uploads a texture (RGBA8 UNORM, one mip level, the image in every
    /// layer) and makes its sampler.
    fn texture(
        &self,
        img: &crate::scene::texture::TexImage,
        shape: TextureShape,
    ) -> (wgpu::TextureView, wgpu::Sampler) {
        use crate::scene::texture::{Filter, Wrap};
        if shape == TextureShape::Depth {
            return self.depth_texture(img);
        }
        let size = wgpu::Extent3d {
            width: img.width,
            height: img.height,
            depth_or_array_layers: shape.layers(),
        };
        let texture = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(&img.sampler),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        self.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &img.texels.repeat(shape.layers() as usize),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * img.width),
                rows_per_image: Some(img.height),
            },
            size,
        );
        let filter = match img.filter {
            Filter::Nearest => wgpu::FilterMode::Nearest,
            Filter::Linear => wgpu::FilterMode::Linear,
        };
        let wrap = match img.wrap {
            Wrap::Repeat => wgpu::AddressMode::Repeat,
            Wrap::ClampToEdge => wgpu::AddressMode::ClampToEdge,
            Wrap::MirrorRepeat => wgpu::AddressMode::MirrorRepeat,
        };
        let sampler = self.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some(&img.sampler),
            address_mode_u: wrap,
            address_mode_v: wrap,
            address_mode_w: wrap,
            mag_filter: filter,
            min_filter: filter,
            mipmap_filter: wgpu::MipmapFilterMode::Nearest,
            ..Default::default()
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(shape.view()),
            ..Default::default()
        });
        (view, sampler)
    }

    /// A depth texture of the image's size holding [`crate::interp::DEPTH`]
    /// (cleared by a render pass: depth formats take no copy), and a
    /// nearest `LessEqual` comparison sampler.
    fn depth_texture(
        &self,
        img: &crate::scene::texture::TexImage,
    ) -> (wgpu::TextureView, wgpu::Sampler) {
        let texture = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(&img.sampler),
            size: wgpu::Extent3d {
                width: img.width,
                height: img.height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Depth32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("depth texture"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(crate::interp::DEPTH as f32),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        self.queue.submit([encoder.finish()]);
        let sampler = self.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some(&img.sampler),
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        (view, sampler)
    }

    fn encode_and_read(&self, d: &Draw) -> Result<Image, GpuError> {
        use wgpu::util::DeviceExt;
        let Compiled {
            pipeline,
            bind_group_layout: bgl,
            bindings,
        } = &*self.compiled(d);
        let buffers: Vec<wgpu::Buffer> = d
            .streams
            .iter()
            .map(|s| {
                self.device
                    .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("vertex stream"),
                        contents: &s.data,
                        usage: wgpu::BufferUsages::VERTEX,
                    })
            })
            .collect();
        let uniforms: BTreeMap<u32, wgpu::Buffer> = d
            .uniforms
            .iter()
            .filter(|u| bindings.contains(&u.binding))
            .map(|u| {
                let buf = self
                    .device
                    .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("uniform block"),
                        contents: &u.bytes,
                        usage: wgpu::BufferUsages::UNIFORM,
                    });
                (u.binding, buf)
            })
            .collect();
        let textures: Vec<(u32, wgpu::TextureView, u32, wgpu::Sampler)> = d
            .textures
            .iter()
            .map(|t| {
                let (view, sampler) = self.texture(&t.image, t.shape);
                (t.texture_binding, view, t.sampler_binding, sampler)
            })
            .collect();
        let bind_group = (!uniforms.is_empty() || !textures.is_empty()).then(|| {
            let mut entries: Vec<wgpu::BindGroupEntry> = uniforms
                .iter()
                .map(|(b, buf)| wgpu::BindGroupEntry {
                    binding: *b,
                    resource: buf.as_entire_binding(),
                })
                .collect();
            for (tb, view, sb, sampler) in &textures {
                entries.push(wgpu::BindGroupEntry {
                    binding: *tb,
                    resource: wgpu::BindingResource::TextureView(view),
                });
                entries.push(wgpu::BindGroupEntry {
                    binding: *sb,
                    resource: wgpu::BindingResource::Sampler(sampler),
                });
            }
            self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("uniforms"),
                layout: bgl,
                entries: &entries,
            })
        });
        let index_buffer = d.indices.as_ref().map(|i| {
            self.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("indices"),
                    contents: bytemuck::cast_slice(i),
                    usage: wgpu::BufferUsages::INDEX,
                })
        });
        let size = wgpu::Extent3d {
            width: d.width,
            height: d.height,
            depth_or_array_layers: 1,
        };
        let color = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("color"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: color_format(d.channels),
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let depth = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let color_view = color.create_view(&Default::default());
        let depth_view = depth.create_view(&Default::default());
        let mut encoder = self.device.create_command_encoder(&Default::default());
        let queries = self.timestamps.then(|| {
            self.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass time"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            })
        });
        {
            let [r, g, b, a] = d.clear;
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("draw"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &color_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: queries.as_ref().map(|q| wgpu::RenderPassTimestampWrites {
                    query_set: q,
                    beginning_of_pass_write_index: Some(0),
                    end_of_pass_write_index: Some(1),
                }),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(pipeline);
            if let Some(bg) = &bind_group {
                pass.set_bind_group(0, bg, &[]);
            }
            for (i, b) in buffers.iter().enumerate() {
                pass.set_vertex_buffer(i as u32, b.slice(..));
            }
            if d.point_viewports.is_empty() {
                match (&index_buffer, &d.indices) {
                    (Some(ib), Some(i)) => {
                        pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
                        pass.draw_indexed(0..i.len() as u32, 0, 0..1);
                    }
                    _ => pass.draw(0..d.vertex_count, 0..1),
                }
            } else {
                for &(x, y, v) in &d.point_viewports {
                    pass.set_viewport(x as f32, y as f32, 1.0, 1.0, 0.0, 1.0);
                    pass.draw(v..v + 1, 0..1);
                }
            }
        }
        let texel = 4 * d.channels.clamp(1, 4);
        let row = (d.width * texel).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: u64::from(row) * u64::from(d.height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &color,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(d.height),
                },
            },
            size,
        );
        let stamps = queries.as_ref().map(|q| {
            let resolve = self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps"),
                size: 16,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let read = self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps readback"),
                size: 16,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            encoder.resolve_query_set(q, 0..2, &resolve, 0);
            encoder.copy_buffer_to_buffer(&resolve, 0, &read, 0, 16);
            read
        });
        self.queue.submit([encoder.finish()]);
        if let Some(read) = &stamps {
            read.map_async(wgpu::MapMode::Read, .., |_| {});
        }
        // The targets are no longer needed once the copy is queued: freeing
        // them before the readback is mapped keeps a large frame's peak memory
        // at one copy of the image on each side (wgpu keeps them alive until
        // the work completes).
        drop((color_view, depth_view, color, depth));
        readback.map_async(wgpu::MapMode::Read, .., |_| {});
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device(format!("waiting for the GPU: {e}")))?;
        let view = readback
            .get_mapped_range(..)
            .map_err(|e| GpuError::Device(format!("reading back: {e}")))?;
        let mut pixels = Vec::with_capacity((d.width * d.height) as usize);
        for y in 0..d.height {
            let start = (y * row) as usize;
            let line: &[f32] =
                bytemuck::cast_slice(&view[start..start + (d.width * texel) as usize]);
            let clear = d.clear.map(|c| c as f32);
            pixels.extend(line.chunks_exact((texel / 4) as usize).map(|c| {
                let mut p = clear;
                p[..c.len()].copy_from_slice(c);
                p
            }));
        }
        drop(view);
        readback.unmap();
        let gpu_ms = match &stamps {
            Some(read) => {
                let v = read
                    .get_mapped_range(..)
                    .map_err(|e| GpuError::Device(format!("reading timestamps: {e}")))?;
                let t: &[u64] = bytemuck::cast_slice(&v[..]);
                let ticks = t[1].saturating_sub(t[0]) as f64;
                Some(ticks * f64::from(self.queue.get_timestamp_period()) / 1e6)
            }
            None => None,
        };
        Ok(Image {
            width: d.width,
            height: d.height,
            pixels,
            gpu_ms,
        })
    }
}
