//! Float render targets of the accumulation passes.

use glam::UVec2;

/// A texture the passes render into and sample from, with its default view.
#[derive(Debug)]
pub(crate) struct Target {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl Target {
    /// A `size` texture of `format`, renderable, sampleable, copyable (for read-back) and
    /// writable by compute passes as a storage texture.
    pub fn storage(device: &wgpu::Device, label: &str, size: UVec2, format: wgpu::TextureFormat) -> Self {
        Self::with_usage(device, label, size, format, wgpu::TextureUsages::STORAGE_BINDING)
    }

    fn with_usage(
        device: &wgpu::Device,
        label: &str,
        size: UVec2,
        format: wgpu::TextureFormat,
        extra: wgpu::TextureUsages,
    ) -> Self {
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC
            | extra;
        let texture = crate::gpu::texture_2d(device, label, size, format, usage, &[]);
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Self { texture, view }
    }

    /// An attachment that clears to zero and keeps what the pass writes.
    pub fn clear_attachment(&self) -> Option<wgpu::RenderPassColorAttachment<'_>> {
        Some(crate::gpu::clear_attachment(&self.view))
    }
}

/// An unfilterable 2D float texture binding (`texture_2d<f32>` read with `textureLoad`).
pub(crate) const FLOAT_TEXTURE: wgpu::BindingType = wgpu::BindingType::Texture {
    sample_type: wgpu::TextureSampleType::Float { filterable: false },
    view_dimension: wgpu::TextureViewDimension::D2,
    multisampled: false,
};

/// A write-only 2D storage texture binding of `format` (`texture_storage_2d<format, write>`).
pub(crate) const fn storage_texture(format: wgpu::TextureFormat) -> wgpu::BindingType {
    wgpu::BindingType::StorageTexture {
        access: wgpu::StorageTextureAccess::WriteOnly,
        format,
        view_dimension: wgpu::TextureViewDimension::D2,
    }
}

/// A bind group layout with `types[i]` at binding `i`, visible to `visibility`.
pub(crate) fn layout(
    device: &wgpu::Device,
    label: &str,
    visibility: wgpu::ShaderStages,
    types: &[wgpu::BindingType],
) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = types
        .iter()
        .enumerate()
        .map(|(binding, ty)| wgpu::BindGroupLayoutEntry {
            binding: binding as u32,
            visibility,
            ty: *ty,
            count: None,
        })
        .collect();
    device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries: &entries })
}

/// A bind group layout of `count` [`FLOAT_TEXTURE`]s at bindings `0..count`, visible to the
/// fragment stage.
pub(crate) fn textures_layout(device: &wgpu::Device, label: &str, count: usize) -> wgpu::BindGroupLayout {
    layout(device, label, wgpu::ShaderStages::FRAGMENT, &vec![FLOAT_TEXTURE; count])
}

/// A bind group with `resources[i]` at binding `i`.
pub(crate) fn bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    resources: Vec<wgpu::BindingResource<'_>>,
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = resources
        .into_iter()
        .enumerate()
        .map(|(binding, resource)| wgpu::BindGroupEntry { binding: binding as u32, resource })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(label), layout, entries: &entries })
}

/// A bind group of `views` at bindings `0..views.len()` for a [`textures_layout`].
pub(crate) fn textures_bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    views: &[&wgpu::TextureView],
) -> wgpu::BindGroup {
    bind_group(device, label, layout, views.iter().map(|v| wgpu::BindingResource::TextureView(v)).collect())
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
