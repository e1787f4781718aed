//! One frame: buffers bound, the pass encoded (timed where the device has
//! timestamp queries) and the target read back into an [`Image`].

use super::*;

impl Gpu {
    pub(super) fn encode_and_read(&self, d: &Draw) -> Result<Image, GpuError> {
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
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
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
                        load: wgpu::LoadOp::Clear(if d.read_depth { DEPTH_SENTINEL } else { 1.0 }),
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
        let depth_read = d
            .read_depth
            .then(|| self.copy_depth(&mut encoder, &depth, d));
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
        if let Some((buffer, _)) = &depth_read {
            buffer.map_async(wgpu::MapMode::Read, .., |_| {});
        }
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
        let depth = depth_read
            .map(|(buffer, row)| read_depth(&buffer, row, d))
            .transpose()?;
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
            depth,
            gpu_ms,
        })
    }

    /// Queues the copy of the depth buffer into a buffer to map: the
    /// buffer and its row pitch.
    fn copy_depth(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        depth: &wgpu::Texture,
        d: &Draw,
    ) -> (wgpu::Buffer, u32) {
        let row = (d.width * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("depth readback"),
            size: u64::from(row) * u64::from(d.height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: depth,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::DepthOnly,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(d.height),
                },
            },
            wgpu::Extent3d {
                width: d.width,
                height: d.height,
                depth_or_array_layers: 1,
            },
        );
        (buffer, row)
    }
}

/// The depth values of a copy [`Gpu::copy_depth`] queued, mapped with the
/// frame's readback.
fn read_depth(buffer: &wgpu::Buffer, row: u32, d: &Draw) -> Result<Vec<f32>, GpuError> {
    let view = buffer
        .get_mapped_range(..)
        .map_err(|e| GpuError::Device(format!("reading back the depth: {e}")))?;
    let mut out = Vec::with_capacity((d.width * d.height) as usize);
    for y in 0..d.height {
        let start = (y * row) as usize;
        out.extend_from_slice(bytemuck::cast_slice::<u8, f32>(
            &view[start..start + (d.width * 4) as usize],
        ));
    }
    Ok(out)
}
