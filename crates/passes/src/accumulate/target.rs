//! Float render targets of the accumulation passes.

use glam::UVec2;

use crate::buffers::{BufferId, NamedBuffer};

/// A texture the passes render into and sample from, with its default view.
#[derive(Debug)]
pub(crate) struct Target {
    pub id: BufferId,
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl Target {
    /// The buffer `id` as a `size` texture of `format`, renderable, sampleable, copyable (for
    /// read-back) and writable by compute passes as a storage texture.
    pub fn storage(device: &wgpu::Device, id: BufferId, size: UVec2, format: wgpu::TextureFormat) -> Self {
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::STORAGE_BINDING;
        let texture = crate::gpu::texture_2d(device, &id.name(), size, format, usage, &[]);
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Self { id, texture, view }
    }

    /// The texture as its [`NamedBuffer`].
    pub fn named(&self) -> NamedBuffer {
        NamedBuffer::new(self.id, &self.texture)
    }

    /// An attachment that clears to zero and keeps what the pass writes.
    pub fn clear_attachment(&self) -> Option<wgpu::RenderPassColorAttachment<'_>> {
        Some(crate::gpu::clear_attachment(&self.view))
    }
}

/// A color target state of `format`, additively blended when `additive`.
pub(crate) fn color_target(format: wgpu::TextureFormat, additive: bool) -> Option<wgpu::ColorTargetState> {
    let add = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    };
    Some(wgpu::ColorTargetState {
        format,
        blend: additive.then_some(wgpu::BlendState { color: add, alpha: add }),
        write_mask: wgpu::ColorWrites::ALL,
    })
}
