//! Pipelines: a draw's shader modules, layouts and render pipeline, made
//! once per pipeline key.

use super::*;

impl Gpu {
    pub(super) fn module(&self, m: &naga::Module, label: &str) -> wgpu::ShaderModule {
        self.device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Naga(Cow::Owned(m.clone())),
            })
    }

    pub(super) fn compile(&self, d: &Draw) -> Compiled {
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
                    depth_write_enabled: Some(d.depth_test || d.read_depth),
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
                        write_mask: if d.read_depth {
                            wgpu::ColorWrites::empty()
                        } else {
                            wgpu::ColorWrites::ALL
                        },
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
}
