//! A draw's textures and samplers, and the probe's depth textures.

use super::*;

impl Gpu {
    /// Uploads a texture (RGBA8 UNORM, one mip level, the image in every
    /// layer) and makes its sampler.
    pub(super) fn texture(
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
            dimension: shape.dimension(),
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

    /// A depth texture of the image's size holding [`crate::scene::texture::PROBE_DEPTH`]
    /// (cleared by a render pass: depth formats take no copy), and a
    /// nearest `LessEqual` comparison sampler.
    pub(super) fn depth_texture(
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
                    load: wgpu::LoadOp::Clear(crate::scene::texture::PROBE_DEPTH as f32),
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
}
